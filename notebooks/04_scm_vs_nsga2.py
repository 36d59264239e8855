# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Beyond the paper: SCM, SCM with a descent, NSGA-II and MOEA/D at equal cost
#
# *In one line:* Does a genetic algorithm really miss what cell mapping finds? Both
# paper examples solved again by SCM, by SCM followed by a continuous descent phase, and
# by NSGA-II and MOEA/D (10 seeds each) with the same number of objective evaluations,
# all scored against reference fronts that none of them built; then the project's
# budgeted cell mapping, `explore`, against the same baselines and references.
#
# The paper (Hernández et al. 2013) shows what the simple cell mapping (SCM) method
# finds, but compares it with nothing; the usual tool for a three-objective design
# problem is an evolutionary algorithm. A comparison between methods names its budget,
# its reference and its normalisation; here is each, and why.
#
# **The budget.** Every method gets the same objective evaluations: SCM's and its
# descent phase's added together, and that many for each evolutionary run.
#
# **A held-out reference** (`scmpaper.evaluation.reference`, recipes in
# `scmpaper.paper.yardsticks`). Measured against the brute-force front of SCM's own
# grid, SCM looks best by construction; measured against a front that holds the judged
# runs' own points, a method is close to the points it put there itself. The reference
# here is built *before and apart from* every judged run, from designs that no judged
# run produced: a scrambled Sobol sample of the box; the archives of long NSGA-II and
# MOEA/D runs whose seeds no judged run uses (seeds from 10,000 on are reserved for
# references; the judged runs use 0–9); dense lattices *exactly on* the faces of the box
# that this front lies near, found from the data, and on the edges where they meet (the
# Pareto sets of both problems lie largely on faces, where neither a grid's centres nor
# a sample ever land); and for Sect. 4.1 a grid of the weight ratios $(Q_1/R, Q_2/R)$:
# the LQR gain, hence every objective, is the same for $(Q_1, Q_2, R)$ and
# $c\,(Q_1, Q_2, R)$, so the ratios are the design's true coordinates. For Sect. 4.2 it
# holds more than $10^6$ designs. The judged runs are scored against it **without being
# added to it**: a front that beats the reference somewhere has a hypervolume ratio
# above 1.
#
# **Where the numbers come from.** Twenty evolutionary runs per problem and budget, and
# references of millions of evaluated designs, take far longer than a book build (the
# tables' last column gives the time of each run; `BENCHMARKS.md` the time of each
# reference and the machine). They are computed by `bench/bench_fair_comparison.py`
# (resumable; the command is in each file), which writes the quality tables of each
# problem and budget to `data/comparison_<problem>_<level>.csv` with the reference, the
# scales and the seeds in the file's header (`data/README.md`). This notebook reads
# those files back; it reruns here the cheap, deterministic part — SCM and its descent
# phase, whose budget must equal the file's — and one NSGA-II run per problem for the
# pictures of the fronts.
#
# **A scale that no single design sets.** Objectives are normalised by an ideal and a
# nadir point. The nadir of a whole reference front is set by its worst points: in Sect.
# 4.2 a design whose response creeps up to the end of the horizon ($t_p = T_{ss}$ = 20
# s, $M_p = 0$) is Pareto optimal, and it squeezes the $t_p$ axis of every other front
# point ($t_p \le 0.3$ s) about a hundred times. The conclusions therefore rest on the
# problem's **region of interest** (stated with the problem: `pid_oscillator().region`,
# $t_p \le 1$ s and $e_{IAE} \le 1$ s; for Sect. 4.1, which states none, each objective
# up to the reference front's 99.5th percentile): the reference front cut to the region
# and normalised by what is left, the judged fronts cut to the same region. The
# full-range figures are given beside them.
#
# **The indicators** (moocore). The hypervolume (exact, reference point 1.1 on every
# normalised axis) as the ratio $HV / HV_{ref}$ and as the **shortfall**
# $1 - HV / HV_{ref}$: differences in the fourth decimal of the ratio become readable
# factors of the shortfall. **IGD+**, the mean distance from each reference point to the
# region the front dominates, to the reference **thinned to one point per box** of the
# normalised objective space (box side 0.01 for Sect. 4.2, 0.002 for Sect. 4.1, whose
# front is a set of curves, 0.02 for the four-objective DC motor of notebook 05): a
# densely sampled part of the reference no longer weighs more. Smaller is better for
# both.
#
# **What each method returns.** SCM: the centres of its kept cells. SCM + descent and
# the evolutionary algorithms: the non-dominated designs among *all* the designs they
# evaluated (an external archive, free in evaluations; for the descent that includes its
# difference points and line-search trials), see
# `scmpaper.evaluation.baseline.run_moea`. pymoo's own result (`res.F`, the last
# population's front) is much worse; it is scored once below.
#
# **The continuous phase after the grid** (`scmpaper.cellmapping.polish`). SCM's answers
# are snapped to its lattice. From the centre of every kept cell, `polish` takes steps
# of the steepest-descent method for several objectives of Fliege and Svaiter (2000) —
# the method the paper's direction (13)–(14) comes from, solved by the same exact
# solver: the Jacobian by forward differences in coordinates scaled to the box, the
# direction on the variables that are not held on a face of the box, and an Armijo line
# search that accepts a step only when *every* objective decreases (an objective on a
# plateau, such as $M_p = 0$, is left out of the direction and may not increase). A
# design stops when its direction vanishes (Pareto critical), when no trial step is
# accepted, or when its budget of evaluations (16 here) is spent; every evaluation is
# counted. `scmpaper.scm_descent(problem, budget=16, ...)` runs both phases.

# %%
import textwrap

import matplotlib.pyplot as plt
from IPython.display import display

import scmpaper
from scmpaper.app.problem_files import load_spec
from scmpaper.app.results import DATA, data_path, load_table
from scmpaper.cellmapping import hybrid
from scmpaper.evaluation import baseline
from scmpaper.evaluation.quality import SCALES
from scmpaper.paper import comparison_tables as tables
from scmpaper.paper import explore_tables, lqr_foptd, pid_oscillator
from scmpaper.paper.table import Column, Table
from scmpaper.show import comparison_figures

DESCENT_BUDGET = 16  # evaluations each kept centre may spend in the descent phase
OURS = "SCM + descent"
PROBLEMS = {"sect41": "Sect. 4.1", "sect42": "Sect. 4.2", "dcmotor": "DC motor"}
lqr, pid = lqr_foptd(), pid_oscillator()

# %% [markdown]
# ## The SCM runs, with and without the descent phase
#
# Sect. 4.1: the paper's 20 × 30 × 10 grid, no refinement. Sect. 4.2: the first grid 30
# × 18 × 8 refined once 3 × 3 × 3 — the split the Fig. 8 design points to (notebook 03),
# and the one that leaves most of the budget to the descent: refined 7 × 7 × 7 as in the
# paper, SCM alone uses 157,003 evaluations, more than this whole run with its descent.
# The paper's refinement followed by the descent (about 381,000 evaluations) is the
# second budget of Sect. 4.2 below.

# %%
scm41 = hybrid.scm_descent(lqr, budget=DESCENT_BUDGET)
scm42 = hybrid.scm_descent(pid, refine=[(3, 3, 3)], budget=DESCENT_BUDGET)
descent = tables.descent_table({"Sect. 4.1, 20x30x10": scm41,
                                "Sect. 4.2, 30x18x8 + 3x3x3": scm42})
display(descent.select(range(7)), descent.select([0, 7, 8, 9, 10]))

# %% [markdown]
# *Columns:* evaluations of SCM, of the descent and both; the kept centres the descent
# starts from, how many of them moved, the accepted steps in all; why the designs
# stopped; and the points of the archive. Most designs stop as Pareto critical after one
# or two steps — most of the Sect. 4.2 front lies on the faces $k_p = 50$ and $k_d = 2$
# of the box (notebook 03), where one or two free variables remain — so the descent
# spends well below its 16 a design. In Sect. 4.1 $t_p$ is a multiple of the 0.05 s
# sample time: piecewise constant, its difference quotients are 0 (a plateau, left out)
# or jumps, and few designs move.
#
# ## The comparisons, from `data/`
#
# Every file: one problem at one budget, every method at the same number of evaluations,
# 10 seeds (0–9) of NSGA-II (population about budget / 150, at least 100) and MOEA/D
# (pymoo's batched variant, 91 Das–Dennis directions, 20 neighbours), scored on the
# problem's held-out reference in both scales. Its header names the reference (every
# part and its size), the region and the full range (their ideal and nadir points, and
# the size of the thinned reference), and the command that wrote it.

# %%
comparisons = {}
for path in sorted(data_path("sect41").parent.glob("comparison_*.csv")):
    meta, columns, values = load_table(path)
    problem = PROBLEMS[path.stem.split("_")[1]]
    rows = tables.rows_from_values(meta, columns, values)
    comparisons[problem, meta["n_evaluations"]] = meta, rows
comparisons = dict(sorted(comparisons.items()))
for (problem, n), (meta, _) in comparisons.items():
    print(f"{problem}, {n:,} evaluations a run, {meta['seeds']} seeds ({meta['date']})")
    for text in (meta["regenerate"], "reference: " + meta["reference"],
                 "region: " + meta["region"], meta["full_range"]):
        print(textwrap.fill(text, 86, initial_indent="  ", subsequent_indent="    ",
                            break_on_hyphens=False))
    print()
for problem, run in (("Sect. 4.1", scm41), ("Sect. 4.2", scm42)):
    print(f"{problem}: SCM + descent here {run.n_evaluations:,} evaluations; "
          f"a file at that budget: {(problem, run.n_evaluations) in comparisons}")

# %% [markdown]
# The budgets of this notebook's SCM + descent runs are those of the files: the runs are
# deterministic, and the files' SCM rows are these runs.
#
# ## The quality tables
#
# Median [IQR] over the 10 seeds for the evolutionary algorithms; "points scored" counts
# a front's points inside the scale's region; "time per run": wall seconds (on a shared
# machine, see `BENCHMARKS.md`). The last two rows are NSGA-II's seed 0 alone, as its
# archive and as pymoo returns it (`res.F`).

# %%
for (problem, n), (_, rows) in comparisons.items():
    for scale in SCALES:
        display(tables.quality_table(rows[scale], seconds=True,
                                     caption=f"{problem}, {n:,} evaluations, {scale}"))

# %% [markdown]
# **pymoo's `res.F` is not the archive.** Scored on the same yardstick, NSGA-II's own
# result — the non-dominated designs of its last population — against the archive of
# every design the same run evaluated, in the region:

# %%
res_f = []
for (problem, n), (_, rows) in comparisons.items():
    by_name = {r.name: r for r in rows["region"]}
    archive = by_name["NSGA-II seed 0, archive"]
    last = by_name["NSGA-II seed 0, res.F (last population)"]
    res_f.append([f"{problem}, {n:,}", last.n_points, archive.n_points, last.shortfall,
                  archive.shortfall, last.shortfall / archive.shortfall, last.igd,
                  archive.igd])
Table([Column("case", kind="text"), Column("res.F points", fmt=",.0f"),
       Column("archive points", fmt=",.0f"), Column("res.F shortfall", fmt=".3e"),
       Column("archive shortfall", fmt=".3e"), Column("ratio", fmt=".0f"),
       Column("res.F IGD+", fmt=".3e"), Column("archive IGD+", fmt=".3e")],
      res_f, caption="region; NSGA-II seed 0")

# %% [markdown]
# Every evolutionary figure in this notebook, except these rows, is the archive's.
#
# ## Who leads at equal evaluations
#
# For each problem, budget and scale: SCM + descent against the best baseline (the
# algorithm with the smaller median over its seeds) in each indicator; the factor is
# ours / best baseline, so below 1 SCM + descent leads, above 1 the baseline does.

# %%
tables.lead_table({f"{problem}, {n:,} evaluations, {scale}": (rows[scale], OURS)
                   for (problem, n), (_, rows) in comparisons.items()
                   for scale in SCALES})

# %% [markdown]
# ## explore: cell mapping sized by a budget
#
# `scmpaper.explore(problem, budget=N)` is the project's budgeted cell mapping, built
# on the diagnosis above; `scmpaper.solve` stays the paper's method. From the budget it
# chooses a first grid, then spends the rest on four parts, each found from the
# objective values rather than declared:
#
# * **strata**: a kept cell on a face of the box seeds a cell grid *on* that face (and
#   on the edges where faces meet), whose centres lie exactly on it — where the Pareto
#   sets of Sect. 4.2 and of the DC motor largely are, and where no centre of a grid of
#   the box ever lands;
# * **the scale quotient**: a detector of directions along which the objectives do not
#   change; on Sect. 4.1 it finds the weights' scale invariance, and the search runs on
#   the ratios $(Q_1/R, Q_2/R)$;
# * **conservative deletion with recovery**: a cell is kept while it may hold a Pareto
#   point (several test points, a margin from its Jacobian), and the neighbours of kept
#   cells are looked at again each round;
# * **continuation**: a walk along the front from the kept cells, one step at a set
#   spacing in normalised objectives, the Fliege–Svaiter descent as corrector, then
#   restarts from the largest gaps;
#
# and it searches on tie-free surrogates of plateaus (the signed overshoot for
# $M_p = 0$), reporting the true objectives. Every evaluation is counted, finite
# differences included, and `n_evaluations` never exceeds the budget.
#
# **The comparison** is the one above: the held-out `"full"` references, the region of
# interest (the full range beside it), HV shortfall and thinned IGD+, NSGA-II and MOEA/D
# archives with the same evaluations. explore runs once per case (it is deterministic)
# with its defaults, at the budget of SCM + descent's files for Sect. 4.1 (7,019), the
# paper's 157,003 for Sect. 4.2, notebook 05's 18,441 for the DC motor, and at a tenth
# of each. The baselines' 10 seeds per case take too long for a book build;
# `bench/bench_explore.py` writes the scores to `data/explore_<problem>.csv` (the
# command is each file's `regenerate` line), with explore without each of its parts
# beside it (`--ablation`). The files are read here; explore's runs at the two budgets
# of this notebook are made live further down.

# %%
EXPLORE = {"Sect. 4.1": ("explore_sect41",),
           "Sect. 4.2": ("explore_sect42_tenth", "explore_sect42_full"),
           "DC motor": ("explore_dcmotor",)}
explored = {}  # per problem: budgets, the goal's IGD+ factor, the rows of each scale
for problem, names in EXPLORE.items():
    budgets, rows = [], {scale: [] for scale in SCALES}
    for name in names:
        meta, columns, values = load_table(DATA / f"{name}.csv")
        budgets += meta["budgets"]
        for scale, scale_rows in tables.rows_from_values(meta, columns, values).items():
            rows[scale] += scale_rows
        same = all(meta["reference"] == m["reference"] for (p, _), (m, _) in
                   comparisons.items() if p == problem)
        print(textwrap.fill(f"{name}.csv: {meta['date']}, seeds {meta['seeds']}; the "
                            f"reference of the comparison files above: {same}; "
                            f"{meta['regenerate']}", 78, break_on_hyphens=False))
    explored[problem] = sorted(budgets), meta["igd_goal"], rows

# %% [markdown]
# ### The goal, case by case
#
# The goal the project set for explore: at equal evaluations, an **HV
# shortfall below the best baseline's median** (factor below 1) **and a thinned IGD+ at
# most a quarter of it** on Sect. 4.1 and 4.2 (at most half on the DC motor), at both
# budgets. The best baseline is the one with the smaller median shortfall; its median
# [IQR] over the seeds is shown.

# %%
for scale in SCALES:
    cases = {}
    for problem, (budgets, factor, rows) in explored.items():
        for budget in budgets:
            at = [r for r in rows[scale] if r.name.endswith(f"@ {budget:,}")]
            cases[f"{problem}, {budget:,}"] = (at, f"explore @ {budget:,}", factor)
    goal = explore_tables.goal_table(
        cases, f"{scale}: explore against the best baseline's median")
    display(goal.select(range(6)), goal.select([0, 1, 6, 7, 8, 9]))

# %% [markdown]
# **In the region of interest the goal holds on Sect. 4.1 only**, at both budgets.
# explore leads NSGA-II on Sect. 4.2 by about half, not by the quarter asked, and loses
# the DC motor's hypervolume at its full budget:
#
# * **Sect. 4.1**: explore's HV shortfall and IGD+ are 0.15 and 0.15 times NSGA-II's
#   median at 7,019 evaluations (1.207e-04 against 8.071e-04; 5.008e-05 against
#   3.349e-04), and 0.07 and 0.06 times at 702: within the quarter. The scale quotient
#   turns the three weights into the two ratios that decide the design, and the walk
#   along the front does the rest.
# * **Sect. 4.2**: explore leads NSGA-II on both indicators at both budgets, but its
#   IGD+ is about half of NSGA-II's, not a quarter: at the paper's 157,003 evaluations
#   (10 seeds of each baseline) its shortfall is 0.49 and its IGD+ 0.52 times NSGA-II's
#   median (3.389e-04 against 6.942e-04 [6.0e-05]; 2.857e-04 against 5.500e-04
#   [2.0e-05]); at 15,700, 0.65 and 0.55 times. How far the quarter is is measured
#   below: it lies beyond what a uniform lattice of the whole budget on the front's two
#   faces reaches.
# * **The DC motor**: at 18,441 evaluations NSGA-II has the larger hypervolume:
#   explore's shortfall is 1.19 times its median (2.207e-02 against 1.857e-02
#   [1.7e-03]), while its IGD+ is 0.75 times (5.367e-03 against 7.161e-03): explore's
#   front lies closer to the reference on average but covers less of it. At 1,844
#   explore leads on both, 0.84 and 0.84 times, not by the half asked. Its front lies
#   mostly inside the box: at 18,441 the strata spend 3,290 evaluations and put 12
#   designs on the final front, the walk 11,387 and 3,509 designs (the phases further
#   down). Which part of the front it misses is not measured here.
#
# Over the full range the order of Sect. 4.2 changes, as for SCM + descent above:
# MOEA/D has the smaller median shortfall there; explore's is 1.80 times it at 15,700
# (it loses) and 0.99 times at 157,003 (a tie, inside MOEA/D's IQR), while its IGD+ is
# 0.18 and 0.07 times MOEA/D's; by the letter of the goal it holds there at 157,003.
# The DC motor's factors over the full range are close to the region's (1.33 and 0.76
# at 18,441).

# %% [markdown]
# ### Quality per evaluation
#
# Each method's median, in the region of interest, at every budget it was run at here:
# explore and the baselines from the files just read, SCM and SCM + descent (and the
# baselines at their budgets) from the comparison files above — the same reference and
# scale, as the line above each file says. Both axes are logarithmic; lower is better.

# %%
METHODS = ("explore", "SCM + descent", "SCM", "NSGA-II", "MOEA/D")
panels = {}
for problem, (_, _, rows) in explored.items():
    joined = rows["region"] + [r for (p, _), (_, rs) in comparisons.items()
                               if p == problem for r in rs["region"]]
    panels[problem] = explore_tables.budget_curves(joined, METHODS)
fig = comparison_figures.quality_by_budget(
    panels, "Region of interest: median over the seeds", emphasis="explore")
plt.show()

# %% [markdown]
# On Sect. 4.1 and 4.2 explore's line lies below every other method's at each of its
# budgets, but more evaluations still buy the baselines more: on Sect. 4.1 NSGA-II at
# 49,852 evaluations (shortfall 6.684e-05, IGD+ 2.963e-05) is ahead of explore at 7,019
# (1.207e-04, 5.008e-05). On Sect. 4.2 explore at 157,003 is ahead of NSGA-II and SCM +
# descent at 380,958 (shortfall 3.389e-04 against 4.074e-04 and 4.049e-04; IGD+
# 2.857e-04 against 3.532e-04 and 3.192e-04). On the DC motor the lines of explore and
# NSGA-II cross in hypervolume between the two budgets.

# %% [markdown]
# ### What each part buys
#
# explore without its strata, without conservative deletion and recovery, and without
# the continuation, at the same budgets (the evaluations of a part switched off go to
# the parts left), in the region of interest; the last two columns are each variant's
# factor over the full method's (above 1: the part helps).

# %%
VARIANTS = ("explore", "without strata", "without recovery", "without continuation")
ablation = explore_tables.ablation_table({
    f"{problem}, {budget:,}": {
        r.method: r.quality for r in rows["region"]
        if r.name.endswith(f"@ {budget:,}") and r.method in VARIANTS}
    for problem, (budgets, _, rows) in explored.items() for budget in budgets})
display(ablation)

# %% [markdown]
# What a part buys depends on the problem:
#
# * **The continuation** helps everywhere: without it the shortfall is 1.38 to 2.79
#   times explore's (Sect. 4.1 at 702 and the DC motor at 18,441).
# * **The strata** carry Sect. 4.1 (2.14 and 2.71 times without them; there they are
#   the faces of the quotient's box) and the DC motor (3.71 and 6.60). On Sect. 4.2,
#   whose Pareto set lies on two faces, they *cost*: without them the shortfall is 0.82
#   times explore's at 15,700 and 0.90 at 157,003, the IGD+ 1.00 and 0.97 — the walk,
#   which keeps to the bounds of the box, reaches the faces itself, and does more with
#   the face grids' evaluations.
# * **Conservative deletion with recovery** hardly changes Sect. 4.1 (0.99 on IGD+ at
#   7,019, 1.00 elsewhere), helps on the DC motor at 1,844 (1.26 on the shortfall, 0.97
#   on IGD+) and hardly at 18,441 (1.02), and costs on Sect. 4.2: without it the
#   shortfall is 0.78 times explore's at 15,700 and 0.80 at 157,003.
#
# On Sect. 4.2, then, explore's defaults are not its best variant: without recovery its
# shortfall at 157,003 would be 2.695e-04 instead of 3.389e-04, still short of a
# quarter of NSGA-II's IGD+ (its IGD+ 2.783e-04 against NSGA-II's 5.500e-04). The
# factors above are the defaults', the method as it is shipped.

# %% [markdown]
# ### What placing every evaluation on Sect. 4.2's front would reach
#
# Sect. 4.2's Pareto set lies on two faces of the box, $k_p = 50$ and $k_d = 2$
# (notebook 03). `bench/bench_explore.py --bound` scores, on the same reference and
# region, designs placed on those two faces *without spending a single evaluation on
# finding them*: uniform lattices on both faces, by their number of designs, and an
# oracle that evaluates a fine lattice (not counted) and keeps one design per box of
# the yardstick's own normalised objectives. The largest lattice has as many designs as
# the paper's budget.

# %%
meta, columns, values = load_table(DATA / "explore_sect42_bound.csv")
same = meta["reference"] == comparisons["Sect. 4.2", 58_083][0]["reference"]
print(textwrap.fill(f"explore_sect42_bound.csv: {meta['date']}; the reference of the "
                    f"files above: {same}; {meta['regenerate']}", 78,
                    break_on_hyphens=False))
display(Table([Column("designs on the faces", kind="text"),
               Column("designs", fmt=",.0f"), Column("HV shortfall", fmt=".3e"),
               Column("IGD+ (thinned)", fmt=".3e")],
              [[name, *v] for name, v in zip(meta["names"], values, strict=True)],
              caption="Sect. 4.2, region of interest"))
n, sf, igd = max((v for name, v in zip(meta["names"], values, strict=True)
                  if name.startswith("uniform")), key=lambda v: v[0])
for r in explored["Sect. 4.2"][2]["region"]:
    if r.name.endswith("@ 157,003") and r.method in ("explore", "NSGA-II"):
        print(f"the lattice of {n:,.0f} designs over {r.method}'s "
              f"{'median ' if r.seeded else ''}at 157,003: shortfall "
              f"{sf / r.shortfall:.2f}, IGD+ {igd / r.igd:.2f}")

# %% [markdown]
# **How far the quarter is on Sect. 4.2.** The 156,518 designs of the two lattices —
# about the paper's budget, every one of them *on* the faces that hold the Pareto set,
# none spent on finding them — have an HV shortfall 0.46 times and an IGD+ 0.60 times
# NSGA-II's median at 157,003: a quarter of NSGA-II's IGD+ is well below what the whole
# budget reaches on this yardstick when it is placed on the front uniformly. explore,
# which has to find the faces first, is level with that lattice: the lattice's
# shortfall is 0.93 times explore's and its IGD+ 1.16 times. The oracle, which spreads
# its designs evenly in the yardstick's own scale, reaches a smaller IGD+ than a lattice
# of about its size (5.906e-04 with 20,964 designs against 9.583e-04 with 19,604), so a
# better placement than uniform exists; its table stops at 20,964 designs, and how far
# an even spread of the whole budget would go is not measured here.

# %% [markdown]
# ### explore here
#
# explore's runs at Sect. 4.1's 7,019 evaluations, at Sect. 4.2's tenth (15,700) and
# at the DC motor's 18,441, made again here: the runs are deterministic, so they use
# the evaluations of the files' rows. Then its run at the 58,083 evaluations of this
# notebook's Sect. 4.2 SCM + descent, for the fronts below. What each phase spent, and
# how many designs of the final front it evaluated:

# %%
dc_motor = load_spec(DATA.parent / "examples" / "dc_motor.toml").problem
live = {"Sect. 4.1, 7,019": (lqr, 7_019), "Sect. 4.2, 15,700": (pid, 15_700),
        "DC motor, 18,441": (dc_motor, 18_441),
        f"Sect. 4.2, {scm42.n_evaluations:,}": (pid, scm42.n_evaluations)}
live = {case: scmpaper.explore(problem, budget, progress=False)
        for case, (problem, budget) in live.items()}
for case, run in list(live.items())[:3]:
    problem, budget = case.split(", ")
    row = next(r for r in explored[problem][2]["region"]
               if r.name == f"explore @ {budget}")
    print(f"{case}: explore here {run.n_evaluations:,} evaluations; the file's row "
          f"{row.n_evaluations:,}")
phases = explore_tables.phases_table(live)
display(phases.select([0, 1, 3, 5, 7, 9], "evaluations, by phase"),
        phases.select([0, 2, 4, 6, 8, 10], "designs of the final front, by phase"))

# %% [markdown]
# ## The fronts side by side, zoomed on the fine structure
#
# The $t_p$–$e_{IAE}$ projection at small $t_p$: SCM, SCM + descent, NSGA-II seed 0 (its
# archive, run here with the tables' budget, population and seed) and explore (its run
# of the phases table above), all four with the same budget.

# %%
nsga41 = baseline.run_moea(lqr, "nsga2", scm41.n_evaluations, 0, pop_size=100,
                           n_history=1)[1]
nsga42 = baseline.run_moea(pid, "nsga2", scm42.n_evaluations, 0, n_history=1,
                           pop_size=max(100, int(round(scm42.n_evaluations / 150, -2))),
                           constraint=False)[1]
fig = comparison_figures.fronts_side_by_side(
    None, {"SCM": scm41.scm.pareto_front, OURS: scm41.F, "NSGA-II seed 0": nsga41,
           "explore": live["Sect. 4.1, 7,019"].pareto_front},
    (0.82, 1.23), (0.640, 0.675), "Sect. 4.1: t_p vs e_IAE, t_p <= 1.2 s")
plt.show()
fig = comparison_figures.fronts_side_by_side(
    None, {"SCM + 3x3x3": scm42.scm.pareto_front, OURS: scm42.F,
           "NSGA-II seed 0": nsga42,
           "explore": live[f"Sect. 4.2, {scm42.n_evaluations:,}"].pareto_front},
    (0.093, 0.115), (0.044, 0.10), "Sect. 4.2: t_p vs e_IAE, t_p <= 0.115 s")
plt.show()

# %% [markdown]
# ## Conclusion
#
# Scored against held-out references that no judged run built, at equal evaluations
# (SCM's and the descent's added together), 10 seeds of each evolutionary algorithm
# (median and IQR), **in the region of interest** — the scale the conclusions rest on:
#
# * **Sect. 4.1, 7,019 evaluations: NSGA-II leads by far.** SCM + descent's HV shortfall
#   is 14.45 times and its thinned IGD+ 16.54 times NSGA-II's median (1.166e-02 against
#   8.071e-04 [IQR 1.3e-04]; 5.540e-03 against 3.349e-04 [3.8e-05]); the full range says
#   the same (14.96 and 16.37). SCM + descent is ahead of MOEA/D (shortfall 2.703e-02,
#   IGD+ 1.506e-02). The paper's grid keeps 65 cells; $t_p$, a multiple of the 0.05 s
#   sample time, is piecewise constant in the weights, so the descent's difference
#   quotients are 0 or jumps; and the weights' scale invariance makes a
#   three-dimensional grid sample a two-dimensional family of designs.
# * **Sect. 4.1, 49,852 evaluations** (a 40 × 60 × 20 grid, then the descent):
#   **NSGA-II's lead grows**: SCM + descent's shortfall is 68.64 and its thinned IGD+
#   71.31 times NSGA-II's median (4.588e-03 against 6.684e-05 [1.0e-05]; 2.113e-03
#   against 2.963e-05 [2.5e-06]). MOEA/D is last (shortfall 2.042e-02).
# * **Sect. 4.2, 58,083 evaluations: NSGA-II leads**, by a sixth in HV shortfall and a
#   quarter in IGD+: SCM + descent's shortfall is 1.16 and its thinned IGD+ 1.26 times
#   NSGA-II's median (1.533e-03 against 1.317e-03 [1.2e-04]; 1.164e-03 against 9.225e-04
#   [4.7e-05]). MOEA/D is last, far behind both (shortfall 9.792e-03, IGD+ 6.311e-03).
#   SCM alone on the same grid, at 15,965 evaluations, does not match NSGA-II at 58,083:
#   its IGD+ is 3.423e-03.
# * **Sect. 4.2, 380,958 evaluations** (the paper's 7 × 7 × 7 refinement, then the
#   descent): **SCM + descent leads in IGD+ and ties in hypervolume.** Its thinned IGD+
#   is 0.90 times NSGA-II's median (3.192e-04 against 3.532e-04 [8.2e-06], well outside
#   NSGA-II's IQR); its shortfall 0.99 times (4.049e-04 against 4.074e-04 [1.8e-05],
#   inside the IQR: a tie). MOEA/D is last again (shortfall 7.281e-03, IGD+ 4.268e-03).
#   The descent is what does it: SCM alone at the paper's settings, 157,003 evaluations,
#   has a shortfall of 1.945e-03 and an IGD+ of 1.434e-03.
# * **The DC motor of notebook 05, 18,243 evaluations** (its 15 × 15 × 10 grid refined 3
#   × 3 × 3, then the descent; four objectives): **NSGA-II leads by far.** SCM +
#   descent's shortfall is 8.43 times and its thinned IGD+ 3.96 times NSGA-II's median
#   (1.582e-01 against 1.877e-02 [1.7e-03]; 2.841e-02 against 7.181e-03 [1.9e-04]); the
#   full range says the same (9.77 and 4.20). MOEA/D is last (shortfall 1.627e-01, IGD+
#   6.326e-02).
# * **Over the full range the order of Sect. 4.2 flips**, and this is why it is not the
#   scale the conclusions rest on: there SCM + descent leads both baselines at 58,083
#   evaluations (shortfall 0.66 times MOEA/D's, which has the better hypervolume of the
#   two there; IGD+ 0.70 times NSGA-II's; at 380,958 it leads in both scales, over the
#   full range by 0.45 and 0.61). One reference design with $t_p = T_{ss}$ = 20 s
#   stretches the $t_p$ axis from the region's 0.09399..0.2888 s to 0.09399..20 s, and
#   the $t_p$ structure of the front — where the methods differ — shrinks into a sliver
#   at its start.
# * **pymoo's `res.F` is far worse than the archive** of the same run: in Sect. 4.2 its
#   shortfall is 12 times the archive's at 58,083 evaluations (1.599e-02 against
#   1.331e-03, from 399 points against 30,841) and 13 times at 380,958; in Sect. 4.1 8
#   times at 7,019 evaluations and 13 times at 49,852, in the DC motor 6 times. Every
#   evolutionary figure here, but those rows, is the archive's.
#
# **On the paper's claim** that a genetic algorithm may miss parts of the front: these
# numbers do not support it for NSGA-II, whose archive's thinned IGD+ in the region —
# the mean distance of the held-out reference's boxes from what it dominates — is
# between 2.963e-05 and 9.225e-04 of the normalised range in Sect. 4.1 and 4.2 at every
# budget here (7.181e-03 in the four-objective DC motor, where SCM + descent's is
# 2.841e-02); MOEA/D's hypervolume in the region is below NSGA-II's in every case. What
# SCM offers is a deterministic, complete picture of the front on its grid from one run.
# At equal cost, measured on a scale that no single design sets, SCM + descent leads
# nowhere in Sect. 4.1 (7,019 and 49,852 evaluations), at 58,083 in Sect. 4.2 nor in the
# DC motor; at the paper's own resolution with the descent added (380,958) it draws
# level with NSGA-II's hypervolume and passes its IGD+ by a tenth.
#
# **explore**, the project's budgeted cell mapping, on the same references and in the
# same region, leads where SCM + descent does not, though not everywhere by the margin
# the project set for it. On Sect. 4.1 it meets that margin: its shortfall and IGD+ are
# 0.15 and 0.15 times NSGA-II's median at 7,019 evaluations, 0.07 and 0.06 at 702. On
# Sect. 4.2 it leads NSGA-II by about half (0.49 and 0.52 at the paper's 157,003, with
# 10 seeds of each baseline; 0.65 and 0.55 at 15,700), not by the quarter asked, which
# lies below what a uniform lattice of the whole budget on the front's two faces
# reaches (0.46 and 0.60 times NSGA-II's median); there its recovery and its face grids
# cost more than they buy. On the DC motor NSGA-II keeps the larger hypervolume at
# 18,441 evaluations (explore's shortfall 1.19 times its median, its IGD+ 0.75 times);
# at 1,844 explore leads on both by 0.84 and 0.84, not by half.
