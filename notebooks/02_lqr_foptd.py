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
# # Section 4.1 — LQR weights as design parameters: a first order plant with delay
#
# *In one line:* Figs. 1–4 recomputed on the paper's full grid, with a brute-force check
# of the Pareto set and the paper's numbers explained.
#
# The paper's first example (Hernández et al. 2013, Sect. 4.1, Figs. 1–4) designs a
# *digital* LQR controller for the first order plus time delay plant (17), augmented
# with the integral of the tracking error (18). The design parameters are the LQR
# weights $\mathbf{k} = [Q_1, Q_2, R]$ in the box (22), and the three objectives (15) of
# the unit step response are the peak time $t_p$, the overshoot $M_p$ and the integrated
# absolute error $e_{IAE}$ (16). We recompute every figure and number of the section
# with the simple cell mapping (SCM) method on the paper's full grid of 20 × 30 × 10
# cells.

# %%
import dataclasses

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

from scmpaper.app import results
from scmpaper.app.warmup import warm_up, warm_up_line
from scmpaper.paper import counts, lqr_foptd, printed, reproduce, tables
from scmpaper.show import figures, views

# %% [markdown]
# ## Try it: change the plant
#
# The problem is built once, here, and every cell below uses it: the SCM runs, the brute
# force, the tables, the figures and the linked view. The defaults are the paper's plant
# (17): gain $K = 1$, time constant $T = 1$ s, input delay $\tau = 0.5$ s, sampled at
# $\Delta t = 0.05$ s. Change them (the delay must stay a whole number of samples), run
# all cells, and every number that depends on the plant follows; the paper's printed
# values stay as the paper printed them.

# %%
# Try it: change the plant (17) or the horizon, then run all cells
problem = lqr_foptd(K=1.0, T=1.0, tau=0.5, dt=0.05, t_final=5.0)
print(problem.name)
print("design box (22):",
      dict(zip(problem.variable_names, problem.bounds.tolist(), strict=True)))
print("grid:", " x ".join(map(str, problem.divisions)), "cells, no refinement")

# %% tags=["nbval-ignore-output"]
print(warm_up_line(warm_up()))

# %% [markdown]
# ## Eqs. (17)–(21): the model the paper really uses
#
# The plant $K e^{-\tau s}/(Ts+1)$ is sampled with a zero-order hold at $\Delta t$, so a
# delay of a whole number of samples is exactly $N = \tau/\Delta t$ samples (10 for the
# paper's plant). The extended state (20)
# $z(k) = [x_1(k), x_2(k), u(k-N), \dots, u(k-1)]$ is then an exact shift register of
# the past controls (notebook 01 explains why), and the discrete LQR (21) with
# $\mathbf{Q} = \mathrm{diag}(Q_1, Q_2, 0, \dots, 0)$ gives the gain
# $\mathbf{K} = [\mathbf{k}_x, k_1, \dots, k_N]$ of (19).
#
# The check that this is the paper's model: the weights printed under Fig. 4 give the
# gains printed there (with the paper's plant).

# %%
w4 = np.array(printed.SECT41["fig4_weights"])
K4 = problem.gains(w4[None])[0]
f4 = problem.evaluate(w4[None])[0]
n_x = problem.Az.shape[0] - problem.n_delay
print(f"extended state: {problem.Az.shape[0]} states "
      f"({n_x} plant + {problem.n_delay} past controls)")
print("Fig. 4 weights [Q1, Q2, R] =", w4.tolist())
print(f"k_x  ours = [{K4[0]:.2f}, {K4[1]:.2f}]   "
      f"paper = {list(printed.SECT41['fig4_k_x'])}")
print("filter gains k_1..k_N:", np.round(K4[2:], 4), sep="\n")
print(f"ours:  t_p = {f4[0]:.2f} s   M_p = {f4[1]:.6f} ({100 * f4[1]:.4f} %)   "
      f"e_IAE = {f4[2]:.4f}")
print(f"paper: t_p = {printed.SECT41['fig4_t_p']} s   "
      f"M_p = {printed.SECT41['fig4_M_p_percent']}   "
      f"e_IAE = {printed.SECT41['fig4_e_IAE']}")

# %% [markdown]
# With the paper's plant three differences are already visible, and all are the paper's:
#
# * its $M_p$ is in **percent**: it is our fraction times 100. We keep $M_p$ as a
#   fraction everywhere and convert only when comparing.
# * its $e_{IAE}$ cannot come from its own definition (16): with a dead time $\tau$ the
#   error is 1 for at least the first $\tau$ seconds, so $e_{IAE} \ge \tau$ for every
#   design, and the paper's value is below $\tau = 0.5$ s. We report what (16) gives
#   (trapezoidal rule over the samples).
# * its $Q_1$ lies outside the box (22) (both are printed above).
#
# The paper gives no $T_{ss}$ for this example; we integrate over `t_final` (5 s).

# %% [markdown]
# ## The SCM run on the paper's grid (Sect. 3.1)
#
# Every cell centre is evaluated once (one batched call for all designs of the grid),
# each cell is mapped along the Fliege–Svaiter descent direction (13)–(14) computed from
# finite differences over the cell partition, and Hsu's unravelling algorithm finds the
# periodic cells, which are then filtered for non-dominance.

# %%
run = reproduce.sect41(problem)
res = run.result
display(tables.rounds_table(res.rounds))
print(f"Pareto cells: ours {res.n_pareto:,}, the paper's "
      f"{printed.SECT41['pareto_cells']:,}")

# %% tags=["nbval-ignore-output"]
print(f"the SCM run took {run.seconds:.2f} s (warm kernels); "
      f"the paper reports {printed.SECT41['cpu_minutes']:.0f} min of CPU time")

# %% [markdown]
# ### How many Pareto cells are there really?
#
# The grid is small enough to settle the question by brute force: evaluate every centre
# and keep the non-dominated ones.

# %%
truth = reproduce.brute_force(problem)
trial = reproduce.sect41(problem, step_rule="trial")  # the authors' step-halving rule
comparison = {"SCM, centre rule": reproduce.compare(run, truth),
              "SCM, trial rule": reproduce.compare(trial, truth)}
display(tables.comparison_table(comparison, truth))
periodic = res.rounds[-1].n_candidates
n_paper = printed.SECT41["pareto_cells"]
print(f"non-dominated centres of the grid: {truth.cells.size:,}")
for name, c in comparison.items():
    print(f"  found by {name}: {round(c['recall'] * truth.cells.size):,}")
print(f"periodic cells of the map (candidates before the filter): {periodic:,}")
between = truth.cells.size < n_paper < periodic
print(f"the paper's {n_paper:,} lies {'between' if between else 'outside'} the two")

# %% [markdown]
# The brute force counts the non-dominated cells of the grid, so where it and the paper
# disagree, the paper's count is not that number (notebook 03 explains the two step
# rules). Two reasons make many cells periodic here: the peak time of a sampled response
# is piecewise constant (a multiple of $\Delta t$), so its finite-difference gradient is
# often zero and the descent direction (14) vanishes; and proportional weights give the
# same gain, so whole rays of cells share one objective vector. A count between the
# non-dominated cells and the periodic cells suggests a filter that was not a full
# non-dominance filter over all candidates. The next two sections test that.

# %% [markdown]
# ### What the cell map contributes
#
# With the centre rule a step goes to a cell whose centre dominates the cell's own, so
# every centre that no other dominates is a cell no step leaves; the filter then keeps
# exactly the non-dominated centres, whatever the map did with the rest. The same
# pipeline with no map at all (every centre to the filter) shows it, beside the authors'
# trial rule:

# %%
runs_map = {"descent, centre": run, "descent, trial": trial,
            "no map": reproduce.sect41(problem, cell_map="none")}
display(tables.map_rounds_table(runs_map))
print("centre rule and no map keep the same cells:",
      np.array_equal(run.result.cells, runs_map["no map"].result.cells))

# %% [markdown]
# The map's candidates are the cells no step leaves; with no map the filter sees every
# cell of the grid. When both keep the same cells (the line above), the map decided
# nothing: with no refinement there is nothing else the method could save, and the
# brute force *is* the method here.
#
# ### Where the paper's 1,198 may come from
#
# Three choices the paper leaves open move the count (notebook 03 has the details): the
# filter — the MATLAB test `if F(w) <= F(v) & F(w) ~= F(v)` removes a cell only when
# another is strictly better in every objective, the **weak** filter; the overshoot —
# clipped at 0 or signed; and the step rule of the map. Every combination on the
# paper's grid, by SCM and by a brute force over the same grid:

# %%
signed = dataclasses.replace(problem, overshoot="signed")
tab41 = counts.tabulate(signed)
count_rows = counts.count_table(signed, {None: tab41}, maps=(
    ("descent", "centre"), ("descent", "trial"), ("dominance", "centre")))
display(tables.counts_table(count_rows, n_paper))
best = counts.closest(count_rows, n_paper)
print(f"closest to the paper's {n_paper:,}: {best.dominance} filter, "
      f"{best.overshoot} overshoot, {best.cell_map}/{best.step_rule} map:")
print(f"  SCM {best.scm:,} ({100 * (best.scm / n_paper - 1):+.1f} %), brute force "
      f"{best.brute_force:,} ({100 * (best.brute_force / n_paper - 1):+.1f} %)")
by_convention = {o: [(c.dominance, c.cell_map, c.step_rule, c.scm, c.brute_force)
                     for c in count_rows if c.overshoot == o]
                 for o in ("clipped", "signed")}
print("the overshoot convention changes no count:",
      by_convention["clipped"] == by_convention["signed"])

# %% [markdown]
# The standard filter keeps the non-dominated cells whatever the rest; the weak filter
# keeps many more, and the map then matters (the dominance map leaves cells that have a
# dominating neighbour). With the paper's plant the sampled responses overshoot and none
# ties at $M_p = 0$, so the overshoot convention changes nothing (the line above). A
# weak filter explains the order of magnitude of the paper's count, but no combination
# reproduces it as closely as in Sect. 4.2 — the remaining difference depends on details
# of the 2013 map that the paper does not give.
#
# One more number the paper's Fig. 4 does not explain: its design (the Fig. 4 weights)
# is presented as the smallest-$e_{IAE}$ design of the Pareto set. Over all centres of
# the grid:

# %%
x_min, f_min = counts.smallest(tab41, signed.objective_names)
print(f"smallest e_IAE of the {tab41.grid.n_cells:,} centres: [Q1, Q2, R] = "
      f"{np.round(x_min, 5).tolist()}")
for label, f in (("that centre", f_min), ("Fig. 4 design", f4)):
    print(f"  {label:13s} t_p = {f[0]:.2f} s, M_p = {100 * f[1]:.2f} %, "
          f"e_IAE = {f[2]:.4f}")
print(f"e_IAE of that centre against Fig. 4's: {100 * (f_min[2] / f4[2] - 1):+.1f} %")

# %% [markdown]
# With the paper's plant that centre has a smaller $e_{IAE}$ than Fig. 4's, a faster
# peak and a larger overshoot: both are trade-offs, and the paper's "smallest $e_{IAE}$"
# design is not the smallest of its own grid — unless its objectives were computed
# differently (its printed $e_{IAE}$ already cannot come from (16), see above).

# %% [markdown]
# ## Fig. 1: the Pareto set in $[Q_1, Q_2, R]$

# %%
fig = figures.scatter3d(res.pareto_set, problem.variable_names,
                        title="Fig. 1: Pareto set (colour: R)")
plt.show()

# %% [markdown]
# ## Fig. 2: the Pareto front in $[t_p, M_p, e_{IAE}]$
#
# The peak time takes only multiples of the sample time (the paper notes this), so the
# front is a stack of horizontal layers. Click a point of the interactive view to see
# that design's step response and control, drawn as the samples they are.

# %%
t_p = res.pareto_front[:, 0]
on_samples = np.allclose(t_p / problem.dt, np.round(t_p / problem.dt))
print(f"{np.unique(t_p).size} distinct t_p values on the front, all multiples of "
      f"dt = {problem.dt} s: {on_samples}")
fig = figures.scatter3d(res.pareto_front, problem.objective_names,
                        color=res.pareto_front[:, 2], color_name="e_IAE",
                        title="Fig. 2: Pareto front (colour: e_IAE)")
plt.show()
fig = figures.projections(res.pareto_front, problem.objective_names,
                          title="Fig. 2 as projections")
plt.show()

# %% tags=["nbval-ignore-output"]
shown = views.view_subset(res.pareto_front)
views.linked_view(problem, res.pareto_set[shown], res.pareto_front[shown], color="t_p",
                  selected=0, t_max=3.0, title="Sect. 4.1")

# %% [markdown]
# ## Fig. 3: the dominant closed-loop poles over the Pareto set
#
# The paper plots "the closed-loop poles of the original system (18)": the poles of
# $A - B\,\mathbf{k}_x$ in continuous time, with the delay and the filter gains left
# out. The pole near the origin comes from the integrator; the fast one from the first
# order plant. (The full discrete closed loop has the delay-free LQR poles plus an
# $N$-fold pole at $z = 0$.)

# %%
poles = reproduce.original_poles_sect41(problem, res.pareto_set)
fig = figures.poles(poles, color=res.pareto_front[:, 0], color_name="t_p",
                    title="Fig. 3: poles of A - B k_x, Pareto set (colour: t_p)")
plt.show()
print("integrator pole range:",
      np.round([poles[:, 0].real.min(), poles[:, 0].real.max()], 3))
print("plant pole range:     ",
      np.round([poles[:, 1].real.min(), poles[:, 1].real.max()], 2))

# %% [markdown]
# ## Fig. 4: step response and control of the design with the smallest $e_{IAE}$

# %%
x_best, f_best = reproduce.smallest(run, "e_IAE")
k_best = problem.gains(x_best[None])[0]
t, y, u = problem.response(x_best)
title = (f"[Q1, Q2, R] = [{x_best[0]:.3f}, {x_best[1]:.1f}, {x_best[2]:.5f}], "
         f"k_x = [{k_best[0]:.2f}, {k_best[1]:.2f}]\n"
         f"t_p = {f_best[0]:.2f} s, M_p = {f_best[1]:.5f}, e_IAE = {f_best[2]:.4f}")
fig = figures.step_response(t, y, u, title=title, drawstyle="steps-post", t_max=3.0)
plt.show()
print(title)

# %% [markdown]
# ## The overlap of the front: proportional weights give the same gain
#
# The LQR gain depends on $\mathbf{Q}$ and $R$ only through their ratios: scaling all
# three by $c$ scales the Riccati solution by $c$ and leaves $\mathbf{K}$ unchanged.
# Designs of the Pareto set with nearly equal $Q_1/R$ and $Q_2/R$ therefore land on
# nearly the same front point — this is why Fig. 2 "contains so much overlap". Plotted
# against the ratios, the objectives collapse onto one surface.

# %%
ratios = res.pareto_set[:, :2] / res.pareto_set[:, 2:]
scaled = w4[None] * np.array([[0.5], [1.0], [2.0]])
print("gains k_x of c x [3.10, 495.0, 0.012] for c = 0.5, 1, 2:")
print(np.round(problem.gains(scaled)[:, :2], 6))
fig = figures.against_ratios(ratios, res.pareto_front, problem.objective_names)
plt.show()
n_distinct = np.unique(np.round(res.pareto_front, 6), axis=0).shape[0]
print(f"{res.n_pareto} Pareto cells map to {n_distinct} distinct front points")

# %% [markdown]
# ## Reproduction table

# %%
tables.table_sect41(run)

# %% tags=["nbval-ignore-output"]
tables.timing_table(run, printed.SECT41["cpu_minutes"])

# %% [markdown]
# ## The saved result
#
# `data/sect41_lqr_pareto.csv` holds the Pareto set and front of the paper's plant with
# the parameters and the package version that produced them; `scmpaper reproduce sect41`
# regenerates it. After an edit of the plant above, the line below says `False`: the
# saved file is the paper's.

# %%
saved = results.load_saved("sect41")
print("saved file agrees with this run:", results.same_cells(saved, run))
