"""Parallel coordinates of a Pareto front: one axis per variable and objective.

The figure of the decision helpers of :mod:`scmpaper.evaluation.decision`: constraints
are brushed ranges on their axes, chosen designs (the knee, the closest to the ideal) get
their own colour. Objectives are shown as the quantities a reader knows
(:mod:`scmpaper.show.labels`): the ``phase_margin`` axis is PM in degrees, positive.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._checks import as_front, one_of
from .labels import shown, shown_sign


def parallel_coordinates(front: np.ndarray, names: Sequence[str], *,
                         pareto_set: np.ndarray | None = None,
                         variable_names: Sequence[str] | None = None,
                         color: str | None = None,
                         constraints: Mapping[str, float] | None = None,
                         marks: Mapping[str, int] | None = None,
                         title: str | None = None) -> Any:
    """Parallel-coordinates figure (plotly ``go.Parcoords``) of a Pareto front.

    Parameters
    ----------
    front : ndarray, shape (m, k)
        Objective values (finite).
    names : sequence of str
        Objective names.
    pareto_set : ndarray, shape (m, q), optional
        Designs; drawn as axes before the objectives.
    variable_names : sequence of str, optional
        Names of the design variables (required with `pareto_set`).
    color : str, optional
        Column to colour the lines by (default: the last objective). Ignored when
        `marks` is given.
    constraints : mapping, optional
        Upper bounds on the objectives as minimised, ``{"M_p": 0.05}``: shown as brushed
        ranges on their axes, so the lines outside are greyed out (and the range can be
        dragged in the figure). A bound on a negated quantity is drawn on the quantity's
        axis: ``{"phase_margin": -45}`` is the range PM >= 45 on the PM axis.
    marks : mapping of label to index, optional
        Designs to emphasise (e.g. ``{"knee": 12}``): they get their own colour, the
        rest of the front is grey.
    title : str, optional
        Figure title; default ``"Pareto front, <m> designs"``.

    Returns
    -------
    plotly.graph_objects.Figure
    """
    import plotly.graph_objects as go

    F = as_front(front)
    names = list(names)
    if F.shape[1] != len(names):
        raise ValueError(f"front must have {len(names)} columns to match names; got {F.shape}")
    cols, labels = [], []
    if pareto_set is not None:
        X = np.asarray(pareto_set, dtype=float)
        if variable_names is None or X.shape != (F.shape[0], len(variable_names)):
            raise ValueError("pareto_set needs variable_names and shape (m, q) matching front")
        cols += list(X.T)
        labels += list(variable_names)
    n_var = len(labels)
    readable, Fs = shown(names, F)
    cols += list(Fs.T)
    labels += readable
    constraints = dict(constraints or {})
    unknown = sorted(set(constraints) - set(names))
    if unknown:
        raise ValueError(f"constraints on unknown objective(s) {unknown}; objectives are {names}")
    dims = []
    for j, (label, col) in enumerate(zip(labels, cols, strict=True)):
        d = dict(label=label, values=col)
        name = names[j - n_var] if j >= n_var else None
        if name in constraints:
            bound = shown_sign(name) * float(constraints[name])
            d["constraintrange"] = ([float(col.min()), bound] if shown_sign(name) > 0
                                    else [bound, float(col.max())])
        dims.append(d)
    if marks:
        for lab, i in marks.items():
            if not 0 <= int(i) < F.shape[0]:
                raise ValueError(f"marks[{lab!r}] must be an index in [0, {F.shape[0]}); got {i}")
        code = np.zeros(F.shape[0])
        palette = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd"]
        for j, i in enumerate(marks.values()):
            code[int(i)] = j + 1
        n = len(marks)
        scale = [[0.0, "#d0d0d0"], [0.5 / (n + 1), "#d0d0d0"]]
        for j in range(n):
            c = palette[j % len(palette)]
            scale += [[(j + 0.5) / (n + 1), c], [min(1.0, (j + 1.5) / (n + 1)), c]]
        line = dict(color=code, colorscale=scale, cmin=0, cmax=n,
                    colorbar=dict(tickvals=list(range(n + 1)),
                                  ticktext=["front", *marks.keys()], len=0.6))
    else:
        color = color or names[-1]
        keys = labels[:n_var] + names
        one_of(color, keys, "color")
        line = dict(color=cols[keys.index(color)], colorscale="Viridis", showscale=True,
                    colorbar=dict(title=dict(text=labels[keys.index(color)])))
    fig = go.Figure(go.Parcoords(line=line, dimensions=dims))
    # the axis labels sit above the axes, in the top margin: the title goes above them
    fig.update_layout(title=dict(text=title or f"Pareto front, {F.shape[0]} designs",
                                 y=0.98, yanchor="top", x=0.01, xanchor="left"),
                      height=440, margin=dict(l=60, r=80, t=110, b=30))
    return fig


__all__ = ["parallel_coordinates"]
