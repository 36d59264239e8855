"""explore() against NSGA-II and MOEA/D at equal evaluations, on held-out references.

The goal of issue 24: at equal evaluations ``scmpaper.explore`` has a smaller HV shortfall
than the best baseline's median and at most half its thinned IGD+ (at most a quarter on
Sect. 4.1 and 4.2), on each problem at two budgets: the paper's or the notebook's, and a
tenth of it. This script measures it and says, per case, whether it holds and by how much.

* Problems (``--problem``): ``sect42`` (the paper's 157,003 evaluations and 15,700),
  ``sect41`` (notebook 04's 7,019 and 702), ``dcmotor`` (notebook 05's 18,441 and 1,844;
  ``examples/dc_motor.toml``), ``ladder4`` and ``ladder5`` (the oscillator ladder of notebook
  06 at q = 4 and 5: its SCM budgets 4,530 and 22,553, and a tenth).
* Yardstick (:mod:`scmpaper.paper.yardsticks`, issue 22): the problem's held-out ``"full"``
  reference, which no judged run built; the region scale (the problem's region of
  interest, else each objective up to the reference's 99.5th percentile) is what the
  verdict rests on, the full range is printed beside it; HV shortfall ``1 - HV / HV_ref``
  and IGD+ to the reference thinned to one point per box.
* explore: one run per case (it is deterministic; ``seed`` only breaks ties between equally
  promising cells), with its defaults: it reads the problem's region of interest (the same
  the yardstick uses; NSGA-II and MOEA/D have no use for one) and decides itself on strata,
  the scale quotient and the search surrogate. The baselines: 10 seeds each, their archives
  (every design evaluated, non-dominated), NSGA-II with a population of
  ``max(100, budget / 150)`` rounded to hundreds, MOEA/D with 100; medians and IQR.
* ``--ablation``: explore without strata, without conservative deletion and recovery, without
  the continuation (their budget goes to the parts left), beside the full method.
* ``--bound``: for Sect. 4.2, what designs placed on its front's two faces reach, by their
  number: uniform lattices, and an oracle spread evenly in the yardstick's own scale.

The script runs with the code paths of every x86-64 CPU, as the notebooks do
(``scmpaper._arithmetic``; it starts itself again in that environment): notebook 04 runs
explore again and checks its evaluations against this script's rows.

Finished baseline runs are kept in ``$SCMPAPER_CACHE/runs`` (``--store``): an interrupted
benchmark resumes where it stopped. The machine is shared: the times printed are wall
times under the load average printed with them.

Usage::

    python bench/bench_explore.py                       # every problem, both budgets
    python bench/bench_explore.py --problem sect42 --seeds 3 --ablation
    python bench/bench_explore.py --problem sect42 --full-seeds 3   # 3 seeds at 157,003
"""

from __future__ import annotations

import argparse
import datetime
import functools
import os
import platform
import time
from pathlib import Path

import scmpaper
from scmpaper._arithmetic import restart_pinned
from scmpaper.app.problem_files import load_spec
from scmpaper.app.results import save_table
from scmpaper.evaluation import cache, campaign
from scmpaper.paper import (
    comparison_tables,
    explore_tables,
    lqr_foptd,
    oscillator_gains,
    pid_oscillator,
    yardsticks,
)
from scmpaper.paper.table import Column, Table

DC_MOTOR = Path(__file__).resolve().parents[1] / "examples" / "dc_motor.toml"
LABELS = {"moead": "MOEA/D", "nsga2": "NSGA-II"}  # the slower first
#: The goal's factor on IGD+ per problem (a quarter on Sect. 4.1 and 4.2, a half elsewhere).
IGD_GOAL = {"sect42": 0.25, "sect41": 0.25, "dcmotor": 0.5, "ladder4": 0.5, "ladder5": 0.5}
#: Ablations of explore: (label, options).
ABLATIONS = (("explore", {}), ("without strata", {"strata": False}),
             ("without recovery", {"recovery": False}),
             ("without continuation", {"continuation": False}))


def dc_motor():
    """The DC motor problem of notebook 05 (a module-level builder: it runs in workers)."""
    return load_spec(DC_MOTOR).problem


#: Per problem: builder, NSGA-II's infeasibility constraint, the full budget, the recipe.
SETUPS = {
    "sect42": (pid_oscillator, False, 157_003, ("sect42", None)),
    "sect41": (lqr_foptd, True, 7_019, ("sect41", None)),
    "dcmotor": (dc_motor, False, 18_441, ("dcmotor", None)),
    "ladder4": (functools.partial(oscillator_gains, 4), False, 4_530, ("ladder", 4)),
    "ladder5": (functools.partial(oscillator_gains, 5), False, 22_553, ("ladder", 5)),
}


def _yardstick(name: str, problem):
    recipe, q = SETUPS[name][3]
    ref = yardsticks.reference(recipe, "full", problem=problem if recipe == "dcmotor" else None,
                               q=q)
    return ref, yardsticks.yardstick(ref, recipe)


def compare(name: str, args: argparse.Namespace) -> dict:
    """One problem at both budgets; returns its cases for :func:`explore_tables.goal_table`."""
    build, constraint, full, _ = SETUPS[name]
    problem = build()
    ref, ys = _yardstick(name, problem)
    print(f"\n=== {problem.name}; reference: {ref.describe()}")
    print(ys.describe())
    budgets = {"both": (full, round(full / 10)), "full": (full,),
               "tenth": (round(full / 10),)}[args.level]
    runs = campaign.Campaign(args.workers, store=args.store)
    settings = {}
    for budget in budgets:
        pop = max(100, int(round(budget / 150, -2)))
        settings[budget] = {"nsga2": {"pop_size": min(pop, budget), "constraint": constraint},
                            "moead": {"pop_size": 100}}
        for alg in LABELS:
            for s in range(_seeds(args, budget == full)):
                runs.submit(f"{name}-{budget}", build, alg, budget, s, n_history=2,
                            **settings[budget][alg])
    scores = runs.quality({f"{name}-{b}": ys for b in budgets})
    outcomes = runs.outcomes()
    verdicts, by_scale = {}, {"region": [], "full range": []}
    for budget in budgets:
        print(f"\n--- {budget:,} evaluations a run; load average {os.getloadavg()[0]:.2f}")
        ours = {}
        for label, options in (ABLATIONS if args.ablation else ABLATIONS[:1]):
            t0 = time.perf_counter()
            res = scmpaper.explore(build(), budget, progress=False, **options)
            ours[label] = (res, time.perf_counter() - t0)
            if label == "explore":
                print(res.summary())
        for scale in by_scale:
            rows = [comparison_tables.QualityRow.single(
                f"{label} @ {budget:,}", res.n_evaluations,
                ys.score(res.pareto_front).of(scale), seconds)
                for label, (res, seconds) in ours.items()]
            for alg, lab in LABELS.items():
                sm = campaign.summary(outcomes, scores, f"{name}-{budget}", alg, scale)
                rows.append(comparison_tables.QualityRow(
                    f"{lab} pop {settings[budget][alg]['pop_size']} ({sm.n_seeds} seeds) "
                    f"@ {budget:,}", sm.n_evaluations, sm.n_scored, sm.hv, sm.shortfall,
                    sm.igd, sm.hv_iqr, sm.shortfall_iqr, sm.igd_iqr, sm.seconds))
            print(comparison_tables.quality_table(rows, f"{scale}, {budget:,} evaluations",
                                                  seconds=True))
            by_scale[scale] += rows
            verdicts[f"{name} {budget:,} {scale}"] = (rows, rows[0].name, IGD_GOAL[name])
    if args.data:
        columns, values, meta = comparison_tables.rows_to_values(by_scale)
        tail = "" if args.level == "both" else f"_{args.level}"
        path = Path(args.data) / f"explore_{name}{tail}.csv"
        save_table(path, columns, values, {
            **meta, "problem": problem.name, "budgets": list(budgets),
            "seeds": {str(b): _seeds(args, b == full) for b in budgets},
            "igd_goal": IGD_GOAL[name], "reference": ref.describe(),
            "region": ys.region.describe(), "full_range": ys.full.describe(),
            "date": datetime.date.today().isoformat(),
            "regenerate": f"python bench/bench_explore.py --problem {name}"
                          + (f" --level {args.level}" if tail else "")
                          + (f" --full-seeds {args.full_seeds}" if args.full_seeds else "")
                          + (" --ablation" if args.ablation else "")},
            digits=6)
        print(f"written {path}")
    runs.close()
    return verdicts


def _seeds(args: argparse.Namespace, full: bool) -> int:
    """Seeds per baseline at a budget: ``--full-seeds`` at the full one, if given."""
    return args.full_seeds if full and args.full_seeds is not None else args.seeds


def bound_sect42(args: argparse.Namespace) -> None:
    """What evaluations placed on the front can buy in Sect. 4.2, against the same yardstick.

    Sect. 4.2's front is the image of two faces of the box (k_p = 50 and k_d = 2). Two
    samplers that know this, with no evaluation spent on finding it: uniform lattices on
    both faces, and an oracle that evaluates a fine lattice (about 350,000 designs, not
    counted) and keeps one design per box of the *yardstick's own* normalised objectives, so
    that its points are spread evenly where the yardstick measures. Their scores, by the
    number of points kept, bound what any method that spends its evaluations on this front
    can reach.
    """
    import numpy as np

    from scmpaper.cellmapping.pareto import nondominated

    problem = pid_oscillator()
    ref, ys = _yardstick("sect42", problem)
    lo, hi = problem.bounds[:, 0], problem.bounds[:, 1]

    def face(axis: int, n1: int, n2: int) -> np.ndarray:
        j = [a for a in range(3) if a != axis]
        A, B = np.meshgrid(np.linspace(lo[j[0]], hi[j[0]], n1),
                           np.linspace(lo[j[1]], hi[j[1]], n2), indexing="ij")
        X = np.empty((A.size, 3))
        X[:, axis], X[:, j[0]], X[:, j[1]] = hi[axis], A.ravel(), B.ravel()
        return X

    rows = []
    for n in (60, 90, 130, 190, 368):  # 368: 156,518 designs, the paper's budget
        X = np.concatenate([face(0, n, int(0.6 * n)), face(2, int(0.8 * n), int(0.7 * n))])
        q = ys.score(problem.evaluate(X)).region
        rows.append(["uniform lattices on both faces", X.shape[0], q.shortfall, q.igd_plus])
    X = np.concatenate([face(0, 500, 300), face(2, 400, 350)])
    F = problem.evaluate(X)
    F = F[nondominated(F)]
    G = ys.region.scale(F)
    inside = np.all(np.isfinite(G), axis=1) & np.all(G <= 1.0, axis=1)
    F, G = F[inside], G[inside]
    for box in (0.02, 0.014, 0.01, 0.007):
        _, first = np.unique(np.floor(G / box).astype(np.int64), axis=0, return_index=True)
        q = ys.score(F[np.sort(first)]).region
        rows.append([f"oracle: one per box of {box} of the yardstick's scale", first.size,
                     q.shortfall, q.igd_plus])
    print("\nSect. 4.2: designs placed on the front's two faces, scored in the region")
    print(Table([Column("sampler", kind="text"), Column("points", fmt=",d"),
                 Column("HV shortfall", fmt=".3e"), Column("IGD+", fmt=".3e")], rows))
    if args.data:
        path = Path(args.data) / "explore_sect42_bound.csv"
        save_table(path, ["n_points", "shortfall", "igd"],
                   np.array([r[1:] for r in rows], dtype=float),
                   {"problem": problem.name, "names": [r[0] for r in rows],
                    "reference": ref.describe(), "region": ys.region.describe(),
                    "date": datetime.date.today().isoformat(),
                    "regenerate": "python bench/bench_explore.py --bound"}, digits=6)
        print(f"written {path}")


def main() -> None:
    restart_pinned()  # the notebooks' code paths: notebook 04 re-runs explore's rows
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", choices=SETUPS, action="append",
                    help="problem (repeatable; default all)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds per baseline (default 10)")
    ap.add_argument("--full-seeds", type=int, default=None,
                    help="seeds per baseline at the full budget (default: --seeds)")
    ap.add_argument("--level", choices=("both", "full", "tenth"), default="both",
                    help="the budgets: the full one, a tenth of it, or both (default)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--ablation", action="store_true", help="also explore without each part")
    ap.add_argument("--bound", action="store_true",
                    help="Sect. 4.2: what points placed on its front's faces can reach")
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[1] / "data"),
                    help="folder of the result tables (default the repository's data/; "
                         "'' writes none)")
    ap.add_argument("--store", default=str(cache.cache_dir() / "runs"),
                    help="folder keeping finished runs (default $SCMPAPER_CACHE/runs)")
    args = ap.parse_args()
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs (shared: "
          f"load average {os.getloadavg()[0]:.2f})")
    t0 = time.perf_counter()
    if args.bound:
        bound_sect42(args)
        return
    verdicts = {}
    for name in args.problem or list(SETUPS):
        verdicts |= compare(name, args)
    print()
    print(explore_tables.goal_table(
        verdicts, "The goal (it rests on the region scale; the full range beside it): "
                  "explore's HV shortfall below the best baseline's median (factor < 1), its "
                  "IGD+ at most the goal's factor of that baseline's median"))
    print(f"wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
