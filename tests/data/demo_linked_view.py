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
import matplotlib.pyplot as plt
import numpy as np

from scmpaper.show.views import linked_view
from scmpaper.testing import SecondOrder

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
