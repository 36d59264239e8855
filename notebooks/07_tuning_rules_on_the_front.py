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
# # Your tuning rule on the front
#
# *In one line:* Ziegler–Nichols, Cohen–Coon, SIMC, AMIGO, IMC and a `pidtune`-like
# design placed on computed Pareto fronts: which rules are dominated, by how much, and
# what the front design that beats them would gain.
#
# A control engineer who tunes with a rule asks how far from optimal that is. With the
# front in hand the question has a measurable answer. Each rule of
# `scmpaper.control.tuning` reads a few numbers from the plant — the reaction curve of
# its step response, its ultimate gain and period, or Skogestad's half-rule model — and
# gives the gains of the problem's controller structure.
# `scmpaper.evaluation.placement.place` then evaluates the rule's design on the problem
# and places it against the front:
#
# * **dominated** — some front design is at least as good in every objective and better
#   in one (Definition 1 of the paper);
# * **the additive ε** — in objectives normalised by the front's ideal and nadir points,
#   $\varepsilon(a) = \max_{p \in P} \min_i (a_i - p_i)$: the largest amount by which a
#   front design beats the rule in *every* objective at once. It is 0 on the front, > 0
#   when front designs beat the rule everywhere, and < 0 when no front design is even as
#   good: the front is a finite set of cell centres, and a rule's design can fall
#   between them;
# * **the front designs that dominate it**, the one with the largest margin first: the
#   design to switch to if every objective must get better.
#
# Three plants: the paper's Sect. 4.2 oscillator with its objectives (15), the DC motor
# of notebook 05 with its four objectives, and the first order plant with delay of
# Sect. 2.1 (eqs. (17), $K = T = 1$, $\tau = 0.5$ s) under PI control.

# %%
import control
import matplotlib.pyplot as plt
import numpy as np

import scmpaper as scm
from scmpaper.control.tuning import RULES, apply_rules
from scmpaper.evaluation.placement import place
from scmpaper.paper.table import Column, Table
from scmpaper.paper.tuning_tables import gain_table, landing_table, refused_table
from scmpaper.show.group_views import rules_view
from scmpaper.show.robust_figures import rules_on_front

# Try it: change a plant, a box, an objective or a rule's tuning parameter below, then
# run the notebook again; every later cell uses these problems and options.
motor = control.tf([0.01], [0.005, 0.06, 0.1001])  # the DC motor of notebook 05
cases = {
    "oscillator": dict(
        problem=scm.pid_oscillator(),  # Sect. 4.2: box (25), grid, objectives (15)
        options={"IMC": [{"lam": 0.05}, {"lam": 0.2}],
                 "loop shaping": [{"crossover": w, "phase_margin": 60.0}
                                  for w in (10.0, 20.0, 40.0)]}),
    "DC motor": dict(
        problem=scm.pid_problem(
            motor, [[1.0, 200.0], [1.0, 300.0], [0.1, 10.0]], (15, 15, 10),
            controller="pidf", filter_N=100.0, refine=((3, 3, 3),), t_final=3.0,
            objectives=("ITAE", "M_p", "u_max", "phase_margin"),
            name="DC motor speed, filtered PID"),
        options={"SIMC": {"tau_c": 0.05}, "IMC": {"lam": 0.05},
                 "loop shaping": [{"crossover": 20.0}, {"crossover": 40.0}]}),
    "FOPTD": dict(
        problem=scm.pid_problem(
            control.tf([1.0], [1.0, 1.0]), [[0.05, 3.5], [0.05, 3.0]], (40, 40),
            controller="pi", delay=0.5, refine=((3, 3),), t_final=20.0,
            objectives=("e_IAE", "M_p", "M_s"), name="FOPTD (17), PI"),
        options={"loop shaping": {"crossover": 0.8, "phase_margin": 60.0}}),
}
for name, case in cases.items():
    p = case["problem"]
    g = control.tf(p.plant)
    print(f"{name}: {p.name}")
    print(f"  P(s) = {np.round(g.num[0][0], 4).tolist()} / "
          f"{np.round(g.den[0][0], 4).tolist()}, poles "
          f"{np.round(control.poles(g), 3).tolist()}, delay {p.delay:g} s")
    print(f"  controller {p.controller!r} {list(p.variable_names)}"
          + (f", filter N = {p.filter_N:g} rad/s" if p.controller == "pidf" else "")
          + f"; grid {p.divisions} refined {p.refine}")
    print(f"  objectives {list(p.objective_names)} on [0, {p.t_final:g}] s")
print("rules:", ", ".join(RULES))

# %% [markdown]
# ## Solving, tuning, placing
#
# Each front is the SCM solution on the problem's grid and refinement; each rule is
# applied to the problem's plant, delay and controller structure (a rule that does not
# apply says why), and its design is placed against the front.

# %%
rows = []
for name, case in cases.items():
    p = case["problem"]
    case["result"] = res = scm.solve(p, progress=False)
    case["tunings"], case["refused"] = apply_rules(
        p.plant, p.controller, delay=p.delay, options=case["options"],
        filter_N=p.filter_N)
    case["placement"] = place(p, case["tunings"], res)
    rows.append([name, res.n_pareto, res.n_evaluations, len(case["tunings"]),
                 len(case["refused"])])
Table([Column("case", kind="text"), Column("Pareto cells", fmt=",d"),
       Column("evaluations", fmt=",d"),
       Column("designs from the rules"), Column("rules that do not apply")], rows)


# %% [markdown]
# What the placement says about each case, in words (ε < 0: the rule beats every front
# design somewhere; ε ≥ 0 and dominated: some front design is at least as good in every
# objective):

# %%
def verdicts(case):
    pl = case["placement"]
    for i, label in enumerate(pl.labels):
        eps = pl.epsilon[i]
        if not np.isfinite(eps):
            print(f"  {label}: the closed loop is unstable or does not settle")
        elif pl.dominated[i]:
            print(f"  {label}: dominated by {pl.dominators[i].size} front designs "
                  f"(eps = {eps:.3g})")
        elif eps < 0:
            print(f"  {label}: beats the front: no front design is as good in every "
                  f"objective (eps = {eps:.3g})")
        else:
            print(f"  {label}: on the front (eps = {eps:.3g})")


for name, case in cases.items():
    print(name)
    verdicts(case)

# %% [markdown]
# ## The Sect. 4.2 oscillator
#
# The oscillator (23) has $\zeta = 0.01$: its own step response overshoots by almost
# 100 %, so every rule built on a first order plus delay fit of the step response
# (Ziegler–Nichols' step-response rule, Cohen–Coon, AMIGO) refuses it; its phase never
# reaches −180°, so no proportional gain makes the loop oscillate and the ultimate-gain
# rule has no ultimate point; SIMC's half rule reduces real lags only. Two designs
# apply: IMC, whose row for a second order plant with complex poles puts the PID's zeros
# on the plant's poles, and the loop-shaping design, which places the crossover where it
# is told.

# %%
osc = cases["oscillator"]
refused_table(osc["refused"])

# %%
landing_table(osc["placement"], osc["problem"])

# %% [markdown]
# **IMC goes badly wrong here, and the reason is the controller structure.** Its PID
# puts its zeros on the oscillator's poles, so that the loop $C P = 1/(\lambda s)$
# (checked in `tests/control/test_tuning.py`). But law (24) differentiates the output,
# not the error: the reference enters through $k_p + k_i/s$ only, the cancellation does
# not happen on the reference's path, and the step response overshoots by most of the
# step (the `M_p` column) with a large $e_{IAE}$. Far from the box (25), it is dominated
# by the front.
#
# **The loop-shaping designs** get closer to the front as the crossover rises. The one
# at 10 rad/s rises without a peak, so its $t_p$ is the horizon $T_{ss}$ (the paper's
# $t_p$ is the time of the largest output): it is dominated with ε = 0, since the front
# design that dominates it has the same $M_p = 0$. What the front design that dominates
# each rule by the largest margin would change, objective by objective:

# %%
gain_table(osc["placement"], osc["problem"])

# %%
fig = rules_on_front(osc["placement"], osc["problem"].objective_names, axes=(0, 2),
                     log=True,
                     title="Sect. 4.2: rules on the front (t_p against e_IAE)")
plt.show()

# %% [markdown]
# The front in 3-D with the rules as labelled diamonds and their best dominating front
# designs as squares; click either to see the rule's step response (red) beside the
# front design's (blue, dashed).

# %% tags=["nbval-ignore-output"]
rules_view(osc["problem"], osc["placement"], t_max=3.0,
           title="Sect. 4.2: click a rule or its dominating front design")

# %% [markdown]
# ## The DC motor of notebook 05
#
# The motor $P(s) = 0.01/(0.005 s^2 + 0.06 s + 0.1001)$ is overdamped (poles at −2 and
# −10), so the step-response rules apply through the tangent at the inflection point; it
# has no delay, so its phase never reaches −180° and the ultimate-gain rule does not
# apply. SIMC's second order model has no effective delay, so its closed-loop time
# constant $\tau_c$ is given (the "Try it" cell), as is IMC's $\lambda$. The controller
# is notebook 05's filtered PID ($N = 100$ rad/s); the rules design the unfiltered PID
# and the filter is the problem's.

# %%
dc = cases["DC motor"]
refused_table(dc["refused"])

# %%
landing_table(dc["placement"], dc["problem"])

# %%
gain_table(dc["placement"], dc["problem"])

# %% [markdown]
# The two oldest rules, Ziegler–Nichols and Cohen–Coon, aim at a quarter decay ratio and
# get it: the most overshoot and the smallest phase margin of the table. A front design
# keeps their speed and adds tens of degrees of margin. SIMC and the loop-shaping
# designs are close to the front (small ε). AMIGO is the farthest from it: slow (the
# largest ITAE) for the least control effort, and beaten by a front design in both; its
# rules are for plants with a real delay, and the motor has only the apparent delay of
# the tangent. IMC with $\lambda = 0.05$ s is not dominated at all: it falls between the
# front's cell centres (ε < 0, and tiny), a design the 15 × 15 × 10 grid refined
# 3 × 3 × 3 did not reach.

# %%
fig = rules_on_front(dc["placement"], dc["problem"].objective_names, axes=(0, 2),
                     log=True,
                     title="DC motor: rules on the front (ITAE against u_max)")
plt.show()

# %% tags=["nbval-ignore-output"]
rules_view(dc["problem"], dc["placement"], t_max=1.0,
           title="DC motor: click a rule or its dominating front design")

# %% [markdown]
# ## The first order plant with delay of Sect. 2.1, PI rules
#
# Here every rule applies: the plant is the model the step-response rules were made for,
# and its delay gives an ultimate point. The objectives are the integrated absolute
# error, the overshoot and the sensitivity peak $M_s$ — performance against robustness,
# the trade-off the SIMC and AMIGO rules were designed for (AMIGO under a constraint on
# $M_s$).

# %%
fo = cases["FOPTD"]
print(f"rules that do not apply: {len(fo['refused'])}")
landing_table(fo["placement"], fo["problem"])

# %% [markdown]
# SIMC and IMC give the same PI here, $k_p = k_i = 1$: with $\tau_c = \theta$ SIMC's
# $\tau_I = \min(T, 4(\tau_c + \theta))$ is $T$, which is IMC's with $\lambda = \theta$.
# It is dominated, but only just (the smallest positive ε of the table). AMIGO, designed
# under a constraint on $M_s$, is the most robust and the slowest design of the table,
# and no front design is as good in every objective: **AMIGO beats the computed front**
# (ε < 0), in a gap of the 40 × 40 grid refined 3 × 3. Cohen–Coon is the farthest from
# the front.

# %%
gain_table(fo["placement"], fo["problem"])

# %%
fig = rules_on_front(fo["placement"], fo["problem"].objective_names, axes=(0, 2),
                     title="FOPTD, PI: rules on the front (e_IAE against M_s)")
plt.show()

# %% tags=["nbval-ignore-output"]
rules_view(fo["problem"], fo["placement"], t_max=10.0,
           title="FOPTD, PI: click a rule or its dominating front design")

# %% [markdown]
# ## What this shows
#
# * Most rules are dominated, and how far depends on the rule and the plant: on the
#   motor and the FOPTD plant SIMC and IMC sit at or next to the front and the
#   quarter-decay rules of Ziegler–Nichols and Cohen–Coon well behind it, while AMIGO is
#   not dominated on the plant it was made for (the FOPTD plant) and far from the front
#   on the motor. The gain tables say what a front design would give back in each
#   objective.
# * A rule can refuse a plant for good reasons (the oscillator), and a rule can be
#   applied to a controller structure it was not made for and fail (IMC with the
#   derivative on the output): the placement shows both, the first as a reason, the
#   second as a large ε.
# * Two rules (IMC on the motor, AMIGO on the FOPTD plant) are not dominated by the
#   computed front. The front is a finite set of cell centres, and a design off that
#   lattice can fall in a gap between them: a limit of the front's resolution, not of
#   the rules or of the method; a finer refinement, or the continuous descent of
#   notebook 04, closes the gap.
