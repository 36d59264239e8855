# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Demo: a linked view of step responses
#
# A tiny notebook for the renderer's tests: an analytic second order loop, a matplotlib
# figure and a linked view whose points show their step response when clicked.

# %%
from typing import NamedTuple

import matplotlib.pyplot as plt
import numpy as np

from scmpaper.show.views import linked_view


class Response(NamedTuple):
    t: np.ndarray
    y: np.ndarray
    u: np.ndarray


class SecondOrder:
    """Unit step response of K w^2 / (s^2 + 2 zeta w s + w^2); u = y' / w."""

    variable_names = ("omega_n", "zeta", "K")
    objective_names = ("t_p", "M_p", "e_IAE")
    t_final = 10.0

    def response(self, x, n_points=4001):
        w, z, k = np.asarray(x, dtype=float)
        t = np.linspace(0.0, self.t_final, n_points)
        wd, c = w * np.sqrt(1 - z**2), z / np.sqrt(1 - z**2)
        e = np.exp(-z * w * t)
        return Response(t, k * (1 - e * (np.cos(wd * t) + c * np.sin(wd * t))),
                        k / np.sqrt(1 - z**2) * e * np.sin(wd * t))

    def evaluate(self, X):
        w, z, k = np.atleast_2d(X).T
        tp = np.pi / (w * np.sqrt(1 - z**2))
        mp = np.maximum(0.0, k * (1 + np.exp(-np.pi * z / np.sqrt(1 - z**2))) - 1)
        t = np.linspace(0.0, self.t_final, 4001)
        wd, c = (w * np.sqrt(1 - z**2))[:, None], (z / np.sqrt(1 - z**2))[:, None]
        e = np.exp(-(z * w)[:, None] * t)
        y = k[:, None] * (1 - e * (np.cos(wd * t) + c * np.sin(wd * t)))
        return np.column_stack([tp, mp, np.trapezoid(np.abs(1 - y), t, axis=1)])


problem = SecondOrder()
g = np.meshgrid(np.linspace(2, 8, 8), np.linspace(0.25, 0.8, 8), np.linspace(0.95, 1.05, 5),
                indexing="ij")
X = np.column_stack([a.ravel() for a in g])
F = problem.evaluate(X)
print(f"{X.shape[0]} designs")

# %%
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.scatter(F[:, 0], F[:, 1], c=F[:, 2], s=8)
ax.set(xlabel="$t_p$ [s]", ylabel="$M_p$", title="Objectives of the demo designs")
plt.show()

# %%
linked_view(problem, X, F, color="e_IAE", title="Demo designs", selected=0)
