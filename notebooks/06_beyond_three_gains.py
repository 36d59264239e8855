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
# # Beyond three gains: the same plant with 3, 4, 5 and 6 controller parameters
#
# *In one line:* what each added design variable costs a grid method, how a genetic
# algorithm does at the same cost, and the blocked solver that takes cell mapping to 10⁸
# cells — and where cell mapping stops being the right tool.
#
# Both of the paper's problems have three design variables. A control engineer's next
# question is a fourth or a fifth: a derivative filter, set-point weights. Here the
# oscillator of Sect. 4.2 ($\omega_n = 5$, $\zeta = 0.01$, the paper's objectives $t_p$,
# $M_p$, $e_{IAE}$ over $T_{ss} = 20$ s) is designed under the two-degree-of-freedom
# filtered PID
#
# $$u = k_p\,(b\,r - y) + k_i \int (r - y)\,dt + k_d\,\frac{s}{1 + T_f s}\,(c\,r - y),$$
#
# whose limit $T_f \to 0$, $b = 1$, $c = 0$ is the paper's law (24). Each rung of the
# ladder adds one variable to the box of the one before:
#
# | q | structure | design variables | added to the box |
# |---|---|---|---|
# | 3 | `pid` | $k_p, k_i, k_d$ | the paper's box (25) |
# | 4 | `pidf_t` | $+\,T_f$ | $T_f \in [0.002, 0.05]$ s, the derivative filter |
# | 5 | `pidf_tb` | $+\,b$ | $b \in [0, 1]$, set-point weight of the proportional term |
# | 6 | `pidf_tbc` | $+\,c$ | $c \in [0, 1]$, set-point weight of the derivative term |
#
# The set-point weights do not move the closed-loop poles; they shape the response to
# the reference: $b < 1$ softens the proportional kick, $c > 0$ adds a derivative one.
# The problems are `scmpaper.paper.oscillator_gains(q)`; their closed loops are
# checked against python-control's block algebra in
# `tests/problems/test_more_gains.py`, and one of them here.

# %%
import functools
import textwrap
import time

import control
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

import scmpaper as scm
from scmpaper.app.results import DATA, load_table
from scmpaper.app.warmup import warm_up, warm_up_line
from scmpaper.cellmapping.memory import round_bytes
from scmpaper.control.continuous import step_response
from scmpaper.evaluation import campaign, dimension
from scmpaper.evaluation.quality import SCALES
from scmpaper.paper import (
    comparison_tables,
    explore_tables,
    oscillator_gains,
    yardsticks,
)
from scmpaper.paper.table import Column, Table
from scmpaper.show import ladder_figures

Q = (3, 4, 5, 6)
# half the paper's 30 x 18 x 8 per axis, so that q = 6 fits the time
GAINS = (15, 9, 4)
SEEDS = {3: range(10), 4: range(10), 5: range(10), 6: range(5)}  # NSGA-II's, per q
problems = {q: oscillator_gains(q, gain_divisions=GAINS, refine=[(2,) * q]) for q in Q}
Table([Column("q", fmt="d"), Column("structure", kind="text"),
       Column("first grid", kind="text"), Column("cells", fmt=",d"),
       Column("variables", kind="text")],
      [[q, p.controller, " x ".join(map(str, p.divisions)), int(np.prod(p.divisions)),
        ", ".join(p.variable_names)] for q, p in problems.items()])

# %% tags=["nbval-ignore-output"]
print(warm_up_line(warm_up()))

# %% [markdown]
# One six-parameter design checked with python-control: $C(s)$ and $C_r(s)$ built from
# transfer functions, the loop closed by block algebra, its step responses of $y$ and
# $u$ against the package's closed-form ones.

# %%
x = np.array([45.0, 5.0, 1.8, 0.01, 0.8, 0.6])
p6 = problems[6]
s = control.tf("s")
kp, ki, kd, tf, b, c = x
C = kp + ki / s + kd * s / (1 + tf * s)
Cr = kp * b + ki / s + c * kd * s / (1 + tf * s)
t = np.linspace(0.0, 2.0, 2001)
y_ref = control.step_response(
    control.minreal(Cr * p6.plant / (1 + C * p6.plant), verbose=False), t).outputs
u_ref = control.step_response(
    control.minreal(Cr / (1 + C * p6.plant), verbose=False), t).outputs
loop = p6.closed_loop(x[None])
y = step_response(loop.A, loop.B, loop.C, loop.D, t)[0]
u = step_response(loop.A, loop.B, loop.Cu, loop.Du, t)[0]
print("y agrees to 1e-10:", bool(np.abs(y - y_ref).max() < 1e-10))
print("u agrees to 1e-10 of its peak:",
      bool(np.abs(u - u_ref).max() < 1e-10 * np.abs(u).max()))
print(f"u(0+) = {u[0]:.1f} = k_p b + k_d c / T_f = {kp * b + kd * c / tf:.1f}")

# %% [markdown]
# ## What each added variable costs SCM
#
# Every rung is solved on its first grid and then refined once, each kept cell split in
# two along every axis ($2^q$ subcells), with the centre step rule of the descent map.
# The first grid is half the paper's resolution in the gains (15 × 9 × 4) so that the
# six-parameter rung fits the notebook's time; `BENCHMARKS.md` has the paper's 30 × 18 ×
# 8 (up to q = 6, 622,080 cells).

# %%
scm_runs, seconds = {}, {}
for q, p in problems.items():
    t0 = time.perf_counter()
    scm_runs[q] = scm.solve(p, progress=False)
    seconds[q] = time.perf_counter() - t0
comparison_tables.ladder_costs_table(scm_runs)

# %% tags=["nbval-ignore-output"]
Table([Column("q", fmt="d"), Column("SCM", "s", fmt=".2f"),
       Column("per evaluation", "us", fmt=".1f"),
       Column("in the objectives", "s", fmt=".2f")],
      [[q, seconds[q], 1e6 * seconds[q] / r.n_evaluations, r.fun_seconds]
       for q, r in scm_runs.items()], caption="warm runs")

# %% [markdown]
# Three things grow with q, and one does not:
#
# * **cells and evaluations** grow by the cells of the new axis (6, 6, 4 here): 540 →
#   3,240 → 19,440 → 77,760 on the first grid, and the refinement multiplies each kept
#   cell by $2^q$ (8 → 64 subcells);
# * **the share of candidates** — cells that no step of the descent map leaves — is
#   large, 52 to 96 % of the first grid, and most of it from q = 5 on. The objectives
#   are flat along much of the box ($M_p = 0$ over large regions, and $b$, $c$ barely
#   move $e_{IAE}$ where the response is slow), so the finite-difference descent
#   direction is zero or no neighbour dominates; the map then does little more than the
#   brute-force filter would;
# * **time** grows with the evaluations (the objectives are most of it);
# * **the Pareto set does not grow like the grid**: 444 cells at q = 3, 104 and 121 at q
#   = 4 and 5, 923 at q = 6. The front in objective space is the same kind of surface
#   for every q; what the extra variables change is which designs reach it, and a coarse
#   grid in more dimensions samples it more thinly.

# %% [markdown]
# ## The blocked solver: the same cells in bounded memory
#
# `scm.solve` holds every cell of a round at once (the estimate below).
# `scm.solve_blocked` cuts each round into blocks of the grid, evaluates each with a
# halo one cell deep (the longest step of the map), keeps the cells that no step leaves
# and filters them where they are; only those travel to one final filter. Refinement
# rounds cut the kept cells' subcells the same way. The result is `solve`'s, cell for
# cell. With `client=` the blocks run on a Dask cluster (see the README); here they run
# one after another in this process, with a budget of 4 MiB a block. The halos cost
# evaluations, the more the smaller the blocks and the more the dimensions: a block of
# $n^5$ cells holds $(n + 2)^5$ with its halo, so the tiny blocks here evaluate the
# first grid about three times (the last column below), the benchmark's blocks of
# 2 GiB far less (`BENCHMARKS.md`).

# %%
p5 = problems[5]
blocked = scm.solve_blocked(p5, max_memory=4 * 2**20, progress=False)
whole = scm_runs[5]
mib = round_bytes(whole.rounds[0].n_cells, 5, 3) / 2**20
print(f"in memory: round 0 needs about {mib:.0f} MiB; blocked: at most 4 MiB a block")
print("same Pareto cells:", np.array_equal(blocked.cells, whole.cells),
      "| same front:", np.array_equal(blocked.pareto_front, whole.pareto_front))
big = 40**5  # the first round of bench/bench_blocked.py (q = 5, k = 3)
print(f"a round of 40^5 = {big:,} cells in memory: about "
      f"{round_bytes(big, 5, 3) / 2**30:.0f} GiB ({round_bytes(1, 5, 3)} bytes a cell)")
Table([Column("round on cells", fmt=",d"), Column("candidates, blocked", fmt=",d"),
       Column("candidates, in memory", fmt=",d"),
       Column("evaluations, blocked", fmt=",d"),
       Column("x in memory (the halos)", fmt=".2f")],
      [[w.n_cells, b.n_candidates, w.n_candidates, b.n_evaluations,
        b.n_evaluations / w.n_evaluations]
       for w, b in zip(whole.rounds, blocked.rounds, strict=True)])

# %% [markdown]
# How far it goes is measured by `bench/bench_blocked.py`: a first round of
# **$40^5 \approx 10^8$ cells** of a cheap analytic five-variable problem, blocked on a
# `LocalCluster` of two worker processes with a budget of 2 GiB a block.
# `BENCHMARKS.md` has its time, its evaluations per cell with the halos and the peak
# memory of each process, with the machine they were measured on. In memory the same
# round would need the estimate printed above, more than most machines have; blocked,
# each worker needs its block budget and the driver little more than the kept cells.
# Memory stops being the limit; the number of cells does not.

# %% [markdown]
# ## SCM against NSGA-II at equal evaluations
#
# For each rung, NSGA-II (pymoo) gets exactly SCM's evaluations (first grid plus
# refinement), ten seeds (five at q = 6, whose runs take longest;
# `bench/bench_beyond.py` runs ten at every q at the paper's resolution), a population
# of budget / 150 (at least 100), and returns its archive: the non-dominated designs
# among everything it evaluated.
#
# *The yardstick* (as in notebook 04, `scmpaper.paper.yardsticks`): each rung is scored
# against a **held-out reference of its own q**, built from no judged run: a Sobol
# sample of its box, the archive of one NSGA-II run with a seed no judged run uses
# (10,000; the judged seeds are 0–9) and a budget several times the rung's (15,000,
# 30,000, 80,000 and 150,000 evaluations for q = 3 ... 6), and lattices exactly on the
# faces of the box that front lies near and where they meet. The judged fronts are
# scored without being added to it. Its **region of interest** is the problem's,
# $t_p \le 1$ s and $e_{IAE} \le 1$ s (slow creeping responses with $t_p = T_{ss}$ sit
# on the front only through their $M_p = 0$, and would set the scale); the full range is
# given beside it. Indicators: the hypervolume shortfall $1 - HV / HV_{ref}$ (reference
# point 1.1) and IGD+ to the reference thinned to one point per box of 0.01
# (normalised).

# %%
budgets = {q: r.n_evaluations for q, r in scm_runs.items()}
moea = campaign.Campaign(workers=2)
for q in sorted(Q, reverse=True):  # the longest runs first
    for seed in SEEDS[q]:
        problem = functools.partial(oscillator_gains, q, gain_divisions=GAINS)
        moea.submit(f"q{q}", problem, "nsga2", budgets[q], seed, n_history=1,
                    pop_size=max(100, budgets[q] // 150), constraint=False)
refs = {q: yardsticks.reference("ladder", "book", q=q) for q in Q}
rulers = {q: yardsticks.yardstick(refs[q], "ladder") for q in Q}
outcomes = moea.outcomes()
moea.close()
Table([Column("q", fmt="d"), Column("reference designs", fmt=",d"),
       Column("from evaluations", fmt=",d"), Column("faces", kind="text"),
       Column("region of interest", kind="text")],
      [[q, refs[q].front.shape[0], refs[q].n_evaluations, ", ".join(refs[q].faces),
        rulers[q].region.describe()] for q in Q])

# %% tags=["nbval-ignore-output"]
print("references built in",
      ", ".join(f"q = {q}: {refs[q].seconds:.1f} s" for q in Q))
if refs[Q[0]].from_cache:
    print("(read from the cache: the builds' times)")

# %%
fronts = {("SCM", q, 0): r.pareto_front for q, r in scm_runs.items()}
fronts |= {("NSGA-II", int(key[1:]), seed): o.F
           for (key, _, seed), o in outcomes.items()}
scores = {k: rulers[k[1]].score(F) for k, F in fronts.items()}
for scale in SCALES:
    t = comparison_tables.ladder_quality_table(budgets, {k: s.of(scale)
                                                         for k, s in scores.items()})
    display(t.select([0, 1, 2, 3, 7, 8], f"{scale}: SCM, and SCM / NSGA-II's median"),
            t.select([0, 4, 5, 6], f"{scale}: NSGA-II, median [IQR] over its seeds"))

# %% [markdown]
# Where the added variables end up, in the region of interest (10 %, 50 % and 90 %
# quantiles over each Pareto set; NSGA-II seed 0):

# %%
ROI = (1.0, np.inf, 1.0)
for q in Q[1:]:
    nsga = outcomes[f"q{q}", "nsga2", 0]
    display(comparison_tables.added_variables_table(
        problems[q].variable_names,
        {"SCM": (scm_runs[q].pareto_set, scm_runs[q].pareto_front),
         "NSGA-II": (nsga.X, nsga.F)}, ROI))

# %% tags=["nbval-ignore-output"]
Table([Column("q", fmt="d"), Column("NSGA-II, a run (median)", "s", fmt=".1f"),
       Column("SCM", "s", fmt=".2f")],
      [[q, np.median([o.seconds for (k, _, _), o in outcomes.items() if k == f"q{q}"]),
        seconds[q]] for q in Q], caption="warm runs")

# %%
ladder_figures.ladder_figure(scm_runs, {k: s.region for k, s in scores.items()},
                             refs[6].front, ROI, outcomes["q6", "nsga2", 0].F,
                             "NSGA-II q = 6, seed 0")
plt.show()

# %% [markdown]
# ## explore: cell mapping sized by a budget, at the same evaluations
#
# `scm.explore(problem, budget)` is the project's budgeted cell mapping. It
# spends a tenth of the budget on a first grid and one round of the paper's method; then
# it keeps every cell that may hold a Pareto point (no evaluated design dominates the
# cell's lower bound from a Lipschitz estimate) while subdividing, and re-examines the
# neighbours of the kept cells; faces of the box that the kept cells end on, confirmed
# by a few evaluations moved onto each, get cell grids of their own, centres exactly on
# the face; the rest walks the front from its non-dominated designs (a predictor on the
# front's tangent space, a Fliege–Svaiter corrector, variables on a face held there)
# with a spacing in objectives normalised over the problem's region of interest. Every
# evaluation is counted, its differences included. Here each rung's explore gets the
# rung's SCM budget, the one NSGA-II got, and is scored against the same held-out
# references.

# %%
explored, explore_seconds = {}, {}
for q in Q[1:]:
    t0 = time.perf_counter()
    explored[q] = scm.explore(oscillator_gains(q, gain_divisions=GAINS), budgets[q],
                              progress=False)
    explore_seconds[q] = time.perf_counter() - t0
phases = explore_tables.phases_table({f"q = {q}": r for q, r in explored.items()})
display(phases.select([0, 1, 3, 5, 7, 9], "evaluations, by phase"),
        phases.select([0, 2, 4, 6, 8, 10], "designs of the final front, by phase"))
early = {q: sum(p.n_evaluations for p in r.phases if p.name in ("grid", "cells"))
         / r.n_evaluations for q, r in explored.items()}
print("share of the evaluations spent by the first grid and its subdivision:",
      ", ".join(f"q = {q}: {100 * v:.0f} %" for q, v in early.items()), sep="\n  ")

# %% tags=["nbval-ignore-output"]
print(", ".join(f"q = {q}: explore {explore_seconds[q]:.1f} s" for q in Q[1:]))

# %%
lead = {}
for scale in SCALES:
    cases = [f"q = {q}" for q in Q[1:]]
    t = explore_tables.explore_table(
        dict(zip(cases, (budgets[q] for q in Q[1:]), strict=True)),
        {c: rulers[q].score(explored[q].pareto_front).of(scale)
         for c, q in zip(cases, Q[1:], strict=True)},
        {c: {"SCM": [scores["SCM", q, 0].of(scale)],
             "NSGA-II": [s.of(scale) for k, s in scores.items()
                         if k[:2] == ("NSGA-II", q)]}
         for c, q in zip(cases, Q[1:], strict=True)})
    display(t.select([0, 1, 2, 3, 4, 5], f"{scale}: explore and SCM"),
            t.select([0, 6, 7, 8, 9, 10],
                     f"{scale}: NSGA-II (median [IQR] over its seeds), explore / best"))
    lead[scale] = {q: (row[-3], row[-2], row[-1])
                   for q, row in zip(Q[1:], t.rows, strict=True)}


def verdict(best, sf, igd):
    """Who leads on both indicators, or a split."""
    return ("explore leads" if sf < 1 and igd < 1 else
            f"{best} leads" if sf > 1 and igd > 1 else "split")


Table([Column("q", fmt="d"), Column("scale", kind="text"),
       Column("best baseline", kind="text"),
       Column("shortfall explore / best", fmt=".2f"),
       Column("IGD+ explore / best", fmt=".2f"),
       Column("verdict", kind="text")],
      [[q, scale, best, sf, igd, verdict(best, sf, igd)]
       for scale in SCALES for q, (best, sf, igd) in lead[scale].items()])

# %% [markdown]
# Read per rung, in the region of interest, which is what the comparison rests on:
#
# * **q = 4**: explore's HV shortfall is 0.45 times NSGA-II's median, but its thinned
#   IGD+ 1.09 times: it covers the front's extent better and lies a little further from
#   it. A split, not a lead.
# * **q = 5**: explore leads on both: its shortfall is below zero (-0.13 times NSGA-II's
#   median: its front dominates part of this reference, which is not dense enough there
#   to judge it), its IGD+ 0.84 times NSGA-II's median.
# * **q = 6**: NSGA-II leads on both, explore's shortfall 1.31 times and its IGD+ 1.89
#   times NSGA-II's median. At 100,130 evaluations in six dimensions, explore's first
#   grid and its one subdivision take a fifth of the budget (the share printed under
#   the phases tables) and put almost nothing on the front; the walk along the front
#   does the rest from a late start.
#
# Over the full range explore leads at q = 4 and 5 (0.46 and 0.87 times, -0.76 and 0.46
# times) and loses at q = 6 by 180.90 times on the shortfall and 4.26 times on IGD+:
# outside the region of interest, explore's six-parameter front misses much of what
# NSGA-II's archive reaches. The phases tables say where explore's front comes from: on
# these rungs mostly from the walk along the front, little from the grids, whose cells
# in four to six dimensions are too coarse to land on a front that lies mostly inside
# the box.

# %% [markdown]
# ### On the larger held-out references, with MOEA/D and a tenth of the budget
#
# The goal the project set for explore is stated on the `"full"` references of
# `scmpaper.paper.yardsticks` (larger than the notebook's: a 2^15 Sobol sample, NSGA-II
# and MOEA/D archives of 400,000 evaluations each with held-out seeds, lattices on the
# faces; same region of interest, same indicators): at equal evaluations a **smaller HV
# shortfall than the best baseline's median and at most half its thinned IGD+**, at the
# rung's budget and at a tenth of it. Those runs (10 seeds each of NSGA-II and MOEA/D at
# q = 4 and 5, each scored against a reference of hundreds of thousands of evaluations)
# are too long for a notebook; `bench/bench_explore.py` writes their scores to
# `data/explore_ladder4.csv` and `data/explore_ladder5.csv` (the command is in each
# file's header), and they are shown here.

# %%
bench = {}
for name in ("ladder4", "ladder5"):
    meta, columns, values = load_table(DATA / f"explore_{name}.csv")
    bench[name] = (meta, comparison_tables.rows_from_values(meta, columns, values))
    print(textwrap.fill(f"{meta['problem']}: {meta['date']}, seeds {meta['seeds']}; "
                        f"{meta['reference']}", 88), end="\n\n")
for meta, by_scale in bench.values():
    for scale, rows in by_scale.items():
        for budget in meta["budgets"]:
            display(comparison_tables.quality_table(
                [r for r in rows if r.name.endswith(f"@ {budget:,}")],
                f"{meta['problem']}, {budget:,} evaluations, {scale}"))

# %%
cases = {f"q = {name[-1]}, {budget:,}, {scale}":
         ([r for r in rows if r.name.endswith(f"@ {budget:,}")],
          f"explore @ {budget:,}")
         for name, (meta, by_scale) in bench.items() for scale, rows in by_scale.items()
         for budget in meta["budgets"]}
display(comparison_tables.lead_table(cases, "explore / the best baseline's median "
                                            "(below 1: explore leads); goal: shortfall "
                                            "below 1 and IGD+ at most 0.5"))

# %% [markdown]
# On these references the goal is **met in one case of the four, and narrowly**, in the
# region of interest:
#
# * **q = 4**: at 4,530 evaluations explore's HV shortfall is 1.04 times NSGA-II's
#   median (a tie, well inside NSGA-II's IQR) and its IGD+ 0.66 times. At 453 its
#   shortfall is 0.39 times and its IGD+ 0.50 times NSGA-II's median: the goal by its
#   letter (the best baseline is the one with the smaller shortfall), and only just;
#   MOEA/D's IGD+ is the smaller there, and explore's is 0.54 times it (the table above
#   takes each indicator's best).
# * **q = 5**: at 22,553 evaluations the shortfall is 0.36 times NSGA-II's, but its IGD+
#   0.91 times: explore reaches more of the front and lies about as far from it. At a
#   tenth of the budget, 2,255, its shortfall is 0.92 times and its IGD+ 1.74 times
#   NSGA-II's: in five dimensions explore's grids find almost nothing on the front with
#   so few evaluations, and its walk, with the rest, places a thin front
#   (`BENCHMARKS.md` has its phases).
#
# MOEA/D is behind NSGA-II in every case but IGD+ at q = 4's 453 evaluations (in the
# region and over the full range). The notebook's own references above, built from fewer
# evaluations, give other factors (at q = 4 a smaller one on the shortfall and a larger
# one on IGD+, at q = 5 smaller ones on both): a factor of this size depends on the
# reference, which is why both are shown; the conclusions below rest on both.
# `BENCHMARKS.md` has the same comparison on Sect. 4.1, Sect. 4.2 and the DC motor of
# notebook 05, and what each of explore's parts buys (its ablation).

# %% [markdown]
# ## What a fixed budget buys in more dimensions
#
# A regular grid of $B$ cells has $B^{1/q}$ cells per axis. The paper's first grid is
# about 16 cells per axis (30 × 18 × 8 = 4,320 cells); the $10^8$-cell round above is 40
# per axis at q = 5 but only 10 at q = 8, and a refinement by 2 per axis costs $2^q$
# subcells per kept cell (256 at q = 8), whatever the objectives.

# %%
Table([Column("budget", fmt=".0e")]
      + [Column(f"q = {q}", fmt=".1f") for q in range(3, 11)],
      [[budget] + [dimension.resolution(budget, q) for q in range(3, 11)]
       for budget in (4.32e3, 1e5, 1e6, 1e8, 1e10)], caption="cells per axis")

# %% [markdown]
# ## Conclusion: where cell mapping stops being the right tool
#
# Read together, the numbers above say:
#
# * **NSGA-II leads at every q in the region of interest, and the gap widens fast with
#   q.** SCM's HV shortfall and thinned IGD+ are 1.49 and 1.56 times NSGA-II's median at
#   q = 3, 4.52 and 13.36 at q = 4, 148.83 and 56.44 at q = 5, and 141.18 and 19.33 at
#   q = 6. Only at q = 3 and over the full range, where one creeping response sets the
#   $t_p$ scale, is SCM ahead (0.76 and 0.93). A continuous optimiser puts its
#   evaluations where the front is; a grid spends them evenly, and in five or six
#   dimensions almost all of the box is far from the front. The descent map does not
#   rescue the grid: most cells are fixed points of it (flat objectives), so a round is
#   close to a brute-force filter.
# * **explore, the project's budgeted cell mapping, closes most of that gap, not all of
#   it.** At the same evaluations and on the same references it leads NSGA-II on both
#   indicators at q = 5 (a shortfall below zero, an IGD+ of 0.84 times its median),
#   splits at q = 4 (a smaller shortfall, 0.45 times, a larger IGD+, 1.09 times), is
#   behind on both at q = 6 (1.31 and 1.89 times), and over the full range loses at
#   q = 6 by far (180.90 times). On the larger `"full"` references, in the region of
#   interest, it has the smaller shortfall in three cases of four (at q = 4's 4,530 it
#   ties, 1.04 times), meets the goal at q = 4's 453 by its letter (IGD+ 0.50 times
#   NSGA-II's, 0.54 times MOEA/D's), and at q = 5's tenth its IGD+ is 1.74 times
#   NSGA-II's; over the full range its shortfall at q = 4's 4,530 and q = 5's 2,255 is
#   1.51 and 1.55 times NSGA-II's. What carries explore is not
#   the grid: its walk along the front spends most of the evaluations and finds almost
#   every front design; the grid, the subdivision and the strata on the box's faces find
#   where to start.
# * **The added variables pay off**: the best values of the references move from $t_p$ =
#   0.09399 s and $e_{IAE}$ = 0.04541 at q = 3 to 0.0714 and 0.036 with the filter (q
#   = 4, NSGA-II's $T_f$ from 0.021 to 0.028 s, inside its box) and to 0.0428 and
#   0.03333 with both set-point weights (q = 6, NSGA-II's $c$ from 0.803 to 1.000,
#   median 0.993). The proportional weight $b$ wants its upper bound (NSGA-II's median
#   0.977 at q = 5, and $b = 1$ is one of the faces its reference lies on), which is the
#   four-parameter loop again. A grid pays twice for such a variable: six times the
#   cells, and centres that never reach the bound (SCM's $b$ stops at 0.958, its 90 %
#   quantile above and the top centre, 23/24, of 6 cells split in two). (The objectives
#   ignore the control: the set-point weights put a kick $u(0^+) = k_p b + k_d c / T_f$
#   into the control, 144.0 for the design checked above; add `u_max` to the objectives
#   before adopting such a design.)
# * **Memory is no longer the limit** — `solve_blocked` runs $10^8$ cells block by
#   block (`bench/bench_blocked.py`), on one machine or a cluster — but the number of
#   cells still is: at the paper's resolution a six-parameter first grid has 622,080
#   cells, and a 7 × ... × 7 refinement would split each kept cell into $7^6$ = 117,649
#   subcells.
#
# What to do beyond three or four parameters:
#
# 1. **Use an evolutionary algorithm** (NSGA-II; NSGA-III for more objectives) as the
#    main tool from q = 4 on, with the budget SCM would have used — or `scm.explore` at
#    q = 4 and 5 with a budget of thousands of evaluations, where it matches or beats
#    NSGA-II on the hypervolume in the region of interest; at q = 6 NSGA-II is ahead in
#    the region and over the full range, and at small budgets in five dimensions too.
# 2. **Reduce the dimension first**: a variable whose best value is a bound of its box
#    (here $b = 1$), or that barely moves the front, can be fixed; SCM on the remaining
#    three or four is cheap and complete.
# 3. **Use SCM where it is strong**: on low-dimensional slices, or for a regular,
#    certified picture around a design found otherwise (a small box around an NSGA-II
#    front, refined), and `solve_blocked` when such a grid no longer fits one machine's
#    memory.
