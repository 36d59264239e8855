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
:func:`scmpaper.evaluation.baseline.run_moea`. The runs go to worker processes through
:class:`scmpaper.evaluation.campaign.Campaign`, the slower algorithm first, while the main process
computes the brute-force reference front on SCM's final 210 x 126 x 56 grid.

Indicators as in the notebook: objectives normalised by the ideal and nadir of the reference
front, hypervolume (``moocore``) with reference point (1.1, 1.1, 1.1) as a ratio to the
reference front's, and IGD+ (``moocore``) against the normalised reference front. The
notebook and this script share :mod:`scmpaper.evaluation.campaign` and
:func:`scmpaper.paper.tables.quality_rows`.

Usage::

    python bench/bench_moea_full_budget.py               # 10 seeds each, 2 workers
    python bench/bench_moea_full_budget.py --seeds 2     # a quick check
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from scmpaper.evaluation import campaign, groundtruth
from scmpaper.evaluation.quality import REF_POINT, ReferenceFront
from scmpaper.paper import reproduce
from scmpaper.paper.tables import QualityRow, format_quality, quality_rows
from scmpaper.problems import pid_oscillator

LABELS = {"moead": "MOEA/D", "nsga2": "NSGA-II"}  # slower first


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
    settings = {"nsga2": {"pop_size": args.nsga2_pop, "constraint": False},
                "moead": {"pop_size": args.moead_pop, "constraint": True}}
    print(f"budget {budget} evaluations (reproduce.sect42()), {args.seeds} seeds per algorithm, "
          f"{args.workers} workers; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")

    runs = campaign.Campaign(args.workers)
    for alg in LABELS:
        for s in range(args.seeds):
            runs.submit("42full", pid_oscillator, alg, budget, s, n_history=4, **settings[alg])

    pid = pid_oscillator()
    truth = groundtruth.brute_force(pid.evaluate, pid.bounds,
                                    scm42.result.grid.divisions.tolist())
    ref = ReferenceFront(truth.front, REF_POINT)
    print(f"reference grid {' x '.join(map(str, truth.grid.divisions))}: "
          f"{truth.n_evaluations} evaluations, {truth.front.shape[0]} non-dominated centres "
          f"({truth.seconds:.1f} s)")

    outcomes = runs.outcomes()
    t_runs = time.perf_counter() - t_start
    quality = runs.quality({"42full": ref})
    runs.close()

    labels = {alg: f"{label} pop {settings[alg]['pop_size']}" for alg, label in LABELS.items()}
    rows = quality_rows(ref, {"SCM 30x18x8 + 7x7x7": scm42.result}, outcomes, quality,
                        "42full", labels)
    rows[0] = QualityRow(**{**rows[0].__dict__, "seconds": scm42.seconds})
    print("\nmedian [IQR] over the seeds for the MOEAs; s/run: median wall seconds per run")
    print(format_quality(rows, name_width=28, seconds=True))
    print(f"\nwall time {time.perf_counter() - t_start:.0f} s "
          f"(runs and brute force {t_runs:.0f} s)")


if __name__ == "__main__":
    main()
