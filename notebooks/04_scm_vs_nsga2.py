# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Beyond the paper: SCM against NSGA-II and MOEA/D at equal cost
#
# *In one line:* Does a genetic algorithm really miss what cell mapping finds? NSGA-II and MOEA/D
# at SCM's budgets, 10 seeds, against brute-force reference fronts.
#
# The paper (Hernández et al. 2013) shows what the simple cell mapping (SCM) method finds, but
# compares it with nothing. The usual tool for a three-objective design problem is an
# evolutionary algorithm, so here both paper examples are solved again with pymoo's **NSGA-II**
# and **MOEA/D** (its batched variant), each given **exactly as many objective evaluations as
# SCM used**, over 10 seeds (at the largest budget NSGA-II only, see the cost note below).
# Both are measured against a brute-force reference front: every centre of a fine grid
# evaluated and filtered for non-dominance (`scmpaper.evaluation.groundtruth.brute_force`).
#
# *Quality indicators.* Objectives are normalised by the ideal and nadir points of the reference
# front (0 and 1 on every axis). We report the hypervolume (HV) with the reference point
# $(1.1, 1.1, 1.1)$ as a ratio to the reference front's own HV, and IGD+ (the mean distance from
# each reference point to the region dominated by the approximation; 0 when the approximation
# dominates the whole reference front). A ratio above 1 means designs better than every grid
# centre were found, which a continuous optimiser can do and a grid method cannot.
#
# *What each method returns.* SCM: the Pareto cells of its final grid. The MOEAs: the
# non-dominated designs among *all* the designs they evaluated (an external archive, free in
# evaluations), see `scmpaper.evaluation.baseline.run_moea`.

# %%
import matplotlib.pyplot as plt
import numpy as np

from scmpaper.evaluation import campaign, groundtruth
from scmpaper.evaluation.quality import REF_POINT, ReferenceFront
from scmpaper.paper import reproduce
from scmpaper.paper.tables import format_quality, quality_rows
from scmpaper.problems import lqr_foptd, pid_oscillator
from scmpaper.show import comparison_figures

SEEDS = range(10)
ALGORITHMS = {"nsga2": "NSGA-II", "moead": "MOEA/D"}
POP_SIZE = 100            # NSGA-II population; MOEA/D: 91 Das-Dennis directions (12 partitions)
FULL_ALGORITHMS = {"nsga2": "NSGA-II"}  # at the full Sect. 4.2 budget, see the cost note
FULL_POP_SIZE = 1000      # about budget / 150: ~157 generations of 1,000 at 157,001 evaluations
GRID_41 = (40, 60, 20)    # reference grid for Sect. 4.1: the paper's 20 x 30 x 10, 2x finer
lqr, pid = lqr_foptd(), pid_oscillator()
print("Sect. 4.1 reference grid:", " x ".join(map(str, GRID_41)))

# %% [markdown]
# ## The SCM runs and their budgets
#
# Sect. 4.1 uses the paper's 20 × 30 × 10 grid without refinement. Sect. 4.2 uses the first grid
# 30 × 18 × 8 and one 7 × 7 × 7 refinement; its first round alone is the same run without the
# refinement, so quality "after the first round" comes from that run.

# %%
scm41 = reproduce.sect41()
scm42_first = reproduce.sect42(refine=())
scm42 = reproduce.sect42()
budget41 = scm41.result.n_evaluations
budget42_first = scm42_first.result.n_evaluations
budget42 = scm42.result.n_evaluations
for name, run in (("Sect. 4.1", scm41), ("Sect. 4.2, first round", scm42_first),
                  ("Sect. 4.2, refined", scm42)):
    print(f"{name:24s} evaluations {run.result.n_evaluations:7d}   "
          f"Pareto cells {run.result.n_pareto:6d}")

# %% [markdown]
# ## The evolutionary runs
#
# Every run has an explicit seed, so the notebook is deterministic. Ten seeds per algorithm run
# at SCM's budget of Sect. 4.1 and at the budget of SCM's first round on Sect. 4.2, with a
# population of 100 (MOEA/D: 91; 43 to 66 generations).
#
# *The full budget of the refined Sect. 4.2 run (157,001 evaluations).* A population of 100
# would mean 1,570 generations; there NSGA-II uses a population scaled with the budget,
# **1,000 (about budget / 150, so 157 generations)**, a common choice for a large budget: the
# same evaluations spread over a wider population rather than over ten times as many
# generations. Ten seeds, as at the smaller budgets. pymoo's cost is per evaluated design,
# though, not per generation — its `Individual` bookkeeping costs about 0.06–0.08 ms per design
# for NSGA-II even at a population of 1,000 (about 75 ms a generation, of which the objective
# is about 15 ms), so one such run still takes 12–18 s of CPU here. MOEA/D is slower and cannot
# be sped up this way: pymoo replaces its neighbours one offspring at a time in Python, about
# 0.16 ms per design whatever the population (25–40 s a run). NSGA-III at a population of 1,000
# is no faster than NSGA-II (about 15 s a run) and SMS-EMOA much slower (about 30 s: its
# survival removes one design at a time). Ten seeds of a second algorithm would add 2–6
# minutes of CPU to a notebook that already keeps both cores busy for about 2 minutes, so at
# the full budget **only NSGA-II runs, 10 seeds** (add `"moead": "MOEA/D"` to
# `FULL_ALGORITHMS` to run it too). These runs also drop the infeasibility constraint of
# `baseline.PymooProblem` (`constraint=False`): no design of the Sect. 4.2 box met so far has a
# non-finite objective (none of the 1.48 million reference centres below), so the constraint is
# idle — a run with it gave the identical front — while pymoo's feasibility split costs 20 % of
# its time; a non-finite design would still rank last through its penalty.
#
# The runs go to two worker processes (each builds its problem: a python-control system does not
# pickle), the longest first, and the brute-force references are computed meanwhile.

# %%
runs = campaign.Campaign(workers=2)
for alg in FULL_ALGORITHMS:  # longest first
    for s in SEEDS:
        runs.submit("42full", pid_oscillator, alg, budget42, s, n_history=4,
                    pop_size=FULL_POP_SIZE, constraint=False)
for alg in ALGORITHMS:
    for s in SEEDS:
        runs.submit("42first", pid_oscillator, alg, budget42_first, s, n_history=6,
                    pop_size=POP_SIZE)
        runs.submit("41", lqr_foptd, alg, budget41, s, n_history=6, pop_size=POP_SIZE)

truth41 = groundtruth.brute_force(lqr.evaluate, lqr.bounds, GRID_41)
fine42 = scm42.result.grid.divisions.tolist()
truth42 = groundtruth.brute_force(pid.evaluate, pid.bounds, fine42)
for name, t in (("Sect. 4.1", truth41), ("Sect. 4.2", truth42)):
    print(f"{name}: reference grid {' x '.join(map(str, t.grid.divisions))}, "
          f"{t.n_evaluations} evaluations, {t.front.shape[0]} non-dominated centres, "
          f"{t.n_infinite} non-finite")

# %% tags=["nbval-ignore-output"]
print(f"brute force: Sect. 4.1 {truth41.seconds:.1f} s, Sect. 4.2 {truth42.seconds:.1f} s")
print(f"SCM: Sect. 4.1 {scm41.seconds:.2f} s, Sect. 4.2 {scm42.seconds:.2f} s")

# %%
outcomes = runs.outcomes()  # waits for every run
print(len(outcomes), "evolutionary runs done")

# %% [markdown]
# ## Indicators
#
# The HV is computed with `moocore` (exact, the library pymoo itself calls; it agrees with
# `scmpaper.evaluation.indicators.hypervolume`, see `tests/test_baseline.py`), IGD+ with
# `moocore` too — both in C, which matters for fronts of tens of thousands of points (a
# full-budget NSGA-II archive holds about 90,000). IGD+ costs about 2 s on such a front, so
# the IGD+ of every checkpoint of every run is computed in the two worker processes.


# %%
ref41 = ReferenceFront(truth41.front, REF_POINT)
ref42 = ReferenceFront(truth42.front, REF_POINT)
# (HV ratio, IGD+) at every checkpoint of every run; the last checkpoint is the final front
quality = runs.quality({"41": ref41, "42first": ref42, "42full": ref42})
runs.close()
for name, r in (("Sect. 4.1", ref41), ("Sect. 4.2", ref42)):
    print(f"{name}: ideal {np.round(r.ideal, 4).tolist()}  nadir {np.round(r.nadir, 4).tolist()}"
          f"  HV of the reference front {r.hv:.5f}")

# %% [markdown]
# In Sect. 4.2 the nadir's $t_p = 20$ s is $T_{ss}$ itself: a few reference designs respond so
# slowly that their peak is the end of the window, and no other design beats them in $M_p$ and
# $e_{IAE}$ at once. Normalising by that nadir squeezes 95 % of the front into the lowest 1 %
# of the $t_p$ axis, so the indicators there weigh $M_p$ and $e_{IAE}$ mostly; the zoomed
# projections below show the $t_p$ structure instead.


# %% [markdown]
# ## Sect. 4.1: LQR weights, first order plant with delay
#
# Median [IQR] over the seeds for the MOEAs.

# %%
print(format_quality(quality_rows(ref41, {"SCM 20x30x10": scm41.result}, outcomes, quality, "41",
                                  ALGORITHMS)))

# %% [markdown]
# ## Sect. 4.2: PID gains, second order oscillator
#
# At the budget of SCM's first round (4,320 evaluations) and at the full budget of the refined
# run. Since the reference grid *is* SCM's final grid here, the SCM cells can also be compared
# with the reference cells one by one.

# %%
print("at the budget of SCM's first round")
print(format_quality(quality_rows(ref42, {"SCM 30x18x8": scm42_first.result}, outcomes, quality,
                                  "42first", ALGORITHMS)))
print("\nat the budget of the refined SCM run")
print(format_quality(quality_rows(ref42, {"SCM + 7x7x7": scm42.result}, outcomes, quality,
                                  "42full", FULL_ALGORITHMS)))
cmp = groundtruth.compare(scm42.result.cells, scm42.result.pareto_front, truth42)
print(f"\nSCM refined vs the reference cells: recall {cmp['recall']:.4f}, "
      f"precision {cmp['precision']:.4f}")

# %% [markdown]
# ## Quality against evaluations
#
# For the MOEAs, the archive's quality at checkpoints of each run (median and IQR band over the
# seeds; dashed: NSGA-II at the full budget with its population of 1,000); for SCM, after the
# first round and after the refinement.


# %%
S41 = comparison_figures.curve_series(outcomes, quality, "41", ALGORITHMS)
S42 = (comparison_figures.curve_series(outcomes, quality, "42first", ALGORITHMS)
       | comparison_figures.curve_series(outcomes, quality, "42full", FULL_ALGORITHMS,
                                         f", population {FULL_POP_SIZE}", "--"))
fig, axes = plt.subplots(2, 2, figsize=(12, 7), layout="constrained")
comparison_figures.quality_curves(axes[0, 0], axes[1, 0], S41, "Sect. 4.1")
comparison_figures.quality_curves(axes[0, 1], axes[1, 1], S42, "Sect. 4.2")
for col, scm_runs, ref in ((0, [scm41], ref41), (1, [scm42_first, scm42], ref42)):
    comparison_figures.points(axes[0, col], axes[1, col],
                              [r.result.n_evaluations for r in scm_runs],
                              np.array([ref.quality(r.result.pareto_front) for r in scm_runs]))
axes[0, 0].legend()
axes[0, 1].legend(fontsize=8)
plt.show()

# %% [markdown]
# ## The fronts side by side, zoomed on the fine structure
#
# The $t_p$–$e_{IAE}$ projection at small $t_p$: reference front (grey), SCM, and seed 0 of each
# MOEA (Sect. 4.1) or of NSGA-II at the full budget (Sect. 4.2).


# %%
fig = comparison_figures.fronts_side_by_side(
    truth41.front, {"SCM": scm41.result.pareto_front,
                    **{ALGORITHMS[a]: outcomes["41", a, 0].F for a in ALGORITHMS}},
    (0.82, 1.23), (0.640, 0.675), "Sect. 4.1: t_p vs e_IAE, t_p <= 1.2 s")
plt.show()
fig = comparison_figures.fronts_side_by_side(
    truth42.front, {"SCM": scm42.result.pareto_front,
                    **{label: outcomes["42full", a, 0].F for a, label in FULL_ALGORITHMS.items()}},
    (0.093, 0.115), (0.044, 0.10), "Sect. 4.2: t_p vs e_IAE, t_p <= 0.115 s")
plt.show()

# %% [markdown]
# ## Conclusion
#
# The numbers above, read together:
#
# * **Sect. 4.1** (6,000 evaluations, SCM on the paper's 20 × 30 × 10 grid). NSGA-II wins
#   clearly: with the same evaluations it dominates every point of the 2× finer reference front
#   (IGD+ = 0 for every seed, so its IGD+ curve leaves the log axis) and covers more hypervolume
#   than that grid (HV ratio about 1.009, SCM 0.990). SCM can only return centres of its cells,
#   and it keeps 65 of them. MOEA/D does worse than SCM here (HV about 0.98, IGD+ about three
#   times SCM's): its 91 weight vectors cover this layered front — $t_p$ moves in steps of the
#   0.05 s sample time — unevenly, and (seed 0 in the zoom) it misses the smallest $t_p$ layer.
# * **Sect. 4.2 at the first round's budget** (4,320 evaluations). Close: MOEA/D is slightly
#   better than SCM's first grid in both indicators, NSGA-II better in HV and worse in IGD+.
# * **Sect. 4.2 at the refined run's budget** (about 157,000 evaluations). SCM reproduces the
#   brute-force front of its own 210 × 126 × 56 grid almost exactly (recall 0.999, precision 1,
#   IGD+ about 4e-8) with about a tenth of the brute force's 1.48 million evaluations: refining
#   only the cells the first round kept loses almost nothing on this problem. NSGA-II with the
#   same budget (population 1,000, 10 seeds) ends about three orders of magnitude further from
#   the reference front in IGD+ (median 3.5e-5, IQR 7e-6), although its
#   archive holds four times as many non-dominated designs (about 88,000) and covers as much
#   hypervolume (HV ratio 1.00005, IQR 5e-5: slightly above the grid's, as a continuous
#   optimiser can be). The zoom shows that NSGA-II reaches the smallest $t_p$ and the lower edge
#   of the front; its IGD+ is larger because its designs are not the reference grid's centres,
#   and a reference centre counts as covered (IGD+ distance 0) only when a design dominates it,
#   whereas SCM returns those very centres. Its IGD+ is still falling at the end of the budget
#   (dashed line: 1.3e-4 at 30,000 evaluations). At this budget MOEA/D is not run
#   (see the cost note above); at the first round's budget, where it was the better MOEA in
#   IGD+, NSGA-II with the larger population is worse than with 100 (the dashed line lies above
#   the solid one up to 4,320 evaluations), the usual price of a wide population early on.
#   Run outside the notebook with 10 seeds (`bench/bench_moea_full_budget.py`, section "SCM
#   against MOEAs at the full budget, 10 seeds" of `BENCHMARKS.md`), MOEA/D with its 91
#   directions ends at HV ratio 1.00020 (IQR 1e-5) and IGD+ 4.4e-5 (IQR 6e-6): a little more
#   hypervolume than NSGA-II, a slightly worse IGD+, and like it three orders of magnitude
#   above SCM in IGD+.
#
# Caveats, so that neither side's win is overstated: the Sect. 4.2 reference lives on SCM's own
# grid, which IGD+ rewards; the normalisation by a nadir at $t_p = T_{ss}$ makes both indicators
# nearly blind in $t_p$; and SCM's descent map is almost inert on this problem (most cells are
# fixed points, because the $M_p = 0$ plateau has a zero gradient), so its refined round is
# close to a brute force over the subcells of the kept cells. In Sect. 4.1, where the grid is
# the paper's and there is no refinement, an off-the-shelf NSGA-II is the better tool at equal
# cost.
