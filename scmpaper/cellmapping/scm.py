"""The simple cell mapping method for multi-objective optimisation (Sect. 3.1 of the paper).

:func:`solve` is the whole algorithm: it knows nothing of control, any vectorised function
``fun(X (n, q)) -> (n, k)`` to be minimised over a box will do. One round:

1. evaluate ``fun`` once at every cell centre (cached across rounds, in chunks, optionally
   through a ``concurrent.futures``-style executor; NaN is read as +inf and counted);
2. build the cell map: the descent map (12)-(14) or the gradient-free dominance map
   (:mod:`.cellmap`);
3. unravel it with Hsu's algorithm (:mod:`.unravel`), the sink being a cell of its own;
4. candidates = periodic cells other than the sink; keep the non-dominated ones
   (:func:`.pareto.nondominated`); optionally add their neighbours and filter again.

Each refinement round splits the kept cells into ``n_1 x ... x n_q`` subcells and repeats the
round on those subcells alone; a region the coarse grid missed is never recovered.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import one_of
from . import cellmap
from .descent import check_objective_count
from .grid import SINK, CellGrid
from .memory import as_budget, check_memory, round_bytes
from .pareto import KINDS, nondominated
from .rounds import (
    Evaluator,
    MapOptions,
    RoundValues,
    Solvable,
    check_executor,
    prepare,
    run_round,
)


@dataclass
class RoundInfo:
    """Counts of one round of :func:`solve`.

    Attributes
    ----------
    divisions : tuple of int
        Cells per axis of the round's grid.
    n_cells : int
        Cells in the round's map (the whole grid in round 0, the subcells of the kept cells
        afterwards).
    n_candidates : int
        Periodic cells other than the sink, before the non-dominance filter.
    n_pareto : int
        Cells kept after the filter (and after the neighbours, with ``add_neighbours``).
    n_evaluations : int
        Rows evaluated by ``fun`` in the round; round 0 includes the probe.
    n_groups : int
        Periodic groups found by the unravelling, the sink's group included.
    seconds : float
        Wall time of the round (not shown by ``repr``).
    """

    divisions: tuple[int, ...]
    n_cells: int
    n_candidates: int
    n_pareto: int
    n_evaluations: int
    n_groups: int
    seconds: float = field(repr=False)  # timings stay out of printed results

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and numbers, for JSON (``divisions`` becomes a list)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass
class SCMResult:
    """What :func:`solve` found.

    Attributes
    ----------
    pareto_set : ndarray, shape (m, q)
        Centres of the Pareto cells of the final grid.
    pareto_front : ndarray, shape (m, k)
        Objective values at those centres.
    cells : ndarray of int64, shape (m,)
        Flat indices of the Pareto cells in ``grid`` (sorted).
    grid : CellGrid
        The final (finest) grid.
    cell_widths : ndarray, shape (q,)
        Cell widths of the final grid.
    n_evaluations : int
        Rows evaluated by ``fun`` in total (each centre once).
    n_nan : int
        Evaluated rows that held a NaN (a failed evaluation, read as +inf).
    rounds : list of RoundInfo
        Per round: grid divisions, cells in the map, candidates, Pareto cells, evaluations
        in the round and wall time.
    candidates : ndarray of int64
        The periodic cells (without the sink) of the final round, before the filter.
    groups : ndarray of int64, shape (m,)
        Hsu group number of each Pareto cell in the final round (0 for an added neighbour
        outside the unravelled set).
    periods : ndarray of int64, shape (m,)
        Period of that group (1 for the fixed points the maps produce).
    cell_map : str
        The cell map used.
    fun_seconds : float
        Wall time spent waiting for ``fun``.
    nan_designs : ndarray, shape (n_nan, q)
        The designs whose evaluation returned NaN, in the order they were evaluated.
    """

    pareto_set: np.ndarray
    pareto_front: np.ndarray
    cells: np.ndarray
    grid: CellGrid
    cell_widths: np.ndarray
    n_evaluations: int
    n_nan: int
    rounds: list[RoundInfo] = field(default_factory=list)
    candidates: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    groups: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    periods: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    cell_map: str = "descent"
    fun_seconds: float = 0.0
    nan_designs: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def n_pareto(self) -> int:
        return int(self.cells.size)

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and numbers, for JSON."""
        return {
            "pareto_set": self.pareto_set.tolist(),
            "pareto_front": self.pareto_front.tolist(),
            "cells": self.cells.tolist(),
            "bounds": self.grid.bounds.tolist(),
            "divisions": self.grid.divisions.tolist(),
            "cell_widths": self.cell_widths.tolist(),
            "n_evaluations": self.n_evaluations,
            "n_nan": self.n_nan,
            "rounds": [r.to_dict() for r in self.rounds],
            "groups": self.groups.tolist(),
            "periods": self.periods.tolist(),
            "cell_map": self.cell_map,
            "fun_seconds": self.fun_seconds,
            "nan_designs": self.nan_designs.tolist(),
        }


def _check_round(r: int, n_cells: int, q: int, k: int, budget: float, cached: int = 0) -> None:
    """Refuse round `r` of `n_cells` cells if it would not fit in `budget` bytes."""
    hint = ("use a coarser grid (divisions), fewer or smaller refinement rounds (refine), or "
            "a larger budget (max_memory=BYTES in Python, --max-memory GIB on the command line)")
    check_memory(round_bytes(n_cells, q, k) + cached, budget,
                 f"round {r} of the cell mapping, {n_cells:,} cells", hint)


def check_memory_plan(divisions: Sequence[int], refine: Sequence[Sequence[int]], k: int,
                      max_memory: float | None = None) -> None:
    """Refuse, before anything is allocated, a run whose rounds cannot fit in memory.

    The first round holds every cell of the grid; a refinement round holds at least the
    subcells of one kept cell (how many cells are kept is known only when the previous
    round has run, and :func:`solve` checks that round again then).

    Parameters
    ----------
    divisions : sequence of int
        Cells per axis of the first grid.
    refine : sequence of sequence of int
        Refinement rounds, each with one subdivision per axis.
    k : int
        Number of objectives.
    max_memory : float, optional
        Budget in bytes (default :func:`.memory.default_max_memory`).

    Raises
    ------
    MemoryBudgetError
        Naming the round, its estimated need, the budget and what to change.
    """
    budget = as_budget(max_memory)
    q = len(divisions)
    _check_round(0, math.prod(int(d) for d in divisions), q, k, budget)
    for r, f in enumerate(refine, 1):  # even one kept cell's subcells must fit
        _check_round(r, math.prod(int(v) for v in f), q, k, budget)


def solve(fun: Solvable | Callable[[np.ndarray], np.ndarray],
          bounds: Sequence[Sequence[float]] | np.ndarray | None = None,
          divisions: Sequence[int] | np.ndarray | int | None = None, *,
          refine: Sequence[Sequence[int] | int] | None = None,
          cell_map: str = "descent",
          descent_backend: str = "fast",
          add_neighbours: bool = False,
          chunk_size: int = 100_000,
          executor: Any = None,
          progress: bool = True,
          max_step: float = 1.0,
          metric: str = "cells",
          step_rule: str = "centre",
          dominance: str = "pareto",
          max_memory: float | None = None,
          backend: str | None = None) -> SCMResult:
    """Approximate the Pareto set of ``min fun(x)`` over a box with the simple cell mapping.

    Parameters
    ----------
    fun : Solvable or callable
        A problem (:class:`Solvable`, e.g. :func:`scmpaper.paper.pid_oscillator`), whose
        ``evaluate``, ``bounds``, ``divisions`` and ``refine`` are used unless given here;
        or vectorised objectives: ``fun(X)`` with ``X`` of shape (n, q) returns (n, k). NaN
        is read as +inf (an infeasible design) and counted.
    bounds : array_like, shape (q, 2)
        The design box ``[[lo, hi], ...]`` (required with a function).
    divisions : array_like of int, shape (q,)
        Cells per axis of the first grid (required with a function).
    refine : sequence of array_like of int
        Refinement rounds: each entry splits every kept cell into ``n_1 x ... x n_q``
        subcells (a scalar for every axis) and runs the method again on the subcells alone;
        ``[(7, 7, 7)]`` is one round. Default: the problem's rounds, or none for a function.
    cell_map : {"descent", "dominance", "none"}
        The descent map (12) with the Fliege-Svaiter direction (13)-(14), the gradient-free
        dominance map, or no map at all (every finite centre of a round goes to the filter:
        the baseline that shows what a map contributes); see :mod:`.cellmap`.
    descent_backend : {"fast", "cvxpy"}
        Solver of (14).
    add_neighbours : bool
        After the filter, also evaluate the 3^q - 1 neighbours of the kept cells and filter
        again (they are part of the set refined next).
    chunk_size : int
        Rows per call of ``fun``.
    executor : concurrent.futures.Executor-like, optional
        Anything with ``submit(fn, *args) -> future`` (a ``ProcessPoolExecutor``, a dask
        ``Client.get_executor()``); ``fun`` must then be picklable for process workers.
    progress : bool
        Show tqdm progress bars for the evaluations.
    max_step, metric, step_rule
        Step rule and coordinates of the descent map, see :func:`.cellmap.descent_map`.
        The default ``step_rule="centre"`` evaluates nothing but cell centres;
        ``"trial"`` (the group's rule) also evaluates ``fun`` at the trial points, counted
        in ``n_evaluations`` but not cached.
    dominance : {"pareto", "weak"}
        The candidate filter (:func:`.pareto.nondominated`): ``"pareto"`` keeps the
        non-dominated candidates (Definition 1), ``"weak"`` every candidate that no other one
        beats strictly in every objective.
    max_memory : float, optional
        Memory budget of a round in bytes (default: 60 % of the machine's memory,
        :func:`.memory.default_max_memory`; ``float("inf")`` switches the check off). Each
        round's need is estimated from its cell count, q and k (:func:`.memory.round_bytes`)
        before anything proportional to the grid is allocated.
    backend : {"compiled", "numpy"}, optional
        Implementation of the cell map and of the non-dominance filter (None:
        :func:`scmpaper._backend.default_backend`); both give the same cells.

    Returns
    -------
    SCMResult

    Raises
    ------
    ValueError
        For bad ``bounds``, ``divisions``, ``refine``, ``cell_map``, ``descent_backend``,
        ``chunk_size``, ``executor``, ``max_memory``, ``backend`` or descent-map options,
        all before any evaluation; if ``fun``, called on one centre first, does not return
        shape (1, k) or returns -inf (objectives must be bounded below).
    MemoryBudgetError
        A ``ValueError`` raised before a round that would need more than ``max_memory``
        (after the probe for the first round, before subdividing for the others), with the
        estimate, the budget and what to change.

    Examples
    --------
    Two objectives ``|x - a|^2`` and ``|x - b|^2`` in the plane: the Pareto set is the
    segment from a to b.

    >>> import numpy as np
    >>> a, b = np.array([0.2, 0.2]), np.array([0.8, 0.8])
    >>> def f(X):
    ...     return np.column_stack([((X - a) ** 2).sum(1), ((X - b) ** 2).sum(1)])
    >>> res = solve(f, [[0, 1], [0, 1]], (20, 20), refine=[(2, 2)], progress=False)
    >>> bool(np.all(np.abs(res.pareto_set[:, 0] - res.pareto_set[:, 1]) < 0.1))
    True
    """
    plan = prepare(fun, bounds, divisions, refine)
    chunk_size = check_executor(chunk_size, executor)
    options = MapOptions(cell_map, descent_backend, metric, max_step, step_rule, backend)
    one_of(dominance, KINDS, "dominance")
    budget = as_budget(max_memory)
    grid, factors = plan.grid, plan.factors
    cache = plan.new_cache()
    evaluate = Evaluator(plan.fun, chunk_size, executor, progress)

    # Probe one centre first, without enumerating the grid: a wrong output is reported, and
    # k is known for the memory estimate, before anything proportional to the grid exists.
    probe = np.zeros(1, dtype=np.int64)
    k = RoundValues(grid, cache, evaluate, "probe").centres(probe).shape[1]
    check_objective_count(k, cell_map, descent_backend)  # before the first round
    check_memory_plan(grid.divisions, factors, k, budget)

    cells = kept = grid.all_cells()
    rounds: list[RoundInfo] = []
    for r in range(len(factors) + 1):
        t0 = time.perf_counter()
        n_eval0 = evaluate.n_evaluations if r > 0 else 0  # round 0 includes the probe
        if r > 0:
            n_sub = kept.size * math.prod(int(v) for v in factors[r - 1])
            _check_round(r, n_sub, grid.q, k, budget, cached=cache.nbytes)
            grid, cells = grid.subdivide(kept, factors[r - 1])
        values = RoundValues(grid, cache, evaluate, f"SCM round {r}")
        rnd = run_round(values, cells, options, dominance)
        kept, F_kept = rnd.kept_cells, rnd.kept_values
        if add_neighbours and kept.size:
            check_memory(8 * kept.size * 3**grid.q, budget, f"the neighbours of the "
                         f"{kept.size} kept cells of round {r}", "set add_neighbours=False")
            kept, F_kept = _with_neighbours(values, kept, F_kept, dominance, options.backend)
        rounds.append(RoundInfo(tuple(grid.divisions.tolist()), int(cells.size),
                                int(rnd.candidates.size), int(kept.size),
                                evaluate.n_evaluations - n_eval0, rnd.unravelled.n_groups,
                                time.perf_counter() - t0))

    un = rnd.unravelled
    pos = cellmap.positions(cells, kept, grid.n_cells)
    inside = pos >= 0
    groups = np.zeros(kept.size, dtype=np.int64)
    periods = np.zeros(kept.size, dtype=np.int64)
    groups[inside], periods[inside] = un.group[pos[inside]], un.period[pos[inside]]
    return SCMResult(
        pareto_set=grid.centres(kept), pareto_front=F_kept, cells=kept, grid=grid,
        cell_widths=grid.widths.copy(), n_evaluations=evaluate.n_evaluations,
        n_nan=evaluate.n_nan, rounds=rounds, candidates=cells[rnd.candidates], groups=groups,
        periods=periods, cell_map=cell_map, fun_seconds=evaluate.seconds,
        nan_designs=evaluate.nan_array(grid.q))


def _with_neighbours(values: RoundValues, kept: np.ndarray, F_kept: np.ndarray,
                     dominance: str, backend: str) -> tuple[np.ndarray, np.ndarray]:
    """The kept cells with their 3^q - 1 neighbours, evaluated and filtered again."""
    grid = values.grid
    nb = np.unique(grid.neighbours(kept))
    nb = np.setdiff1d(nb[nb != SINK], kept, assume_unique=True)
    both = np.concatenate([kept, nb])
    F_both = np.concatenate([F_kept, values.centres(nb)])
    nd = nondominated(F_both, kind=dominance, backend=backend)
    order = np.argsort(both[nd])
    return both[nd][order], F_both[nd][order]
