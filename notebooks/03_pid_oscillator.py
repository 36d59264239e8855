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
# # Section 4.2 — PID gains as design parameters: a lightly damped oscillator
#
# *In one line:* Figs. 5–8 recomputed with the paper's 7 × 7 × 7 refinement, the "fine
# structure" of the front explained, and SCM checked against all 1.48 million cells.
#
# The paper's second example (Hernández et al. 2013, Sect. 4.2, Figs. 5–8) tunes the
# gains $\mathbf{k} = [k_p, k_i, k_d]$ of the PID law (24) — derivative on the output —
# for the oscillator (23) with $\omega_n = 5$, $\zeta = 0.01$, over the box (25),
# minimising the peak time $t_p$, the overshoot $M_p$ and the integrated absolute error
# $e_{IAE}$ over $T_{ss} = 20$ s. The SCM runs on 30 × 18 × 8 cells, then refines the
# Pareto cells with 7 × 7 × 7 subdivisions. The paper reports 5,961 Pareto cells and a
# "fine structure" of the front that "cannot be readily obtained with random search
# algorithms". We recompute it, show the structure and explain it, and check against the
# exact answer on the finest grid.
#
# The objectives come from the closed-form step response of the third-order closed loop
# in the state $[x, \dot x, \int (r - x)]$: the peak by root finding on $\dot y$,
# $e_{IAE}$ by exact integration between the zero crossings of the error — never from a
# sampled response, whose grid would hide exactly the structure the paper is about.

# %%
import dataclasses

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

from scmpaper.app import results
from scmpaper.app.warmup import warm_up, warm_up_line
from scmpaper.cellmapping.pareto import nondominated
from scmpaper.evaluation import groundtruth
from scmpaper.paper import (
    counts,
    fine_structure,
    pid_oscillator,
    printed,
    reproduce,
    tables,
)
from scmpaper.show import figures, lattice_figures, views

# %% [markdown]
# ## Try it: change $\zeta$
#
# The problem is built once, here, and every cell below uses it: the SCM runs, the
# ground truth, the counts, the tables, the figures and the linked view. The defaults
# are the paper's oscillator (23), $\omega_n = 5$ rad/s and $\zeta = 0.01$, with the
# horizon $T_{ss} = 20$ s. Change them — a better damped plant, `zeta=0.05`, or a faster
# one — run all cells, and every number that depends on the plant follows; the paper's
# printed values stay as the paper printed them.

# %%
# Try it: change the oscillator (23) or the horizon T_ss, then run all cells
problem = pid_oscillator(omega_n=5.0, zeta=0.01, t_final=20.0)
print(problem.name)
print("design box (25):",
      dict(zip(problem.variable_names, problem.bounds.tolist(), strict=True)))
print("grid:", " x ".join(map(str, problem.divisions)), "cells, refined",
      problem.refine)

# %% tags=["nbval-ignore-output"]
print(warm_up_line(warm_up()))

# %% [markdown]
# ## The SCM runs (Sect. 3.1): first pass and refinement
#
# Every run maps each cell along the Fliege–Svaiter descent direction (13)–(14),
# computed from finite differences of the centre values over the cell partition. How far
# to step is where implementations differ:
#
# * **trial rule** — the authors' group's, as their public descent-map programs code it
#   (`jqsun1/Programs_For_Cell_Mapping` on GitHub): start at the largest cell width and
#   halve the step until the trial point improves every objective; below half the
#   smallest width take it anyway. Each trial point costs an evaluation.
# * **centre rule** — ours, the default: try steps of whole cells along the direction
#   and map to the first cell whose (cached) centre dominates, else to the cell itself.
#   No evaluations beyond the centres.
# * **dominance map** — gradient-free: map to the neighbour that dominates most, or to
#   itself.
#
# We run all three with the paper's 7 × 7 × 7 refinement, and the centre rule also with
# the 3 × 3 × 3 refinement that the Fig. 8 design points to (its gains are centres of a
# 3 × 3 × 3 split of the first grid, see below). The figures show the centre-rule
# 7 × 7 × 7 run.

# %%
runs = {
    "centre 7x7x7": reproduce.sect42(problem),
    "trial 7x7x7": reproduce.sect42(problem, step_rule="trial"),
    "dominance 7x7x7": reproduce.sect42(problem, cell_map="dominance"),
    "centre 3x3x3": reproduce.sect42(problem, refine=((3, 3, 3),)),
}
for name, r in runs.items():
    display(tables.rounds_table(r.result.rounds, caption=name))
run = runs["centre 7x7x7"]
res = run.result

# %% tags=["nbval-ignore-output"]
rounds = {name: ", ".join(f"{x.seconds:.2f}" for x in r.result.rounds)
          for name, r in runs.items()}
tables.number_table(["run", "wall time [s]", "rounds [s]"],
                    [[name, r.seconds, rounds[name]] for name, r in runs.items()],
                    digits=3)

# %% [markdown]
# The Fig. 8 gains are centres of the first grid split 3 × 3 × 3:

# %%
tables.fig8_cells_table(problem)

# %% [markdown]
# ## What the cell map contributes
#
# With the centre rule, a step goes to a cell whose centre *dominates* the cell's own;
# so a centre that no other centre of the round dominates is a cell that no step leaves,
# a candidate. The filter then keeps exactly the non-dominated centres of the round,
# whatever the map did with the others. Put to the test: beside the centre-rule run, the
# same pipeline with **no map at all** (every centre of a round goes to the filter, the
# kept cells are subdivided), and the authors' trial rule, whose moves are judged at
# off-centre points:

# %%
runs_map = {"descent, centre": runs["centre 7x7x7"],
            "descent, trial": runs["trial 7x7x7"],
            "no map": reproduce.sect42(problem, cell_map="none")}
display(tables.map_rounds_table(runs_map))
same = np.array_equal(runs_map["no map"].result.cells, res.cells)
first = res.rounds[0]
print(f"first round: the centre rule names {first.n_candidates:,} of {first.n_cells:,} "
      f"cells as candidates and keeps {first.n_pareto:,}")
print("centre rule and no map keep the same cells after the refinement:", same)
n_final = int(np.prod(res.grid.divisions))
print(f"evaluations of the centre-rule run: {res.n_evaluations:,}")
print(f"evaluations of a brute force over its final grid: {n_final:,}")

# %% [markdown]
# On the paper's plant most cells of the first round have no dominating neighbour (the
# $M_p = 0$ plateau), so the map is nearly inert, and no map at all keeps the same cells
# as the centre rule, in both rounds (the line above checks it). In a refinement round
# the two can differ in principle: the descent map may step out of the refined set to a
# centre of a discarded coarse cell that dominates, and then drops a cell that no map
# keeps; that cell is dominated on the fine grid, so the map's answer is the better one
# (`tests/cellmapping/test_scm.py` checks both statements on random problems). The
# authors' trial rule judges a move at an off-centre trial point, so it can move a
# non-dominated cell away: it keeps fewer cells and loses non-dominated ones (its recall
# is in the ground-truth table below).
#
# **What this means for the paper's method:** on these problems the savings of SCM over
# a brute force come from subdividing only the cells a round keeps (the two counts of
# evaluations above), not from the cell map, which here only names candidates that the
# non-dominance filter would have found anyway.

# %% [markdown]
# ## Fig. 5: the Pareto set in $[k_p, k_i, k_d]$

# %%
fig = figures.scatter3d(res.pareto_set, problem.variable_names, size=2,
                        title="Fig. 5: Pareto set (colour: k_d)")
plt.show()
fig = figures.projections(res.pareto_set, problem.variable_names, size=2,
                          title="Fig. 5 as projections")
plt.show()

# %% [markdown]
# ## Fig. 6: the Pareto front in $[t_p, M_p, e_{IAE}]$
#
# Click a point of the interactive view to see that design's step response and control.
# The view shows at most 6,000 of the Pareto cells (a fixed random subset, the
# smallest-$e_{IAE}$ design first), so that the rendered page keeps every response
# smooth within its 5 MB budget.

# %%
fast = res.pareto_front[:, 0] < 1.0
print(f"{np.count_nonzero(~fast)} Pareto design(s) with t_p >= 1 s left out of the "
      "plot (responses that creep up")
print("to the end of the horizon without overshoot): t_p =",
      np.round(res.pareto_front[~fast, 0], 3).tolist())
fig = figures.scatter3d(res.pareto_front[fast], problem.objective_names, size=2,
                        color=res.pareto_front[fast, 1], color_name="M_p",
                        title="Fig. 6: Pareto front (colour: M_p)")
plt.show()

# %% tags=["nbval-ignore-output"]
shown = views.view_subset(res.pareto_front, 6000)
views.linked_view(problem, res.pareto_set[shown], res.pareto_front[shown], color="M_p",
                  selected=0, t_max=2.0, title="Sect. 4.2")

# %% [markdown]
# ## The fine structure of the front, and where it comes from
#
# Seen in projection, the front is not one smooth surface but a family of strands. Where
# do they come from? The Pareto set tells. With the paper's plant almost all of it lies
# in a sheet a few cells thick along two faces of the design box, the largest
# proportional and derivative gains allowed (within 2 % of the box's extent; the table
# counts the designs on each face) — more gain is faster and better damped, so those
# bounds are active. Near those faces the cells form a regular lattice, and each strand
# of the front is the image of one lattice line: a line of constant $k_i$ near the face
# of the largest $k_d$, of constant $k_d$ near the face of the largest $k_p$.

# %%
faces = fine_structure.box_faces(problem, res.pareto_set)
display(tables.faces_table(faces))
fig = figures.faces(res.pareto_front, res.pareto_set, faces, problem.variable_names)
plt.show()

# %% [markdown]
# If the strands are lattice lines, their number must follow the grid: the 3 × 3 × 3
# refinement should show 3/7 as many levels as the 7 × 7 × 7 one, and a continuous
# Pareto front would show none. The distinct levels of the designs on the two most
# populated faces:

# %%
levels = {}
for name in ("centre 3x3x3", "centre 7x7x7"):
    r = runs[name].result
    levels[name] = fine_structure.lattice_levels(
        r.pareto_set, fine_structure.box_faces(problem, r.pareto_set))
tables.lattice_table(levels)

# %% [markdown]
# ### The direct test: off the lattice the strands vanish
#
# If the strands are lattice lines, a front of designs that lie on no lattice must be a
# continuous cloud. We draw 500,000 designs at random: half uniform in the box, a
# quarter each within 2 % of the faces of the largest $k_p$ and the largest $k_d$,
# evaluate them and keep the non-dominated ones. The statistic: the share of a front's
# designs near a face whose free coordinate ($k_i$ near the $k_d$ face, $k_d$ near the
# $k_p$ face) lies within 5 % of a cell width of a lattice line of the final grid. For
# the grid's front it is 1 by construction; for designs that ignore the lattice it is
# 0.1 (the lines' share of the axis).

# %%
X_off = fine_structure.off_lattice_sample(problem, 500_000, [(0, "hi"), (2, "hi")],
                                          seed=0)
F_off = problem.evaluate(X_off)
nd = nondominated(F_off)
X_off, F_off = X_off[nd], F_off[nd]
grid = res.grid
kp_face = f"k_p = {problem.bounds[0, 1]:g}"
kd_face = f"k_d = {problem.bounds[2, 1]:g}"
print(f"off-lattice front: {nd.sum():,} non-dominated of {nd.size:,} random designs")
print(f"the grid's front: {res.n_pareto:,} cells")
rows = []
for name, X in (("grid front", res.pareto_set), ("off-lattice front", X_off)):
    f = fine_structure.box_faces(problem, X)
    on_kd, on_kp = np.char.find(f, kd_face) >= 0, np.char.find(f, kp_face) >= 0
    rows.append([name,
                 fine_structure.lattice_share(X[on_kd, 1], grid.lo[1], grid.widths[1]),
                 on_kd.sum(),
                 fine_structure.lattice_share(X[on_kp, 2], grid.lo[2], grid.widths[2]),
                 on_kp.sum()])
tables.number_table(["front", f"k_i on lines, near {kd_face}", "designs",
                     f"k_d on lines, near {kp_face}", "designs"], rows, digits=3)

# %%
fig = lattice_figures.fronts_t_p_e_iae({"grid front (7 x 7 x 7)": res.pareto_front,
                                        "off-lattice front": F_off}, t_p_max=0.3,
                                       title="Fig. 6 projected, t_p <= 0.3 s: strands "
                                             "on the grid, a cloud off it")
plt.show()

# %% [markdown]
# Off the lattice the share falls to the level of chance and the projection is a
# continuous cloud with no strands: the "fine structure" is the trace of the grid, not a
# property of the control problem. (A random search finds it smooth, which is the
# opposite of the paper's remark that the structure "cannot be readily obtained with
# random search algorithms".)

# %% [markdown]
# Two more features shape the front:
#
# * **Overshoot or none.** A group of Pareto designs never exceeds the reference
#   ($M_p = 0$): their largest value is the first peak, below 1. They trade $t_p$
#   against $e_{IAE}$ only, and their strands bend where $M_p$ reaches 0.
# * **Which peak is the largest.** $t_p$ is the time of the largest value on
#   $[0, T_{ss}]$; a jump from the first local peak to a later one would tear the front.
#   The table tells where each Pareto design takes its largest value:

# %%
order = fine_structure.peak_order(problem, res.pareto_set, res.pareto_front)
tables.strands_table(order, res.pareto_front)

# %% [markdown]
# A zoom on the low-$t_p$ corner of the front, and the responses of a few designs on
# different strands:

# %%
picks = fine_structure.strand_examples(res.pareto_front, res.pareto_set, faces)
fig = figures.zoom(res.pareto_front, faces, picks,
                   [problem.response(res.pareto_set[i]) for i in picks], t_p_max=0.3)
plt.show()

# %% [markdown]
# ## Fig. 7: the closed-loop poles over the Pareto set
#
# The paper notes that the poles cluster along the ±45° lines — a damping ratio of about
# 0.7 for the dominant pair, as classical design intuition suggests. Ours:

# %%
poles = problem.poles(res.pareto_set)
fig = figures.poles(poles, color=res.pareto_front[:, 1], color_name="M_p",
                    diagonals=True,
                    title="Fig. 7: closed-loop poles over the Pareto set (colour: M_p)")
plt.show()
print(tables.pole_angles_text(poles))

# %% [markdown]
# ## Fig. 8: step response and control of the design with the smallest $e_{IAE}$

# %%
x_best, f_best = reproduce.smallest(run, "e_IAE")
t, y, u = problem.response(x_best, n_points=4001)
title = (f"[kp, ki, kd] = [{x_best[0]:.4f}, {x_best[1]:.4f}, {x_best[2]:.4f}]\n"
         f"t_p = {f_best[0]:.4f} s, M_p = {f_best[1]:.4f}, e_IAE = {f_best[2]:.4f}")
fig = figures.step_response(t, y, u, title=title, t_max=2.0)
plt.show()
print(title)
g8 = np.array(printed.SECT42["fig8_gains"])
f8 = problem.evaluate(g8[None])[0]
print(f"paper's Fig. 8 design {g8.tolist()}: t_p = {f8[0]:.4f}, M_p = {f8[1]:.4f}, "
      f"e_IAE = {f8[2]:.4f}")
print(f"e_IAE of our design against the Fig. 8 design's: {f_best[2] / f8[2]:.3f} times")

# %% [markdown]
# The paper prints $e_{IAE} = 0.2774$ for its Fig. 8 design. Eq. (16) over a longer
# horizon explains it: the slowest closed-loop pole of that design is close to the
# origin, so its error still decays at $T_{ss}$:

# %%
slowest = problem.poles(g8[None])[0]
slowest = slowest[np.argmax(slowest.real)]
longer = dataclasses.replace(problem, t_final=20.7)
print(f"slowest pole of the Fig. 8 design: {slowest.real:.4f}")
print(f"its e_IAE over {problem.t_final:g} s: {f8[2]:.4f}, over {longer.t_final:g} s: "
      f"{longer.evaluate(g8[None])[0, 2]:.4f} (paper: {printed.SECT42['fig8_e_IAE']})")

# %% [markdown]
# ## Ground truth: every centre of the finest grid
#
# The 7 × 7 × 7 refinement ends on the 210 × 126 × 56 grid. We evaluate every centre by
# brute force and filter for non-dominance; the result is the true Pareto set *of the
# grid* to compare SCM with. Because both live on the same grid, the comparison is a
# comparison of cell sets; the distance between the fronts is measured in objectives
# normalised by the true front's ideal and nadir points. (Every centre is evaluated
# once, with the overshoot signed; the clipped $M_p$ of the paper's definition is
# $\max(0, M_p)$ of it, and the signed values serve the next section.)

# %%
signed = dataclasses.replace(problem, overshoot="signed")  # clipped M_p = max(0, M_p)
tab = {(7, 7, 7): counts.tabulate(signed, (7, 7, 7))}
truth = groundtruth.from_values(tab[7, 7, 7].grid, tab[7, 7, 7].clipped(1),
                                tab[7, 7, 7].seconds)
print(f"true non-dominated cells: {truth.cells.size:,} of {truth.n_evaluations:,} "
      "evaluated")
comparison = {name: reproduce.compare(r, truth) for name, r in runs.items()
              if r.refine == ((7, 7, 7),)}
tables.comparison_table(comparison, truth)

# %% tags=["nbval-ignore-output"]
print(f"brute force wall time: {truth.seconds:.1f} s")

# %%
fronts = {name: runs[name].result.pareto_front for name in comparison}
missed = {name: reproduce.missed(runs[name], truth) for name in comparison}
fig = figures.truth_comparison(truth.front, fronts, missed, x=1, y=2)
plt.show()

# %% [markdown]
# ## Where the paper's 5,961 cells may come from
#
# The ground truth of the finest grid (above) is not the paper's count. Three choices
# the paper leaves open move the count:
#
# * **the filter.** Definition 1 (b) written in MATLAB as
#   `if F(w) <= F(v) & F(w) ~= F(v)` is true only when *every* element of the vector
#   test is, so a cell is removed only if another is strictly better in all three
#   objectives: the **weakly** non-dominated set (`nondominated(F, kind="weak")`). The
#   group's later public code (`jqsun1/Programs_For_Cell_Mapping` on GitHub,
#   `pSCMMOP_gpu/scm_mop.cu`) uses standard dominance, so this is an inference about the
#   2013 program;
# * **the overshoot.** Clipped at 0, every centre whose response stays below the
#   reference ties at $M_p = 0$ (thousands on each grid, counted below); signed
#   ($(\max y - r)/r$, `overshoot="signed"`), the ties disappear — Fig. 8's design has a
#   tiny negative overshoot, which prints as 0 (printed below);
# * **the refinement.** Fig. 8's gains are centres of the first grid split 3 × 3 × 3
#   (above), and the group's GPU code subdivides into $2\,\mathrm{div} + 1 = 3$ per
#   axis.
#
# Every combination, by SCM (centre rule) and by a brute force over the same grid; the
# SCM runs read their values from the brute force's table (every centre they evaluate is
# a centre of that grid, since the splits are odd):

# %%
print(f"signed M_p of the Fig. 8 design: {signed.evaluate(g8[None])[0, 1]:.1e}")
tab = {f: tab.get(f) or counts.tabulate(signed, f)
       for f in ((3, 3, 3), (5, 5, 5), (7, 7, 7))}
for f, t in tab.items():
    ties = np.count_nonzero(t.values[:, 1] <= 0)
    print(f"{'x'.join(map(str, f))} split: {ties:,} of {t.grid.n_cells:,} centres "
          "tie at M_p = 0 when clipped")
count_rows = counts.count_table(signed, tab)
n_paper = printed.SECT42["pareto_cells"]
display(tables.counts_table(count_rows, n_paper))
best = counts.closest(count_rows, n_paper)
print(f"closest: {best.dominance} filter, {best.overshoot} overshoot, "
      f"{'x'.join(map(str, best.refine))} split:")
print(f"  brute force {best.brute_force:,} "
      f"({100 * (best.brute_force / n_paper - 1):+.1f} %), SCM {best.scm:,} "
      f"({100 * (best.scm / n_paper - 1):+.1f} %)")
for dominance, overshoot in (("pareto", "clipped"), ("pareto", "signed"),
                             ("weak", "clipped")):
    n = [c.brute_force for c in count_rows
         if (c.dominance, c.overshoot) == (dominance, overshoot)]
    print(f"  {dominance} filter, {overshoot} overshoot: "
          f"{min(n):,} to {max(n):,} cells")

# %% tags=["nbval-ignore-output"]
print("tabulation wall time:", ", ".join(f"{'x'.join(map(str, f))} {t.seconds:.1f} s"
                                         for f, t in tab.items()))

# %% [markdown]
# With the paper's plant the weak filter with the signed overshoot on the 3 × 3 × 3
# split comes closest to the paper's count, by brute force and by SCM, and no other
# combination comes near (the ranges above). This is an inference — three unstated
# choices that together reproduce one printed number — not a fact the paper states; but
# it is consistent with the Fig. 8 design lying on the 3 × 3 × 3 lattice, and with the
# paper's front having so few $M_p = 0$ designs. The weak filter compares strictly, so
# its counts feel the smallest differences of the objectives. With the numpy kernels,
# whose $t_p$ differ from the compiled kernels' only in the last digits (the largest
# difference is printed below), brute force finds the same count, and SCM, whose cell
# map feels those digits too, another:

# %%
in_numpy = dataclasses.replace(signed, backend="numpy")
split = best.refine
numpy_tab = counts.tabulate(in_numpy, split)
again = counts.count_table(in_numpy, {split: numpy_tab}, dominances=(best.dominance,),
                           overshoots=(best.overshoot,))[0]
print(f"{best.dominance} filter, {best.overshoot} overshoot, "
      f"{'x'.join(map(str, split))} split:")
print(f"  SCM {best.scm:,} with the compiled kernels, {again.scm:,} with numpy")
print(f"  brute force {best.brute_force:,} and {again.brute_force:,}")
finite = np.isfinite(tab[split].values[:, 0]) & np.isfinite(numpy_tab.values[:, 0])
t_p_gap = np.abs(numpy_tab.values[finite, 0] - tab[split].values[finite, 0]).max()
print(f"  largest |t_p, numpy - t_p, compiled| over the {finite.sum():,} centres: "
      f"{t_p_gap:.1e} s")

# %% [markdown]
# ## Reproduction table

# %%
tables.table_sect42(run)

# %% tags=["nbval-ignore-output"]
tables.timing_table(run, printed.SECT42["cpu_minutes"])

# %% [markdown]
# ## The saved result
#
# `data/sect42_pid_pareto.csv` holds the Pareto set and front of the centre-rule
# 7 × 7 × 7 run of the paper's plant with its parameters and the package version;
# `scmpaper reproduce sect42` regenerates it. After an edit of the plant above, the line
# below says `False`: the saved file is the paper's.

# %%
print("saved file agrees with this run:",
      results.same_cells(results.load_saved("sect42"), run))
