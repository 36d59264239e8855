"""Parallel coordinates of a Pareto front: one axis per variable and objective.

The figure of the decision helpers of :mod:`scmpaper.evaluation.decision`: constraints
are brushed ranges on their axes, chosen designs (the knee, the closest to the ideal) get
their own colour.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._checks import as_front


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
        Upper bounds ``{"M_p": 0.05}``: shown as brushed ranges on their axes, so the
        lines outside are greyed out (and the range can be dragged in the figure).
    marks : mapping of label to index, optional
        Designs to emphasise (e.g. ``{"knee": 12}``): they get their own colour, the
        rest of the front is grey.
    title : str, optional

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
    cols += list(F.T)
    labels += names
    constraints = dict(constraints or {})
    unknown = sorted(set(constraints) - set(names))
    if unknown:
        raise ValueError(f"constraints on unknown objective(s) {unknown}; objectives are {names}")
    dims = []
    for label, col in zip(labels, cols, strict=True):
        d = dict(label=label, values=col)
        if label in constraints and label in names:
            d["constraintrange"] = [float(col.min()), float(constraints[label])]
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
        if color not in labels:
            raise ValueError(f"color must be one of {labels}; got {color!r}")
        line = dict(color=cols[labels.index(color)], colorscale="Viridis", showscale=True,
                    colorbar=dict(title=dict(text=color)))
    fig = go.Figure(go.Parcoords(line=line, dimensions=dims))
    fig.update_layout(title=title or f"Pareto front, {F.shape[0]} designs", height=420,
                      margin=dict(l=60, r=60, t=70, b=30))
    return fig


__all__ = ["parallel_coordinates"]
