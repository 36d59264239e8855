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
from tqdm.auto import tqdm

from .._checks import as_objective_values, whole_number
from ..cellmapping.grid import CellGrid
from ..cellmapping.memory import as_budget, check_memory, evaluation_bytes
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
        Centres with a non-finite objective (unstable or unsettled designs, and failed
        evaluations).
    seconds : float
        Wall time of the brute force.
    n_nan : int
        Centres whose evaluation failed (NaN), a part of ``n_infinite``.
    """

    grid: CellGrid
    cells: np.ndarray
    front: np.ndarray
    n_evaluations: int
    n_infinite: int
    seconds: float
    n_nan: int = 0


def brute_force(fun: Callable[[np.ndarray], np.ndarray], bounds: np.ndarray,
                divisions: Sequence[int], *, chunk_size: int = 200_000,
                max_memory: float | None = None, progress: bool = False) -> GroundTruth:
    """Evaluate `fun` at every centre of the grid `divisions` over `bounds` and filter.

    Parameters
    ----------
    fun : callable
        Vectorised objectives, (n, q) -> (n, k); +inf for an infeasible design, NaN for a
        failed evaluation (counted in ``n_nan``), never -inf.
    bounds : array_like, (q, 2)
        The design box ``[[lo, hi], ...]``.
    divisions : sequence of int
        Cells per axis of the full grid.
    chunk_size : int
        Centres per call of `fun` (bounds the memory of one call).
    max_memory : float, optional
        Memory budget in bytes (default: 60 % of the machine's memory, see
        :mod:`scmpaper.cellmapping.memory`); checked after one probe evaluation, before any
        array proportional to the grid is allocated.
    progress : bool
        Show a progress bar over the centres.

    Returns
    -------
    GroundTruth

    Raises
    ------
    MemoryBudgetError
        If the grid's values and the filter would not fit in `max_memory`.
    """
    chunk_size = whole_number(chunk_size, "chunk_size")
    budget = as_budget(max_memory)
    start = time.perf_counter()
    grid = CellGrid(bounds, divisions)
    probe = as_objective_values(fun(grid.centres(np.zeros(1, dtype=np.int64))), 1)
    k = probe.shape[1]
    check_memory(evaluation_bytes(grid.n_cells, grid.q, k), budget,
                 f"a brute force over {grid.n_cells:,} centres",
                 "use a coarser grid, or a larger max_memory (bytes)")
    F = np.empty((grid.n_cells, k))
    F[0] = probe[0]  # the probe is centre 0: every centre is evaluated exactly once
    with tqdm(total=grid.n_cells, desc="brute force", unit="centre", disable=not progress,
              leave=False, initial=1) as bar:
        for lo in range(1, grid.n_cells, chunk_size):
            cells = np.arange(lo, min(lo + chunk_size, grid.n_cells), dtype=np.int64)
            F[cells] = as_objective_values(fun(grid.centres(cells)), cells.size, k)
            bar.update(cells.size)
    return from_values(grid, F, time.perf_counter() - start)


def from_values(grid: CellGrid, F: np.ndarray, seconds: float = 0.0,
                kind: str = "pareto") -> GroundTruth:
    """The ground truth of a grid whose every centre has been evaluated already.

    Parameters
    ----------
    grid : CellGrid
        The grid.
    F : ndarray, shape (n_cells, k)
        Objective values of every centre in flat-index order (NaN: a failed evaluation).
    seconds : float
        Wall time the values took, reported as the ground truth's.
    kind : {"pareto", "weak"}
        The non-dominance filter (:func:`scmpaper.cellmapping.pareto.nondominated`).

    Returns
    -------
    GroundTruth
    """
    F = np.asarray(F, dtype=float)
    if F.ndim != 2 or F.shape[0] != grid.n_cells:
        raise ValueError(f"F must have one row per cell of the grid ({grid.n_cells}); "
                         f"got shape {F.shape}")
    n_nan = int(np.count_nonzero(np.any(np.isnan(F), axis=1)))
    # no copy with NaN made inf: the filter never keeps a non-finite row, NaN or inf
    keep = np.flatnonzero(nondominated(F, kind=kind))
    n_inf = int(np.count_nonzero(~np.all(np.isfinite(F), axis=1)))
    return GroundTruth(grid, keep, F[keep], grid.n_cells, n_inf, seconds, n_nan)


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
