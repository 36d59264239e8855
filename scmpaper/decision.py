"""Decision support on a Pareto front: constraints, knee point, closest-to-ideal design.

All objectives are minimised (see :mod:`scmpaper.objectives` for the sign conventions
of the margins). The front is normalised by its own ideal and nadir points,
``f' = (f - ideal) / (nadir - ideal)`` with ``ideal = min F`` and ``nadir = max F``
per objective (an objective that is constant on the front is set to 0), so that
every objective counts on the same scale.

* :func:`constraint_mask` keeps the designs meeting bounds such as ``M_p <= 0.05``;
* :func:`knee_point` is the design farthest from the hyperplane through the extreme
  points of the normalised front, on the side of the ideal point: the
  "maximum bulge" knee of Das (1999), as used by Zhang, Tian and Jin (2015);
* :func:`closest_to_ideal` is the compromise-programming choice (Zeleny 1973, Yu
  1973): the smallest L_p distance to the ideal point in normalised objectives;
* :func:`parallel_coordinates` draws the front (and optionally the set) as a plotly
  ``go.Parcoords`` figure.

References
----------
Das I (1999) On characterizing the "knee" of the Pareto curve based on
Normal-Boundary Intersection. Struct Optim 18:107-115.
Zhang X, Tian Y, Jin Y (2015) A knee point-driven evolutionary algorithm for
many-objective optimization. IEEE Trans Evol Comput 19(6):761-776.
Zeleny M (1973) Compromise programming. In: Multiple Criteria Decision Making,
Univ. of South Carolina Press, 262-301.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["closest_to_ideal", "constraint_mask", "knee_point", "normalised_front",
           "parallel_coordinates", "parse_constraint"]

_OPS = ("<=", ">=")


def _as_front(F: np.ndarray, name: str = "front") -> np.ndarray:
    F = np.asarray(F, dtype=float)
    if F.ndim != 2 or F.shape[1] < 1:
        raise ValueError(f"{name} must have shape (m, k); got shape {F.shape}")
    if not np.all(np.isfinite(F)):
        raise ValueError(f"{name} must be finite (drop infeasible designs first)")
    return F


def parse_constraint(text: str) -> tuple[str, str, float]:
    """``"M_p <= 0.05"`` -> ``("M_p", "<=", 0.05)``; only ``<=`` and ``>=`` are allowed."""
    for op in _OPS:
        if op in text:
            left, right = text.split(op, 1)
            try:
                return left.strip(), op, float(right)
            except ValueError:
                break
    raise ValueError(f"constraint must read 'NAME <= VALUE' or 'NAME >= VALUE'; got {text!r}")


def constraint_mask(F: np.ndarray, names: Sequence[str],
                    constraints: Mapping[str, float] | Sequence[str | tuple[str, str, float]]
                    ) -> np.ndarray:
    """Designs of the front that meet every constraint.

    Parameters
    ----------
    F : ndarray, shape (m, k)
        Objective values.
    names : sequence of str, length k
        Objective names of the columns.
    constraints : mapping or sequence
        ``{"M_p": 0.05}`` means ``M_p <= 0.05`` (upper bounds, as objectives are
        minimised); or a sequence of strings ``"M_p <= 0.05"`` / tuples
        ``("phase_margin", "<=", -45.0)``.

    Returns
    -------
    ndarray of bool, shape (m,)
    """
    F = np.asarray(F, dtype=float)
    names = list(names)
    if F.ndim != 2 or F.shape[1] != len(names):
        raise ValueError(f"F must have shape (m, {len(names)}) to match names; got {F.shape}")
    items = ([(k, "<=", float(v)) for k, v in constraints.items()]
             if isinstance(constraints, Mapping) else
             [parse_constraint(c) if isinstance(c, str) else tuple(c) for c in constraints])
    mask = np.ones(F.shape[0], dtype=bool)
    for name, op, value in items:
        if name not in names:
            raise ValueError(f"constraint on unknown objective {name!r}; objectives are {names}")
        if op not in _OPS:
            raise ValueError(f"constraint operator must be one of {_OPS}; got {op!r}")
        col = F[:, names.index(name)]
        mask &= (col <= value) if op == "<=" else (col >= value)
    return mask


def normalised_front(F: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(F - ideal) / (nadir - ideal)`` and the ideal and nadir points of the front."""
    F = _as_front(F)
    ideal, nadir = F.min(axis=0), F.max(axis=0)
    span = nadir - ideal
    Fn = np.where(span > 0, (F - ideal) / np.where(span > 0, span, 1.0), 0.0)
    return Fn, ideal, nadir


def _extreme_points(Fn: np.ndarray) -> np.ndarray:
    """Per objective, the design minimising it (ties: the smallest sum of the others)."""
    k = Fn.shape[1]
    idx = np.empty(k, dtype=np.int64)
    total = Fn.sum(axis=1)
    for j in range(k):  # k objectives, not designs
        idx[j] = np.lexsort((total, Fn[:, j]))[0]
    return idx


def knee_point(F: np.ndarray) -> int:
    """Index of the knee of a front: the largest distance to the extreme-point hyperplane.

    In normalised objectives, the hyperplane ``a . f = 1`` passes through the k
    extreme points (each minimising one objective); the knee is the design with the
    largest signed distance ``(1 - a . f) / |a|`` towards the ideal point (Das 1999;
    Zhang et al. 2015). When the extreme points do not fix a hyperplane with a
    positive normal (repeated or degenerate extremes), the plane ``sum f = 1``
    through the unit points is used instead.

    Parameters
    ----------
    F : ndarray, shape (m, k), m >= 1, finite

    Returns
    -------
    int
    """
    Fn, _, _ = normalised_front(F)
    if Fn.shape[0] == 0:
        raise ValueError("front must hold at least one design")
    E = Fn[_extreme_points(Fn)]
    a = None
    if np.linalg.matrix_rank(E) == E.shape[0]:
        a = np.linalg.solve(E, np.ones(E.shape[0]))
        if not (np.all(np.isfinite(a)) and np.all(a > 0)):
            a = None
    if a is None:
        a = np.ones(Fn.shape[1])
    d = (1.0 - Fn @ a) / np.linalg.norm(a)
    return int(np.argmax(d))


def closest_to_ideal(F: np.ndarray, p: float = 2.0) -> int:
    """Index of the design nearest (L_p norm) to the ideal point in normalised objectives."""
    Fn, _, _ = normalised_front(F)
    if Fn.shape[0] == 0:
        raise ValueError("front must hold at least one design")
    if not (p >= 1):
        raise ValueError(f"p must be >= 1; got {p!r}")
    d = np.max(Fn, axis=1) if np.isinf(p) else np.sum(Fn ** p, axis=1) ** (1.0 / p)
    return int(np.argmin(d))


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

    F = _as_front(front)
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
