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
# # Demo: maths and a plotly figure
#
# *In one line:* a second tiny notebook for the book's tests, with typeset maths and a plain
# plotly figure shown with `fig.show()`.
#
# The peak time of $K\omega_n^2/(s^2 + 2\zeta\omega_n s + \omega_n^2)$ is
#
# $$t_p = \frac{\pi}{\omega_n\sqrt{1 - \zeta^2}} \tag{7}$$
#
# and its overshoot $M_p = e^{-\pi\zeta/\sqrt{1-\zeta^2}}$ for $K = 1$.

# %%
import numpy as np
import plotly.graph_objects as go

from scmpaper._progress import report

zeta = np.linspace(0.05, 0.95, 19)
overshoot = np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
print(f"M_p at zeta = 0.5: {np.interp(0.5, zeta, overshoot):.4f}")

# %%
fig = go.Figure(go.Scatter(x=zeta, y=overshoot, mode="lines+markers"))
fig.update_layout(title="Overshoot against the damping ratio", width=500, height=320)
fig.show()

# %%
for step in (1, 2):  # a long computation reports its steps to the build's terminal
    report(f"demo step {step} of 2")
