"""Cost and quality against the number of design variables: what notebook 06 measures.

A grid method pays for every added design variable with a factor of cells: the first grid
has ``N^q`` cells, a refinement by ``f`` per axis ``f^q`` subcells per kept cell, so at a
fixed budget of evaluations the resolution per axis falls as ``budget^(1/q)``
(:func:`resolution`). To compare methods across q on one scale, their fronts are measured
against the **union** of all of them (:func:`union_front`), optionally restricted to a region
of interest of the objectives (:func:`in_region`), and :func:`on_front` counts how many
points of each front the union keeps.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .._checks import positive, whole_number
from ..cellmapping.pareto import nondominated


def union_front(fronts: Iterable[np.ndarray]) -> np.ndarray:
    """The non-dominated finite rows of several fronts taken together.

    Parameters
    ----------
    fronts : iterable of ndarray, shape (m_i, k)
        Objective values (minimised); rows holding NaN or inf are dropped.

    Returns
    -------
    ndarray, shape (m, k)
        The union's non-dominated rows, duplicates removed, in lexicographic order.

    Examples
    --------
    >>> union_front([np.array([[1.0, 3.0], [2.0, 2.0]]), np.array([[1.5, 1.5], [1.0, 3.0]])])
    array([[1. , 3. ],
           [1.5, 1.5]])
    """
    rows = [np.asarray(F, dtype=float) for F in fronts]
    rows = [F for F in rows if F.size]
    if not rows:
        raise ValueError("fronts must hold at least one non-empty front")
    U = np.concatenate(rows)
    U = U[np.all(np.isfinite(U), axis=1)]
    return np.unique(U[nondominated(U)], axis=0)


def in_region(F: np.ndarray, upper: Iterable[float]) -> np.ndarray:
    """Rows of `F` within a region of interest ``F <= upper`` (all objectives).

    Parameters
    ----------
    F : ndarray, shape (m, k)
        Objective values.
    upper : sequence of float, length k
        Largest value of each objective; ``inf`` leaves an objective free.

    Returns
    -------
    ndarray, shape (m', k)
    """
    F = np.asarray(F, dtype=float)
    upper = np.asarray(list(upper), dtype=float)
    if upper.shape != (F.shape[1],):
        raise ValueError(f"upper must have {F.shape[1]} entries (one per objective); got "
                         f"{upper.shape}")
    return F[np.all(F <= upper, axis=1)]


def on_front(F: np.ndarray, union: np.ndarray) -> int:
    """How many rows of `F` are points of the front `union` (exactly, as floats).

    Parameters
    ----------
    F : ndarray, shape (m, k)
        A front.
    union : ndarray, shape (u, k)
        The union front, e.g. from :func:`union_front`.

    Returns
    -------
    int
    """
    F = np.ascontiguousarray(F, dtype=float)
    union = np.ascontiguousarray(union, dtype=float)
    if F.size == 0 or union.size == 0:
        return 0
    if F.ndim != 2 or union.ndim != 2 or F.shape[1] != union.shape[1]:
        raise ValueError(f"F and union must be (m, k) and (u, k) fronts of the same k; got "
                         f"{F.shape} and {union.shape}")
    row = np.dtype([("", float)] * F.shape[1])
    return int(np.isin(F.view(row).ravel(), union.view(row).ravel()).sum())


def resolution(budget: float, q: int) -> float:
    """Cells per axis of a regular grid of `budget` cells in `q` dimensions.

    Parameters
    ----------
    budget : float
        Cells (evaluations) available.
    q : int
        Design variables.

    Returns
    -------
    float
        ``budget ** (1 / q)``.

    Examples
    --------
    >>> round(resolution(1e8, 5), 1), round(resolution(1e8, 8), 1)
    (39.8, 10.0)
    """
    q = whole_number(q, "q")
    budget = positive(budget, "budget")
    return budget ** (1.0 / q)


__all__ = ["in_region", "on_front", "resolution", "union_front"]
