"""Where the paper's Pareto counts may come from: filter, overshoot and refinement.

The paper reports 1,198 Pareto cells for Sect. 4.1 (a 20 x 30 x 10 grid, no refinement) and
5,961 for Sect. 4.2 (30 x 18 x 8 refined 7 x 7 x 7); the non-dominated centres of those
grids number 65 and 21,897. Three choices the paper leaves open change the count:

* the **filter**: standard Pareto dominance, or the *weak* filter that removes a cell only
  when another is strictly better in every objective (what a MATLAB test
  ``if F(w) <= F(v) & F(w) ~= F(v)`` of two vectors does: ``if`` of a vector is true only
  when every element is) -- :func:`scmpaper.cellmapping.pareto.nondominated`;
* the **overshoot**: clipped at 0 (many ties at ``M_p = 0``) or signed
  (:mod:`scmpaper.control.overshoot`);
* the **refinement**: Fig. 8's gains are centres of the first grid split 3 x 3 x 3, and
  the group's GPU code subdivides into ``2 div + 1 = 3`` per axis.

:func:`count_table` counts, for every combination, the cells SCM keeps and the cells a brute
force over the same grid keeps. Each brute force (:func:`tabulate`) evaluates every centre
once with the signed overshoot; the clipped one is ``max(0, M_p)`` of the same values, and
every centre SCM evaluates (odd refinement factors) is a centre of that grid, so the SCM runs
read their values from the same table (:class:`Tabulated`) instead of evaluating again.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..cellmapping import scm
from ..cellmapping.grid import CellGrid
from ..cellmapping.pareto import nondominated
from ..problems import Problem


class Tabulated:
    """Objective values read from a table over every centre of a grid, as a function.

    Parameters
    ----------
    grid : CellGrid
        The grid whose centres were evaluated.
    values : ndarray, shape (n_cells, k)
        Objective values of every centre, in flat-index order.

    Notes
    -----
    A point is looked up in the cell that holds it, so a centre of any coarser grid whose
    subdivision into this grid is odd (the middle subcell's centre) reads its own value.
    ``n_calls`` and ``n_rows`` count the lookups.
    """

    def __init__(self, grid: CellGrid, values: np.ndarray) -> None:
        if values.shape[0] != grid.n_cells:
            raise ValueError(f"values must have one row per cell ({grid.n_cells}); "
                             f"got {values.shape}")
        self.grid, self.values = grid, values
        self.n_calls = self.n_rows = 0

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """The tabulated values of the cells holding the points X (n, q), shape (n, k)."""
        self.n_calls += 1
        self.n_rows += len(X)
        return self.values[self.grid.locate(X)]


class _Convention:
    """A signed-overshoot problem's objectives in the chosen overshoot convention."""

    def __init__(self, problem: Problem, column: int, overshoot: str) -> None:
        self.problem, self.column, self.overshoot = problem, column, overshoot

    def __call__(self, X: np.ndarray) -> np.ndarray:
        F = self.problem.evaluate(X)
        if self.overshoot == "clipped":
            F[:, self.column] = np.maximum(0.0, F[:, self.column])
        return F


@dataclass
class Tabulation:
    """Every centre of a grid evaluated once, with the signed overshoot.

    Attributes
    ----------
    grid : CellGrid
        The grid.
    values : ndarray, shape (n_cells, k)
        Objective values of every centre in flat-index order (NaN, a failed evaluation,
        as +inf).
    seconds : float
        Wall time of the evaluation.
    """

    grid: CellGrid
    values: np.ndarray
    seconds: float

    def clipped(self, column: int) -> np.ndarray:
        """The values with the overshoot of `column` clipped at 0 (the default convention).

        Parameters
        ----------
        column : int
            The column of M_p.

        Returns
        -------
        ndarray, shape (n_cells, k)
        """
        F = self.values.copy()
        F[:, column] = np.maximum(0.0, F[:, column])
        return F


def tabulate(problem: Problem, refine: tuple[int, ...] | None = None,
             chunk: int = 200_000) -> Tabulation:
    """Evaluate every centre of the problem's first grid, split `refine` per axis.

    Parameters
    ----------
    problem : Problem
        A problem built with ``overshoot="signed"``.
    refine : tuple of int, optional
        Subdivisions per axis of the first grid (odd, so that every centre of the first
        grid is a centre of this one); None for the first grid itself.
    chunk : int
        Centres per call of ``problem.evaluate``.

    Returns
    -------
    Tabulation
    """
    if getattr(problem, "overshoot", "signed") != "signed":
        raise ValueError("problem must be built with overshoot='signed'; the clipped "
                         "values are max(0, M_p) of the same evaluations")
    factor = np.ones(problem.n_var, dtype=int) if refine is None else np.asarray(refine)
    if np.any(factor % 2 == 0):
        raise ValueError(f"refine must be odd on every axis (a coarse centre is then a fine "
                         f"one); got {refine}")
    t0 = time.perf_counter()
    grid = CellGrid(problem.bounds, np.asarray(problem.divisions) * factor)
    F = np.empty((grid.n_cells, problem.n_obj))
    for lo in range(0, grid.n_cells, chunk):
        cells = np.arange(lo, min(lo + chunk, grid.n_cells))
        F[cells] = problem.evaluate(grid.centres(cells))
    return Tabulation(grid, np.where(np.isnan(F), np.inf, F), time.perf_counter() - t0)


@dataclass
class Count:
    """Cells kept by SCM and by a brute force over the same grid, for one combination.

    Attributes
    ----------
    dominance : str
        The filter, ``"pareto"`` or ``"weak"``.
    overshoot : str
        The overshoot convention, ``"clipped"`` or ``"signed"``.
    refine : tuple of int or None
        The refinement round (None: the first grid alone).
    cell_map, step_rule : str
        The SCM run.
    scm : int
        Cells SCM keeps.
    brute_force : int
        Cells the filter keeps among all centres of the same grid.
    n_grid : int
        Centres of that grid.
    scm_evaluations : int
        Objective values SCM read.
    """

    dominance: str
    overshoot: str
    refine: tuple[int, ...] | None
    cell_map: str
    step_rule: str
    scm: int
    brute_force: int
    n_grid: int
    scm_evaluations: int


#: The SCM runs of a count table: (cell map, step rule).
MAPS = (("descent", "centre"),)


def count_table(problem: Problem, tabulations: dict[tuple[int, ...] | None, Tabulation],
                dominances: Sequence[str] = ("pareto", "weak"),
                overshoots: Sequence[str] = ("clipped", "signed"),
                maps: Sequence[tuple[str, str]] = MAPS) -> list[Count]:
    """Pareto cell counts of SCM and of the brute force for every combination.

    Parameters
    ----------
    problem : Problem
        The problem tabulated (its first grid and box; ``M_p`` one of its objectives).
    tabulations : dict
        From the refinement (or None for the first grid alone) to its :func:`tabulate`.
    dominances : sequence of str
        Filters (:data:`scmpaper.cellmapping.pareto.KINDS`).
    overshoots : sequence of str
        Overshoot conventions (:data:`scmpaper.control.overshoot.OVERSHOOTS`).
    maps : sequence of (str, str)
        SCM runs as (cell map, step rule) of :func:`scmpaper.cellmapping.scm.solve`.

    Returns
    -------
    list of Count
        In the order refinement, overshoot, dominance, map.
    """
    m = problem.objective_names.index("M_p")
    rows = []
    for refine, tab in tabulations.items():
        for overshoot in overshoots:
            table = tab.values if overshoot == "signed" else tab.clipped(m)
            for dominance in dominances:
                brute = int(np.count_nonzero(nondominated(table, kind=dominance)))
                for cell_map, step_rule in maps:
                    # the trial rule evaluates off the centres: it needs the problem itself
                    fun = Tabulated(tab.grid, table) if step_rule == "centre" else \
                        _Convention(problem, m, overshoot)
                    res = scm.solve(fun, problem.bounds,
                                    problem.divisions,
                                    refine=[] if refine is None else [tuple(refine)],
                                    cell_map=cell_map, step_rule=step_rule,
                                    dominance=dominance, progress=False)
                    rows.append(Count(dominance, overshoot, refine, cell_map, step_rule,
                                      res.n_pareto, brute, tab.grid.n_cells,
                                      res.n_evaluations))
    return rows


def closest(counts: Sequence[Count], paper_count: int) -> Count:
    """The combination whose brute-force count is nearest the paper's.

    Parameters
    ----------
    counts : sequence of Count
        From :func:`count_table`.
    paper_count : int
        The count the paper reports.

    Returns
    -------
    Count
    """
    return min(counts, key=lambda c: abs(c.brute_force - paper_count))


def smallest(tab: Tabulation, names: Sequence[str], objective: str = "e_IAE"
             ) -> tuple[np.ndarray, np.ndarray]:
    """The centre of a tabulated grid with the smallest value of `objective`.

    Parameters
    ----------
    tab : Tabulation
        Every centre of the grid, evaluated.
    names : sequence of str
        The objective names of its columns.
    objective : str
        One of them.

    Returns
    -------
    x, f : ndarray
        The design and its objectives (signed overshoot).
    """
    i = int(np.argmin(tab.values[:, list(names).index(objective)]))
    return tab.grid.centres([i])[0], tab.values[i]
