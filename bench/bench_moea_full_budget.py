"""SCM against NSGA-II and MOEA/D at the full Sect. 4.2 budget, 10 seeds each.

Notebook ``04_scm_vs_nsga2`` runs only NSGA-II at the budget of the refined Sect. 4.2 SCM run
(30 x 18 x 8 with one 7 x 7 x 7 refinement, ``reproduce.sect42().result.n_evaluations`` =
157,001 evaluations), because ten MOEA/D runs do not fit its time budget. This script runs both
there, with the notebook's settings:

* NSGA-II: population 1,000 (the notebook's ``FULL_POP_SIZE``), ``constraint=False``.
* MOEA/D: pymoo's ``ParallelMOEAD`` with ``pop_size=100``, i.e. 91 Das-Dennis directions
  (12 partitions) and 20 neighbours, exactly as the notebook runs it at the smaller budgets
  (``POP_SIZE``); about 1,725 generations at this budget. MOEA/D takes no constraint.

Both return the external archive (non-dominated designs among all evaluated ones), see
:func:`scmpaper.baseline.run_moea`. The runs go to worker processes through
:func:`scmpaper.baseline.run_moea_built`, the slower algorithm first, while the main process
computes the brute-force reference front on SCM's final 210 x 126 x 56 grid.

Indicators as in the notebook: objectives normalised by the ideal and nadir of the reference
front, hypervolume (``moocore``) with reference point (1.1, 1.1, 1.1) as a ratio to the
reference front's, and IGD+ (``moocore``) against the normalised reference front. The
notebook and this script share :mod:`scmpaper.quality` (``ReferenceFront``, ``median_iqr``).

Usage::

    python bench/bench_moea_full_budget.py               # 10 seeds each, 2 workers
    python bench/bench_moea_full_budget.py --seeds 2     # a quick check
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor

import moocore
import numpy as np

from scmpaper import baseline, groundtruth, reproduce
from scmpaper.problems import pid_oscillator
from scmpaper.quality import REF_POINT, ReferenceFront, median_iqr

LABELS = {"moead": "MOEA/D", "nsga2": "NSGA-II"}  # slower first


def timed_run(alg: str, budget: int, seed: int, pop_size: int, constraint: bool
              ) -> tuple[np.ndarray, float]:
    """One MOEA run in a worker: its final archive front and its wall seconds."""
    t0 = time.perf_counter()
    _, F, _ = baseline.run_moea_built(pid_oscillator, alg, budget, seed, n_history=4,
                                      pop_size=pop_size, constraint=constraint)
    return F, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="seeds per algorithm (default 10)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--nsga2-pop", type=int, default=1000, help="NSGA-II population")
    ap.add_argument("--moead-pop", type=int, default=100,
                    help="MOEA/D pop_size (100 -> 91 Das-Dennis directions)")
    args = ap.parse_args()
    t_start = time.perf_counter()

    scm42 = reproduce.sect42()
    budget = scm42.result.n_evaluations
    settings = {"nsga2": (args.nsga2_pop, False), "moead": (args.moead_pop, True)}
    print(f"budget {budget} evaluations (reproduce.sect42()), {args.seeds} seeds per algorithm, "
          f"{args.workers} workers; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")

    pool = ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("spawn"))
    jobs = {(alg, s): pool.submit(timed_run, alg, budget, s, *settings[alg])
            for alg in LABELS for s in range(args.seeds)}

    pid = pid_oscillator()
    truth = groundtruth.brute_force(pid.evaluate, pid.bounds,
                                    scm42.result.grid.divisions.tolist())
    ref = ReferenceFront(truth.front, REF_POINT)
    print(f"reference grid {' x '.join(map(str, truth.grid.divisions))}: "
          f"{truth.n_evaluations} evaluations, {truth.front.shape[0]} non-dominated centres "
          f"({truth.seconds:.1f} s)")

    runs = {key: fut.result() for key, fut in jobs.items()}
    t_runs = time.perf_counter() - t_start
    scaled = {key: ref.scale_finite(F) for key, (F, _) in runs.items()}
    igd = {key: pool.submit(moocore.igd_plus, A, ref=ref.front)
           for key, A in sorted(scaled.items(), key=lambda kv: -kv[1].shape[0])}
    quality = {key: (ref.hv_ratio(A), igd[key].result()) for key, A in scaled.items()}
    pool.shutdown()

    hv, ig = ref.quality(scm42.result.pareto_front)
    lines = [f"{'method':28s} {'evals':>7s} {'points':>7s}  {'HV / HV_ref':>20s}  "
             f"{'IGD+':>22s}  {'s/run':>10s}",
             f"{'SCM 30x18x8 + 7x7x7':28s} {budget:7d} {scm42.result.n_pareto:7d}  "
             f"{hv:20.5f}  {ig:22.3e}  {scm42.seconds:10.2f}"]
    for alg, label in LABELS.items():
        keys = [k for k in runs if k[0] == alg]
        q = np.array([quality[k] for k in keys])
        (hv_m, hv_i), (ig_m, ig_i) = median_iqr(q[:, 0]), median_iqr(q[:, 1])
        n_pts = np.median([runs[k][0].shape[0] for k in keys])
        secs = np.median([runs[k][1] for k in keys])
        name = f"{label} pop {settings[alg][0]} ({len(keys)} seeds)"
        lines.append(f"{name:28s} {budget:7d} {n_pts:7.0f}  {hv_m:9.5f} [{hv_i:8.5f}]  "
                     f"{ig_m:10.3e} [{ig_i:9.2e}]  {secs:10.1f}")
    print("\nmedian [IQR] over the seeds for the MOEAs; s/run: median wall seconds per run")
    print("\n".join(lines))
    print(f"\nwall time {time.perf_counter() - t_start:.0f} s "
          f"(runs and brute force {t_runs:.0f} s)")


if __name__ == "__main__":
    main()
