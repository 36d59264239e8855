"""The ladder of notebook 06 at the paper's resolution: SCM and NSGA-II for q = 3 ... 6.

The oscillator of Sect. 4.2 with 3 to 6 controller parameters
(:func:`scmpaper.paper.oscillator_gains`: the paper's 30 x 18 x 8 for the gains, 6, 6 and
4 cells for T_f, b and c), each solved by SCM on its first grid and one refinement by 2 per
axis, and by NSGA-II at exactly SCM's evaluations (``--seeds`` seeds, population
budget / 150, at least 100, in ``--workers`` processes; their archives). Each q is scored
against its own held-out ``"full"`` reference (:func:`scmpaper.paper.yardsticks.reference`:
a Sobol sample, an NSGA-II archive with a held-out seed, face lattices), in the region
``t_p <= 1 s, e_IAE <= 1 s`` and over the full range: HV shortfall and thinned IGD+. Finished
runs are kept in ``$SCMPAPER_CACHE/runs``: an interrupted run resumes.

Usage::

    python bench/bench_beyond.py --max-q 5 --seeds 3    # a few minutes
    python bench/bench_beyond.py                        # q = 3 ... 6, 10 seeds: hours
"""

from __future__ import annotations

import argparse
import functools
import os
import time

import numpy as np


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--min-q", type=int, default=3)
    ap.add_argument("--max-q", type=int, default=6)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)

    import scmpaper as scm
    from scmpaper.evaluation import cache, campaign
    from scmpaper.evaluation.quality import SCALES
    from scmpaper.paper import comparison_tables, oscillator_gains, yardsticks

    qs = list(range(args.min_q, args.max_q + 1))
    print(f"oscillator ladder at the paper's resolution; load average {os.getloadavg()[0]:.1f}")
    runs, budgets, seconds = {}, {}, {}
    for q in qs:
        t0 = time.perf_counter()
        runs[q] = scm.solve(oscillator_gains(q, refine=[(2,) * q]), progress=False)
        seconds[q], budgets[q] = time.perf_counter() - t0, runs[q].n_evaluations
    print(comparison_tables.ladder_costs_table(runs))
    print("SCM seconds: " + ", ".join(f"q = {q}: {seconds[q]:.1f}" for q in qs), flush=True)

    moea = campaign.Campaign(workers=args.workers, store=cache.cache_dir() / "runs")
    for q in sorted(qs, reverse=True):
        for seed in range(args.seeds):
            moea.submit(f"ladder q{q}", functools.partial(oscillator_gains, q), "nsga2",
                        budgets[q], seed, n_history=1, pop_size=max(100, budgets[q] // 150),
                        constraint=False)
    rulers = {}
    for q in qs:
        ref = yardsticks.reference("ladder", "full", q=q)
        rulers[q] = yardsticks.yardstick(ref, "ladder")
        print(f"q = {q} reference ({'from the cache, ' if ref.from_cache else ''}built in "
              f"{ref.seconds:.0f} s): {ref.describe()}")
        print("  " + rulers[q].describe().replace("\n", "\n  "), flush=True)
    outcomes = moea.outcomes()
    moea.close()
    fronts = {("SCM", q, 0): r.pareto_front for q, r in runs.items()}
    fronts |= {("NSGA-II", int(key.split("q")[-1]), seed): o.F
               for (key, _, seed), o in outcomes.items()}
    scores = {k: rulers[k[1]].score(F) for k, F in fronts.items()}
    for scale in SCALES:
        print(f"\n{scale}; NSGA-II: median [IQR] of {args.seeds} seeds")
        print(comparison_tables.ladder_quality_table(budgets, {k: s.of(scale)
                                                               for k, s in scores.items()}))
    for q in qs:
        secs = [o.seconds for k, o in outcomes.items() if k[0] == f"ladder q{q}"]
        print(f"q = {q}: NSGA-II {np.median(secs):.1f} s a run (median)", flush=True)


if __name__ == "__main__":
    main()
