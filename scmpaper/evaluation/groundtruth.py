"""Ground truth for a cell mapping result: every centre of the finest grid.

The SCM result after refinement lives on a grid (for Sect. 4.2, the first grid
30 x 18 x 8 refined 7 x 7 x 7: 210 x 126 x 56 cells). Evaluating every centre of
that grid by brute force and filtering for non-dominance gives the true Pareto
set *of the grid*, so SCM and the truth can be compared as cell sets, with no
interpolation between them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import whole_number
from ..cellmapping.grid import CellGrid
from ..cellmapping.pareto import nondominated
from . import indicators
from .normalisation import ideal_nadir, normalise


@dataclass
class GroundTruth:
    """The non-dominated cells of a full grid.

    Attributes
    ----------
    grid : CellGrid
    cells : ndarray of int, (m,)
        Flat indices of the non-dominated centres.
    front : ndarray, (m, k)
        Their objective values.
    n_evaluations : int
        Centres evaluated (every cell of the grid).
    n_infinite : int
        Centres with a non-finite objective (unstable or unsettled designs).
    seconds : float
    """

    grid: CellGrid
    cells: np.ndarray
    front: np.ndarray
    n_evaluations: int
    n_infinite: int
    seconds: float


def brute_force(fun: Callable[[np.ndarray], np.ndarray], bounds: np.ndarray,
                divisions: Sequence[int], *, chunk_size: int = 200_000) -> GroundTruth:
    """Evaluate `fun` at every centre of the grid `divisions` over `bounds` and filter.

    Parameters
    ----------
    fun : callable
        Vectorised objectives, (n, q) -> (n, k).
    bounds : array_like, (q, 2)
    divisions : sequence of int
        Cells per axis of the full grid.
    chunk_size : int
        Centres per call of `fun` (bounds the memory of one call).
    """
    chunk_size = whole_number(chunk_size, "chunk_size")
    start = time.perf_counter()
    grid = CellGrid(bounds, divisions)
    cells = grid.all_cells()
    F = np.concatenate([_checked(fun, grid.centres(cells[i:i + chunk_size]))
                        for i in range(0, cells.size, chunk_size)])
    F = np.where(np.isnan(F), np.inf, F)
    keep = nondominated(F)
    n_inf = int(np.count_nonzero(~np.all(np.isfinite(F), axis=1)))
    return GroundTruth(grid, cells[keep], F[keep], cells.size, n_inf,
                       time.perf_counter() - start)


def _checked(fun: Callable[[np.ndarray], np.ndarray], X: np.ndarray) -> np.ndarray:
    F = np.asarray(fun(X), dtype=float)
    if F.ndim != 2 or F.shape[0] != X.shape[0]:
        raise ValueError(f"fun must map (n, q) designs to (n, k) objectives; got shape "
                         f"{F.shape} for n = {X.shape[0]}")
    return F


def compare(cells: np.ndarray, front: np.ndarray, truth: GroundTruth) -> dict[str, float]:
    """Compare an approximation (cells of ``truth.grid`` and their front) with the truth.

    Parameters
    ----------
    cells : array_like of int, shape (p,)
        Flat indices in ``truth.grid`` of the cells found (e.g. ``SCMResult.cells`` of a run
        on the same finest grid).
    front : array_like, shape (p, k)
        Their objective values.
    truth : GroundTruth
        From :func:`brute_force`, with at least one non-dominated cell.

    Returns
    -------
    dict
        ``n_cells``: number of cells found; ``recall``: share of the true non-dominated
        cells found; ``precision``: share
        of the found cells that are truly non-dominated; ``igd`` and ``hausdorff``:
        distances between the fronts in objectives normalised by the true front's
        ideal and nadir points (IGD from the true front to the found one).
    """
    if truth.cells.size == 0:
        raise ValueError("truth has no finite non-dominated cell to compare with")
    cells = np.asarray(cells, dtype=np.int64)
    hit = np.isin(cells, truth.cells)
    ideal, nadir = ideal_nadir(truth.front)
    ours = normalise(front, ideal, nadir)
    ref = normalise(truth.front, ideal, nadir)
    return {
        "n_cells": int(cells.size),
        "recall": float(np.count_nonzero(hit)) / truth.cells.size,
        "precision": float(np.count_nonzero(hit)) / max(cells.size, 1),
        "igd": indicators.igd(ours, ref),
        "hausdorff": indicators.hausdorff(ours, ref),
    }
