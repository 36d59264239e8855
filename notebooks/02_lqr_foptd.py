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
# # Section 4.1 — LQR weights as design parameters: a first order plant with a 0.5 s delay
#
# *In one line:* Figs. 1–4 recomputed on the paper's full grid in a fraction of a second, with a
# brute-force check of the Pareto set and the paper's numbers explained.
#
# The paper's first example (Hernández et al. 2013, Sect. 4.1, Figs. 1–4) designs a *digital*
# LQR controller for the first order plus time delay plant (17), augmented with the integral
# of the tracking error (18). The design parameters are the LQR weights
# $\mathbf{k} = [Q_1, Q_2, R]$ in the box (22), and the three objectives (15) of the unit step
# response are the peak time $t_p$, the overshoot $M_p$ and the integrated absolute error
# $e_{IAE}$ (16). We recompute every figure and number of the section with the simple cell
# mapping (SCM) method on the paper's full grid of 20 × 30 × 10 cells.

# %%
import matplotlib.pyplot as plt
import numpy as np

from scmpaper.app import results
from scmpaper.paper import counts, printed, reproduce, tables
from scmpaper.problems import lqr_foptd
from scmpaper.show import figures, views

problem = lqr_foptd()
print(problem.name)
print("design box (22):", dict(zip(problem.variable_names, problem.bounds.tolist(), strict=True)))
print("grid:", " x ".join(map(str, problem.divisions)), "cells, no refinement")

# %% [markdown]
# ## Eqs. (17)–(21): the model the paper really uses
#
# The plant $K e^{-\tau s}/(Ts+1)$ with $K = T = 1$ and $\tau = 0.5$ s is sampled with a
# zero-order hold at $\Delta t = 0.05$ s, so the delay is exactly $N = \tau/\Delta t = 10$
# samples. The extended state (20) $z(k) = [x_1(k), x_2(k), u(k-10), \dots, u(k-1)]$ is then an
# exact shift register of the past controls (notebook 01 explains why), and the discrete LQR
# (21) with $\mathbf{Q} = \mathrm{diag}(Q_1, Q_2, 0, \dots, 0)$ gives the gain
# $\mathbf{K} = [\mathbf{k}_x, k_1, \dots, k_{10}]$ of (19).
#
# The check that this is the paper's model: the weights printed under Fig. 4 give exactly the
# gains printed there.

# %%
w4 = np.array(printed.SECT41["fig4_weights"])
K4 = problem.gains(w4[None])[0]
f4 = problem.evaluate(w4[None])[0]
print(f"extended state: {problem.Az.shape[0]} states (2 plant + {problem.n_delay} past controls)")
print("Fig. 4 weights [Q1, Q2, R] =", w4.tolist())
print(f"k_x  ours = [{K4[0]:.2f}, {K4[1]:.2f}]   paper = {list(printed.SECT41['fig4_k_x'])}")
print("filter gains k_1..k_10 =", np.round(K4[2:], 4).tolist())
print(f"t_p = {f4[0]:.2f} s   M_p = {f4[1]:.6f} ({100 * f4[1]:.4f} %)   e_IAE = {f4[2]:.4f}")

# %% [markdown]
# Two differences with the paper are already visible, and both are the paper's:
#
# * its $M_p = 0.1839$ is in **percent**: the response overshoots by 0.001839. We keep $M_p$ as
#   a fraction everywhere and convert only when comparing.
# * its $e_{IAE} = 0.4407$ cannot come from its own definition (16): with 0.5 s of dead time
#   the error is 1 for at least the first 0.5 s, so $e_{IAE} \ge 0.5$ for every design.
#   We report what (16) gives (trapezoidal rule over the samples).
# * $Q_1 = 3.10$ lies outside the box $[1, 3]$ of (22).
#
# The paper gives no $T_{ss}$ for this example; the responses settle in about 2 s, and we
# integrate over 5 s.

# %% [markdown]
# ## The SCM run on the paper's grid (Sect. 3.1)
#
# Every cell centre is evaluated once (one batched call for all 6,000 designs), each cell is
# mapped along the Fliege–Svaiter descent direction (13)–(14) computed from finite
# differences over the cell partition, and Hsu's unravelling algorithm finds the periodic
# cells, which are then filtered for non-dominance.

# %%
run = reproduce.sect41()
res = run.result
print(tables.format_rounds(res.rounds))
print(f"Pareto cells: {res.pareto_set.shape[0]}   (paper: {printed.SECT41['pareto_cells']})")
print(f"objective evaluations: {res.n_evaluations}")

# %% tags=["nbval-ignore-output"]
print(f"wall time: {run.seconds:.2f} s   (paper: {printed.SECT41['cpu_minutes']:.0f} min)")

# %% [markdown]
# ### How many Pareto cells are there really?
#
# The paper reports 1,198 Pareto cells; we find far fewer. The grid is small enough to settle
# the question by brute force: evaluate all 6,000 centres and keep the non-dominated ones.

# %%
truth = reproduce.brute_force(problem)
trial = reproduce.sect41(step_rule="trial")  # the authors' step-halving rule, for comparison
print(tables.format_comparison({"SCM, centre rule": reproduce.compare(run, truth),
                                "SCM, trial rule": reproduce.compare(trial, truth)}, truth))
periodic = res.rounds[-1].n_candidates
print(f"periodic cells of the cell map (Pareto candidates before the filter): {periodic}")

# %% [markdown]
# The 6,000 centres hold exactly as many non-dominated cells as SCM reports, and SCM finds them
# all with either step rule (notebook 03 explains the rules), so the paper's 1,198 cannot be
# the non-dominated cells of this grid. Two reasons make many cells periodic here: the peak
# time of a sampled response is piecewise constant (a multiple of 0.05 s), so its
# finite-difference gradient is often zero and the descent direction (14) vanishes; and
# proportional weights give the same gain, so whole rays of cells share one objective vector.
# Our periodic cells (before the non-dominance filter) number in the thousands — the paper's
# count lies between the two, which suggests that its filter was not a full non-dominance
# filter over all candidates. The next two sections test that.

# %% [markdown]
# ### What the cell map contributes
#
# With the centre rule a step goes to a cell whose centre dominates the cell's own, so every
# centre that no other dominates is a cell no step leaves; the filter then keeps exactly the
# non-dominated centres, whatever the map did with the rest. The same pipeline with no map
# at all (every centre to the filter) shows it, beside the authors' trial rule:

# %%
runs_map = {"descent, centre": run, "descent, trial": trial,
            "no map": reproduce.sect41(cell_map="none")}
print(tables.format_map_rounds(runs_map))
print("centre rule and no map keep the same cells:",
      np.array_equal(run.result.cells, runs_map["no map"].result.cells))

# %% [markdown]
# On this grid the map names 3,879 of 6,000 cells as candidates and keeps the 65
# non-dominated ones; with no map the filter sees all 6,000 and keeps the same 65. With no
# refinement there is nothing else the method could save: the brute force *is* the method
# here, and the map decides nothing.
#
# ### Where the paper's 1,198 may come from
#
# Three choices the paper leaves open move the count (notebook 03 has the details): the
# filter — the MATLAB test `if F(w) <= F(v) & F(w) ~= F(v)` removes a cell only when another
# is strictly better in every objective, the **weak** filter; the overshoot — clipped at 0 or
# signed; and the step rule of the map. Every combination on the paper's 6,000-cell grid, by
# SCM and by a brute force over the same grid:

# %%
signed = lqr_foptd(overshoot="signed")
tab41 = counts.tabulate(signed)
count_rows = counts.count_table(signed, {None: tab41}, maps=(
    ("descent", "centre"), ("descent", "trial"), ("dominance", "centre")))
print(tables.format_counts(count_rows, printed.SECT41["pareto_cells"]))

# %% [markdown]
# The standard filter gives 65 whatever the rest; the weak filter gives 1,834 by brute force
# and, with SCM, between 144 (the dominance map, which leaves cells with a dominating
# neighbour) and 1,832 (the trial rule); the centre rule keeps 1,517, 27 % above the paper's
# 1,198. The overshoot convention does not matter here: the sampled responses overshoot, and
# none ties at $M_p = 0$. So a weak filter explains the order of magnitude of the paper's
# count, but no combination reproduces it as closely as in Sect. 4.2 — the remaining
# difference depends on details of the 2013 map that the paper does not give.
#
# One more number the paper's Fig. 4 does not explain: its design (the Fig. 4 weights) is
# presented as the smallest-$e_{IAE}$ design of the Pareto set, but over all 6,000 centres the
# smallest $e_{IAE}$ is elsewhere:

# %%
x_min, f_min = counts.smallest(tab41, signed.objective_names)
print(f"smallest e_IAE of the 6,000 centres: [Q1, Q2, R] = {np.round(x_min, 5).tolist()}, "
      f"t_p = {f_min[0]:.2f} s, M_p = {100 * f_min[1]:.2f} %, e_IAE = {f_min[2]:.4f}")
print(f"Fig. 4 design [3.10, 495.0, 0.012]: t_p = {f4[0]:.2f} s, M_p = {100 * f4[1]:.2f} %, "
      f"e_IAE = {f4[2]:.4f}")

# %% [markdown]
# That centre has an $e_{IAE}$ 2 % below Fig. 4's, with a faster peak (0.85 s against 1.05 s)
# but 2.2 % overshoot against 0.18 %: both are Pareto optimal, and the paper's "smallest
# $e_{IAE}$" design is not the smallest of its own grid — unless its objectives were computed
# differently (its printed $e_{IAE} = 0.4407$ already cannot come from (16), see above).

# %% [markdown]
# ## Fig. 1: the Pareto set in $[Q_1, Q_2, R]$

# %%
fig = figures.scatter3d(res.pareto_set, problem.variable_names,
                        title="Fig. 1: Pareto set (colour: R)")
plt.show()

# %% [markdown]
# ## Fig. 2: the Pareto front in $[t_p, M_p, e_{IAE}]$
#
# The peak time takes only multiples of the sample time 0.05 s (the paper notes this), so the
# front is a stack of horizontal layers. Click a point of the interactive view to see that
# design's step response and control.

# %%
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
# $A - B\,\mathbf{k}_x$ in continuous time, with the delay and the filter gains left out. The
# pole near the origin comes from the integrator; the fast one from the first order plant.
# (The full discrete closed loop has the delay-free LQR poles plus a tenfold pole at $z = 0$.)

# %%
poles = reproduce.original_poles_sect41(problem, res.pareto_set)
fig = figures.poles(poles, color=res.pareto_front[:, 0], color_name="t_p",
                    title="Fig. 3: poles of A - B k_x over the Pareto set (colour: t_p)")
plt.show()
print("integrator pole range:", np.round([poles[:, 0].real.min(), poles[:, 0].real.max()], 3))
print("plant pole range:     ", np.round([poles[:, 1].real.min(), poles[:, 1].real.max()], 2))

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
# The LQR gain depends on $\mathbf{Q}$ and $R$ only through their ratios: scaling all three
# by $c$ scales the Riccati solution by $c$ and leaves $\mathbf{K}$ unchanged. Designs of the
# Pareto set with (nearly) equal $Q_1/R$ and $Q_2/R$ therefore land on the same front point —
# this is why Fig. 2 "contains so much overlap". Plotted against the ratios, the objectives
# collapse onto one surface.

# %%
ratios = res.pareto_set[:, :2] / res.pareto_set[:, 2:]
scaled = w4[None] * np.array([[0.5], [1.0], [2.0]])
print("gains of c x [3.10, 495.0, 0.012] for c = 0.5, 1, 2:")
print(np.round(problem.gains(scaled)[:, :2], 6))
fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), layout="constrained")
for ax, j in zip(axes, range(3), strict=True):
    sc = ax.scatter(ratios[:, 0], ratios[:, 1], c=res.pareto_front[:, j], s=6, cmap="viridis")
    ax.set_xlabel("$Q_1/R$")
    ax.set_ylabel("$Q_2/R$")
    fig.colorbar(sc, ax=ax, label=figures.LABELS[problem.objective_names[j]])
fig.suptitle("Pareto set against the weight ratios: each colour field is smooth in the ratios")
plt.show()
n_distinct = np.unique(np.round(res.pareto_front, 6), axis=0).shape[0]
print(f"{res.pareto_set.shape[0]} Pareto cells map to {n_distinct} distinct front points")

# %% [markdown]
# ## Reproduction table

# %%
print(tables.format_table(tables.table_sect41(run)))

# %% tags=["nbval-ignore-output"]
print(tables.format_table([tables.timing_row(run, printed.SECT41["cpu_minutes"])]))

# %% [markdown]
# ## The saved result
#
# `data/sect41_lqr_pareto.csv` holds this Pareto set and front with the parameters and the
# package version that produced them; `scmpaper reproduce sect41` regenerates it.

# %%
saved = results.load_saved("sect41")
print("saved file agrees with this run:", results.same_cells(saved, run))
