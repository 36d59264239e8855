"""The ladder of notebook 06 at the paper's resolution: SCM and NSGA-II for q = 3 ... 6.

The oscillator of Sect. 4.2 with 3 to 6 controller parameters
(:func:`scmpaper.problems.oscillator_gains`: the paper's 30 x 18 x 8 for the gains, 6, 6 and
4 cells for T_f, b and c), each solved by SCM on its first grid and one refinement by 2 per
axis, and by NSGA-II at exactly SCM's evaluations (``--seeds`` seeds, population
budget / 150, at least 100, in ``--workers`` processes). All fronts are measured against
their union restricted to ``t_p <= 1 s``, ``e_IAE <= 1 s``, as in the notebook.

Usage::

    python bench/bench_beyond.py --max-q 5 --seeds 1    # ~2 min
    python bench/bench_beyond.py                        # q = 3 ... 6, 3 seeds, ~15 min
"""

from __future__ import annotations

import argparse
import functools
import os
import time

import numpy as np

ROI = (1.0, np.inf, 1.0)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-q", type=int, default=6)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)

    import scmpaper as scm
    from scmpaper.evaluation import campaign, dimension
    from scmpaper.evaluation.quality import REF_POINT, ReferenceFront
    from scmpaper.problems import oscillator_gains

    qs = list(range(3, args.max_q + 1))
    print(f"oscillator ladder at the paper's resolution; load average {os.getloadavg()[0]:.1f}")
    print(f"{'q':>2s} {'first grid':>10s} {'candidates':>10s} {'Pareto':>7s} {'refined':>8s} "
          f"{'Pareto':>7s} {'evaluations':>11s} {'SCM s':>7s} {'us/eval':>8s}")
    runs, budgets = {}, {}
    for q in qs:
        p = oscillator_gains(q, refine=[(2,) * q])
        t0 = time.perf_counter()
        r = scm.solve(p, progress=False)
        sec = time.perf_counter() - t0
        runs[q], budgets[q] = r, r.n_evaluations
        r0, r1 = r.rounds
        print(f"{q:2d} {r0.n_cells:10,d} {r0.n_candidates:10,d} {r0.n_pareto:7,d} "
              f"{r1.n_cells:8,d} {r1.n_pareto:7,d} {r.n_evaluations:11,d} {sec:7.1f} "
              f"{1e6 * sec / r.n_evaluations:8.1f}", flush=True)

    moea = campaign.Campaign(workers=args.workers)
    for q in sorted(qs, reverse=True):
        for seed in range(args.seeds):
            moea.submit(f"q{q}", functools.partial(oscillator_gains, q), "nsga2", budgets[q],
                        seed, n_history=2, pop_size=max(100, budgets[q] // 150),
                        constraint=False)
    outcomes = moea.outcomes()
    moea.close()
    fronts = {("SCM", q, 0): r.pareto_front for q, r in runs.items()}
    fronts |= {("NSGA-II", int(key[1:]), seed): o.F for (key, _, seed), o in outcomes.items()}
    union = dimension.in_region(dimension.union_front(fronts.values()), ROI)
    ref = ReferenceFront(union, REF_POINT)
    print(f"union front in the region of interest: {union.shape[0]:,d} points")
    print(f"{'q':>2s} {'SCM HV':>7s} {'IGD+':>8s}   {'NSGA-II HV':>10s} {'IGD+':>8s} "
          f"{'s a run':>8s}  (NSGA-II: median of {args.seeds} seeds)")
    for q in qs:
        hv_s, igd_s = ref.quality(dimension.in_region(runs[q].pareto_front, ROI))
        keys = [k for k in outcomes if k[0] == f"q{q}"]
        qual = [ref.quality(dimension.in_region(outcomes[k].F, ROI)) for k in keys]
        print(f"{q:2d} {hv_s:7.4f} {igd_s:8.1e}   {np.median([v[0] for v in qual]):10.4f} "
              f"{np.median([v[1] for v in qual]):8.1e} "
              f"{np.median([outcomes[k].seconds for k in keys]):8.1f}", flush=True)


if __name__ == "__main__":
    main()
