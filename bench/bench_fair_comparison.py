"""SCM + descent against NSGA-II and MOEA/D at equal cost, against a fair reference, 10 seeds.

Notebook ``04_scm_vs_nsga2`` compares the methods at the budget of SCM refined 3 x 3 x 3 and
followed by the descent phase (about 58,000 evaluations in Sect. 4.2). This script runs the
comparisons that do not fit the notebook's time:

* ``sect42`` (default): the paper's run, 30 x 18 x 8 refined 7 x 7 x 7 (157,003
  evaluations), followed by the descent phase with 16 evaluations a kept centre (about
  381,000 evaluations in all); NSGA-II (population about budget / 150, ``constraint=False``
  as in the notebook) and MOEA/D (91 Das-Dennis directions) with the same total budget.
  Reference: every centre of the 210 x 126 x 56 grid, 2^20 Sobol designs, every output.
* ``dcmotor``: the DC motor speed loop of notebook 05 (``examples/dc_motor.toml``: filtered
  PID, four objectives ITAE, M_p, u_max, phase margin) on notebook 05's grid 15 x 15 x 10
  refined 3 x 3 x 3, then the descent. Reference: every centre of the 45 x 45 x 30 grid,
  2^18 Sobol designs, every output.
* ``sect41``: the notebook's Sect. 4.1 comparison (paper grid, descent), for completeness.

Indicators as in the notebook: objectives normalised by the ideal and nadir of the reference
front, hypervolume (``moocore``) with reference point 1.1 on every axis as a ratio to the
reference front's, IGD+ (``moocore``) over a fixed subset of 20,000 reference points. The
notebook and this script share :mod:`scmpaper.evaluation.campaign`,
:mod:`scmpaper.evaluation.reference` and :mod:`scmpaper.paper.comparison_tables`.

Usage::

    python bench/bench_fair_comparison.py                      # Sect. 4.2, 10 seeds each
    python bench/bench_fair_comparison.py --problem dcmotor
    python bench/bench_fair_comparison.py --seeds 2            # a quick check
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from scmpaper.app.problem_files import load_spec
from scmpaper.cellmapping import hybrid
from scmpaper.evaluation import campaign, reference
from scmpaper.evaluation.quality import ReferenceFront
from scmpaper.paper.comparison_tables import (
    QualityRow,
    format_descent,
    format_goal,
    format_quality,
    format_sources,
    quality_rows,
)
from scmpaper.problems import lqr_foptd, pid_oscillator

LABELS = {"moead": "MOEA/D", "nsga2": "NSGA-II"}  # slower first
DC_MOTOR = Path(__file__).resolve().parents[1] / "examples" / "dc_motor.toml"


def dc_motor():
    """The DC motor problem of notebook 05 (a module-level builder: it runs in workers)."""
    return load_spec(DC_MOTOR).problem


#: Per problem: builder, SCM options, reference grid, log2 of the sample size.
SETUPS = {
    "sect42": (pid_oscillator, {"refine": [(7, 7, 7)]}, (210, 126, 56), 20),
    "dcmotor": (dc_motor, {"divisions": (15, 15, 10), "refine": [(3, 3, 3)]}, (45, 45, 30), 18),
    "sect41": (lqr_foptd, {}, (40, 60, 20), 20),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", choices=SETUPS, default="sect42")
    ap.add_argument("--seeds", type=int, default=10, help="seeds per algorithm (default 10)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--budget", type=int, default=16,
                    help="descent evaluations per kept centre (default 16)")
    args = ap.parse_args()
    t_start = time.perf_counter()
    build, options, grid, log2_sample = SETUPS[args.problem]
    problem = build()

    ours = hybrid.scm_descent(problem, budget=args.budget, **options)
    budget = ours.n_evaluations
    pop = max(100, int(round(budget / 150, -2)))
    settings = {"nsga2": {"pop_size": pop, "constraint": args.problem == "sect41"},
                "moead": {"pop_size": 100}}
    print(f"{problem.name}: budget {budget:,} evaluations, {args.seeds} seeds per algorithm, "
          f"{args.workers} workers; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    print(format_descent({"SCM + descent": ours}))

    runs = campaign.Campaign(args.workers)
    for alg in LABELS:
        for s in range(args.seeds):
            runs.submit(args.problem, build, alg, budget, s, n_history=4, **settings[alg])
    fair = reference.fair_reference(problem, grid, log2_sample=log2_sample)
    print(f"reference: {fair.description}; {fair.n_evaluations:,} evaluations, "
          f"{fair.seconds:.1f} s (0: from the cache)")
    outcomes = runs.outcomes()
    t_runs = time.perf_counter() - t_start

    scm_name, ours_name = "SCM", "SCM + descent"
    full = fair.including(**{scm_name: (ours.scm.pareto_set, ours.scm.pareto_front),
                             ours_name: (ours.X, ours.F)},
                          **campaign.outputs(outcomes, args.problem))
    print(format_sources(full, {**LABELS, "grid": "grid centres",
                                       "sample": "Sobol sample"}))
    ref = ReferenceFront(full.front, np.full(full.front.shape[1], 1.1), igd_points=20_000)
    quality = runs.quality({args.problem: ref})
    runs.close()

    labels = {alg: f"{label} pop {settings[alg]['pop_size']}" for alg, label in LABELS.items()}
    rows = quality_rows(ref, {scm_name: (ours.scm.n_evaluations, ours.scm.pareto_front),
                              ours_name: (budget, ours.F)},
                        outcomes, quality, args.problem, labels)
    seconds = {scm_name: ours.scm_seconds, ours_name: ours.scm_seconds + ours.descent_seconds}
    rows = [QualityRow(**{**r.__dict__, "seconds": seconds.get(r.name, r.seconds)})
            for r in rows]
    print("\nmedian [IQR] over the seeds for the MOEAs; s/run: median wall seconds per run")
    print(format_quality(rows, name_width=28, seconds=True))
    print(format_goal(rows, ours_name))
    print(f"\nwall time {time.perf_counter() - t_start:.0f} s "
          f"(runs and reference {t_runs:.0f} s)")


if __name__ == "__main__":
    main()
