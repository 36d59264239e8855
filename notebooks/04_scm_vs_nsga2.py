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
# all scored against reference fronts that none of them built.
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

from scmpaper.app.results import data_path, load_table
from scmpaper.cellmapping import hybrid
from scmpaper.evaluation import baseline
from scmpaper.evaluation.quality import SCALES
from scmpaper.paper import comparison_tables as tables
from scmpaper.paper import lqr_foptd, pid_oscillator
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
# ## The fronts side by side, zoomed on the fine structure
#
# The $t_p$–$e_{IAE}$ projection at small $t_p$: SCM, SCM + descent, and NSGA-II seed 0
# (its archive, run here with the tables' budget, population and seed).

# %%
nsga41 = baseline.run_moea(lqr, "nsga2", scm41.n_evaluations, 0, pop_size=100,
                           n_history=1)[1]
nsga42 = baseline.run_moea(pid, "nsga2", scm42.n_evaluations, 0, n_history=1,
                           pop_size=max(100, int(round(scm42.n_evaluations / 150, -2))),
                           constraint=False)[1]
fig = comparison_figures.fronts_side_by_side(
    None, {"SCM": scm41.scm.pareto_front, OURS: scm41.F, "NSGA-II seed 0": nsga41},
    (0.82, 1.23), (0.640, 0.675), "Sect. 4.1: t_p vs e_IAE, t_p <= 1.2 s")
plt.show()
fig = comparison_figures.fronts_side_by_side(
    None, {"SCM + 3x3x3": scm42.scm.pareto_front, OURS: scm42.F,
           "NSGA-II seed 0": nsga42},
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
#   is 14.61 times and its thinned IGD+ 16.31 times NSGA-II's median (1.167e-02 against
#   7.983e-04 [IQR 3.7e-05]; 5.556e-03 against 3.405e-04 [3.2e-05]); the full range says
#   the same (14.86 and 16.31). SCM + descent is ahead of MOEA/D (shortfall 2.737e-02,
#   IGD+ 1.366e-02). The paper's grid keeps 65 cells; $t_p$, a multiple of the 0.05 s
#   sample time, is piecewise constant in the weights, so the descent's difference
#   quotients are 0 or jumps; and the weights' scale invariance makes a
#   three-dimensional grid sample a two-dimensional family of designs.
# * **Sect. 4.1, 49,852 evaluations** (a 40 × 60 × 20 grid, then the descent):
#   **NSGA-II's lead grows**: SCM + descent's shortfall is 66.76 and its thinned IGD+
#   71.72 times NSGA-II's median (4.582e-03 against 6.864e-05 [1.3e-05]; 2.121e-03
#   against 2.957e-05 [1.8e-06]). MOEA/D is last (shortfall 2.000e-02).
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
#   1.331e-03, from 399 points against 30,841) and 13 times at 380,958; in Sect. 4.1 7
#   times at 7,019 evaluations and 20 times at 49,852, in the DC motor 6 times. Every
#   evolutionary figure here, but those rows, is the archive's.
#
# **On the paper's claim** that a genetic algorithm may miss parts of the front: these
# numbers do not support it for NSGA-II, whose archive's thinned IGD+ in the region —
# the mean distance of the held-out reference's boxes from what it dominates — is
# between 2.957e-05 and 9.225e-04 of the normalised range in Sect. 4.1 and 4.2 at every
# budget here (7.181e-03 in the four-objective DC motor, where SCM + descent's is
# 2.841e-02); MOEA/D's hypervolume in the region is below NSGA-II's in every case. What
# SCM offers is a deterministic, complete picture of the front on its grid from one run.
# At equal cost, measured on a scale that no single design sets, SCM + descent leads
# nowhere in Sect. 4.1 (7,019 and 49,852 evaluations), at 58,083 in Sect. 4.2 nor in the
# DC motor; at the paper's own resolution with the descent added (380,958) it draws
# level with NSGA-II's hypervolume and passes its IGD+ by a tenth.
