"""SCM + descent against NSGA-II and MOEA/D at equal cost, on held-out references, 10 seeds.

Every method gets the same objective evaluations: SCM's and its descent phase's added
together (16 descent evaluations a kept centre), and that many for each evolutionary run.
The runs are scored, **without being added to it**, against the problem's held-out
``"full"`` reference (:func:`scmpaper.paper.yardsticks.reference`: Sobol samples, archives
of evolutionary runs with seeds no judged run uses, lattices exactly on the faces the front
lies on, and for Sect. 4.1 a grid of the weights' ratios), in two scales: the problem's
region of interest (what the conclusions rest on) and the full range. Indicators: the HV
shortfall ``1 - HV / HV_ref`` beside the ratio, IGD+ to the reference thinned to one point
per box (box side per problem), and the unthinned IGD+ over a fixed subset of 20,000
reference points as a cross-check. The evolutionary results are their archives (the
non-dominated set of every design they evaluated); SCM alone returns its kept centres.
Once, for reference, NSGA-II seed 0 is also scored as pymoo returns it (``res.F``: the
non-dominated designs of its last population), beside the same seed's archive.

Problems and budgets (``--problem``, ``--level``):

* ``sect42``: 30 x 18 x 8 refined 3 x 3 x 3 + descent (``58k``: notebook 04's budget) and
  the paper's 7 x 7 x 7 + descent (``381k``);
* ``sect41``: the paper's 20 x 30 x 10 + descent (``7k``, notebook 04), 40 x 60 x 20
  (``50k``) and 80 x 120 x 40 (``387k``);
* ``dcmotor``: the filtered PID of notebook 05 (``examples/dc_motor.toml``, four
  objectives; about 0.8 ms a design, too costly for 381k evaluations ten times over):
  8 x 8 x 5 refined 2 x 2 x 2 (``2.5k``, 0.13 of notebook 05's budget), notebook 05's
  15 x 15 x 10 refined 3 x 3 x 3 (``18k``) and 15 x 15 x 10 refined 7 x 7 x 7 (``122k``, 6.6
  times it).

Finished runs are kept in ``$SCMPAPER_CACHE/runs`` (``--store``): an interrupted benchmark
resumes where it stopped. The two quality tables of each problem and level are written to
``data/comparison_<problem>_<level>.csv`` (``--data``), which notebook 04 shows.

Usage::

    python bench/bench_fair_comparison.py --problem sect42 --level 58k
    python bench/bench_fair_comparison.py --problem dcmotor --seeds 2    # a quick check
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import time
from pathlib import Path

from scmpaper._arithmetic import restart_pinned
from scmpaper.app.problem_files import load_spec
from scmpaper.app.results import save_table
from scmpaper.cellmapping import hybrid
from scmpaper.evaluation import cache, campaign
from scmpaper.paper import comparison_tables, lqr_foptd, pid_oscillator, yardsticks

LABELS = {"moead": "MOEA/D", "nsga2": "NSGA-II"}  # the slower first
DC_MOTOR = Path(__file__).resolve().parents[1] / "examples" / "dc_motor.toml"
DATA = Path(__file__).resolve().parents[1] / "data"
OURS = "SCM + descent"


def dc_motor():
    """The DC motor problem of notebook 05 (a module-level builder: it runs in workers)."""
    return load_spec(DC_MOTOR).problem


#: Per problem: builder, NSGA-II's infeasibility constraint, and SCM's options per level.
SETUPS = {
    "sect42": (pid_oscillator, False, {"58k": {"refine": [(3, 3, 3)]},
                                       "381k": {"refine": [(7, 7, 7)]}}),
    "sect41": (lqr_foptd, True, {"7k": {}, "50k": {"divisions": (40, 60, 20)},
                                 "387k": {"divisions": (80, 120, 40)}}),
    "dcmotor": (dc_motor, False, {"2.5k": {"divisions": (8, 8, 5), "refine": [(2, 2, 2)]},
                                  "18k": {"divisions": (15, 15, 10), "refine": [(3, 3, 3)]},
                                  "122k": {"divisions": (15, 15, 10), "refine": [(7, 7, 7)]}}),
}


def compare(name: str, level: str, args: argparse.Namespace) -> None:
    """One problem at one budget: the runs, the reference, the tables."""
    build, constraint, levels = SETUPS[name]
    problem = build()
    t_start = time.perf_counter()
    ours = hybrid.scm_descent(problem, budget=args.budget, **levels[level])
    budget = ours.n_evaluations
    pop = max(100, int(round(budget / 150, -2)))
    settings = {"nsga2": {"pop_size": pop, "constraint": constraint},
                "moead": {"pop_size": 100}}
    print(f"\n=== {problem.name}, level {level}: {budget:,} evaluations a run, {args.seeds} "
          f"seeds per algorithm, {args.workers} workers; load average "
          f"{os.getloadavg()[0]:.2f}", flush=True)
    print(comparison_tables.descent_table({OURS: ours}))

    runs = campaign.Campaign(args.workers, store=args.store)
    for alg in LABELS:
        for s in range(args.seeds):
            runs.submit(f"{name}-{level}", build, alg, budget, s, n_history=4,
                        **settings[alg])
    # once, for reference: what pymoo itself returns (the last population's front)
    runs.submit(f"{name}-{level}, res.F", build, "nsga2", budget, 0, n_history=1,
                archive=False, **settings["nsga2"])
    ref = yardsticks.reference(name, "full", problem=problem if name == "dcmotor" else None)
    print(f"\nreference ({'read from the cache; ' if ref.from_cache else ''}built in "
          f"{ref.seconds:.0f} s): {ref.describe()}")
    print(comparison_tables.reference_table(ref, seconds=True))
    ys = yardsticks.yardstick(ref, name)
    print(ys.describe())
    scores = runs.quality({f"{name}-{level}": ys, f"{name}-{level}, res.F": ys})
    outcomes = runs.outcomes()
    nsga2_seed0 = {"NSGA-II seed 0, archive": outcomes[f"{name}-{level}", "nsga2", 0].F,
                   "NSGA-II seed 0, res.F (last population)":
                       outcomes[f"{name}-{level}, res.F", "nsga2", 0].F}
    runs.close()

    labels = {alg: f"{label} pop {settings[alg]['pop_size']}" for alg, label in LABELS.items()}
    single = {"SCM": (ours.scm.n_evaluations, ours.scm.pareto_front), OURS: (budget, ours.F)}
    seconds = {"SCM": ours.scm_seconds, OURS: ours.scm_seconds + ours.descent_seconds}
    cases, by_scale = {}, {}
    for scale in ("region", "full range"):
        rows = comparison_tables.quality_rows(ys, single, outcomes, scores, f"{name}-{level}",
                                              labels, scale)
        rows += [comparison_tables.QualityRow.single(label, budget, ys.score(F).of(scale))
                 for label, F in nsga2_seed0.items()]
        for r in rows:
            r.seconds = seconds.get(r.name, r.seconds)
        print(f"\n{scale}: median [IQR] over the seeds for the MOEAs; time: median wall "
              "seconds per run")
        print(comparison_tables.quality_table(rows, seconds=True))
        cases[f"{name} {level}, {scale}"] = (rows, OURS)
        by_scale[scale] = rows
    print()
    print(comparison_tables.lead_table(cases))
    unthinned = {r: ys.region.igd_unthinned(F) for r, (_, F) in single.items()}
    for alg, label in LABELS.items():
        values = sorted(ys.region.igd_unthinned(o.F) for k, o in outcomes.items()
                        if k == (f"{name}-{level}", alg, k[2]))
        unthinned[f"{label} (median)"] = values[len(values) // 2]
    print("cross-check, unthinned IGD+ in the region (20,000 reference points): "
          + ", ".join(f"{k} {v:.3e}" for k, v in unthinned.items()))
    print(f"wall time {time.perf_counter() - t_start:.0f} s", flush=True)
    if args.data:
        columns, values, meta = comparison_tables.rows_to_values(by_scale)
        path = Path(args.data) / f"comparison_{name}_{level}.csv"
        save_table(path, columns, values, {
            **meta, "problem": problem.name, "level": level, "n_evaluations": budget,
            "seeds": args.seeds, "reference": ref.describe(),
            "region": ys.region.describe(), "full_range": ys.full.describe(),
            "date": datetime.date.today().isoformat(),
            "regenerate": f"python bench/bench_fair_comparison.py --problem {name} "
                          f"--level {level}"}, digits=6)
        print(f"written {path}")


def main() -> None:
    restart_pinned()  # the notebooks' code paths (scmpaper._arithmetic)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", choices=SETUPS, default="sect42")
    ap.add_argument("--level", help="one budget level of the problem (default: all)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds per algorithm (default 10)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--budget", type=int, default=16,
                    help="descent evaluations per kept centre (default 16)")
    ap.add_argument("--store", default=str(cache.cache_dir() / "runs"),
                    help="folder keeping finished runs (default $SCMPAPER_CACHE/runs)")
    ap.add_argument("--data", default=str(DATA),
                    help="folder of the result tables (default the repository's data/; "
                         "'' writes none)")
    args = ap.parse_args()
    levels = SETUPS[args.problem][2]
    if args.level is not None and args.level not in levels:
        ap.error(f"--level must be one of {list(levels)} for {args.problem}")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    for level in [args.level] if args.level else levels:
        compare(args.problem, level, args)


if __name__ == "__main__":
    main()
