"""The runs of the paper's two examples and their checks against brute force.

The notebooks and ``scmpaper reproduce`` call these; the tests check the numbers they
produce independently of both (``tests/test_reproduce.py``). Tables of the results are in
:mod:`scmpaper.paper.tables`; the files under ``data/`` in :mod:`scmpaper.app.results`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..cellmapping import scm
from ..cellmapping.grid import CellGrid
from ..evaluation import groundtruth
from ..problems import LQRDelayProblem, PIDProblem, Problem
from .instances import lqr_foptd, pid_oscillator
from .printed import SECT42


@dataclass
class Run:
    """One SCM run of a problem: the result, its wall time, and the settings used.

    Attributes
    ----------
    problem : Problem
        The problem solved.
    result : SCMResult
        What :func:`scmpaper.cellmapping.scm.solve` found.
    seconds : float
        Wall time of the solve.
    refine : tuple of tuple of int
        The refinement rounds used.
    cell_map : str
        The cell map used, ``"descent"`` or ``"dominance"``.
    step_rule : str
        The descent map's step rule, ``"centre"`` or ``"trial"``.
    """

    problem: Problem
    result: scm.SCMResult
    seconds: float
    refine: tuple[tuple[int, ...], ...]
    cell_map: str
    step_rule: str = "centre"


def run(problem: Problem, *, refine: tuple[tuple[int, ...], ...] | None = None,
        cell_map: str = "descent", step_rule: str = "centre", progress: bool = False) -> Run:
    """Solve `problem` on its default grid with `refine` rounds (default: the problem's).

    Parameters
    ----------
    problem : Problem
        The problem (its ``divisions`` is the first grid).
    refine : sequence of sequence of int, optional
        Refinement rounds; default ``problem.refine``.
    cell_map, step_rule : str
        As in :func:`scmpaper.cellmapping.scm.solve`: ``step_rule="trial"`` is the
        authors' rule (halve the step until the trial point improves every objective),
        ``"centre"`` our default (the image is the first cell along the direction whose
        centre dominates, else the cell itself).
    progress : bool
        Show progress bars.

    Returns
    -------
    Run
    """
    start = time.perf_counter()
    result = scm.solve(problem, refine=refine, cell_map=cell_map, step_rule=step_rule,
                       progress=progress)
    refine = problem.refine if refine is None else tuple(tuple(r) for r in refine)
    return Run(problem, result, time.perf_counter() - start, refine, cell_map, step_rule)


def sect41(problem: LQRDelayProblem | None = None, **kwargs: Any) -> Run:
    """The Sect. 4.1 run: LQR weights on the paper's 20 x 30 x 10 grid, no refinement.

    Parameters
    ----------
    problem : LQRDelayProblem, optional
        The problem to solve: a notebook passes the one it built (its plant, horizon and
        grid, as the reader set them). Default the paper's, :func:`lqr_foptd`.
    **kwargs
        Options of :func:`run`.

    Returns
    -------
    Run
    """
    return run(lqr_foptd() if problem is None else problem, **kwargs)


def sect42(problem: PIDProblem | None = None,
           refine: tuple[tuple[int, ...], ...] | None = None, **kwargs: Any) -> Run:
    """The Sect. 4.2 run: PID gains on 30 x 18 x 8 with the paper's 7 x 7 x 7 refinement.

    Parameters
    ----------
    problem : PIDProblem, optional
        The problem to solve: a notebook passes the one it built (its oscillator and
        horizon, as the reader set them). Default the paper's, :func:`pid_oscillator`.
    refine : sequence of sequence of int, optional
        Refinement rounds instead of the problem's (the paper's ``[(7, 7, 7)]``).
    **kwargs
        Further options of :func:`run`.

    Returns
    -------
    Run
    """
    return run(pid_oscillator() if problem is None else problem, refine=refine, **kwargs)


def smallest(run: Run, objective: str = "e_IAE") -> tuple[np.ndarray, np.ndarray]:
    """The Pareto design with the smallest value of `objective`, and its objectives.

    Parameters
    ----------
    run : Run
        A reproduction run.
    objective : str
        One of the problem's objective names.

    Returns
    -------
    x, f : ndarray
        The design (q,) and its objectives (k,).
    """
    j = run.problem.objective_names.index(objective)
    i = int(np.argmin(run.result.pareto_front[:, j]))
    return run.result.pareto_set[i], run.result.pareto_front[i]


def brute_force(problem: Problem, refine: tuple[int, ...] = (1, 1, 1)) -> groundtruth.GroundTruth:
    """Ground truth on the problem's grid refined by `refine` (every centre evaluated).

    Parameters
    ----------
    problem : Problem
        The problem; its ``divisions`` times `refine` is the grid evaluated.
    refine : tuple of int
        Subdivisions per axis.

    Returns
    -------
    GroundTruth
    """
    divisions = np.array(problem.divisions) * np.array(refine)
    return groundtruth.brute_force(problem.evaluate, problem.bounds, divisions)


def compare(run: Run, truth: groundtruth.GroundTruth) -> dict[str, float]:
    """SCM result of `run` against the ground truth on the same grid.

    Parameters
    ----------
    run : Run
        A run whose final grid is ``truth.grid``.
    truth : GroundTruth
        The brute-force answer on that grid.

    Returns
    -------
    dict
        :func:`scmpaper.evaluation.groundtruth.compare` and the run's evaluations.
    """
    if run.result.grid != truth.grid:
        raise ValueError(f"run and truth must share a grid; got {run.result.grid} and "
                         f"{truth.grid}")
    out = groundtruth.compare(run.result.cells, run.result.pareto_front, truth)
    out["n_evaluations"] = int(run.result.n_evaluations)
    return out


def missed(run: Run, truth: groundtruth.GroundTruth) -> np.ndarray:
    """Rows of ``truth.front`` whose cells `run` did not find.

    Parameters
    ----------
    run : Run
        A run on the truth's grid.
    truth : GroundTruth
        The brute-force answer.

    Returns
    -------
    ndarray of int
    """
    return np.flatnonzero(~np.isin(truth.cells, run.result.cells))


def original_poles_sect41(problem: LQRDelayProblem, X: np.ndarray) -> np.ndarray:
    """Poles of the delay-free original system (18) under ``u = -k_x x``, sorted, (n, 2).

    Our reading of the paper's Fig. 3 ("the closed-loop poles of the original system
    (18)"): the eigenvalues of ``A - B k_x`` in continuous time, the filter gains and
    the delay left out. Sorted by real part, rightmost (the integrator's) first.

    Parameters
    ----------
    problem : LQRDelayProblem
        The Sect. 4.1 problem.
    X : ndarray, shape (n, 3)
        Weights ``[Q1, Q2, R]``.

    Returns
    -------
    ndarray of complex, shape (n, 2)
    """
    k_x = problem.gains(X)[:, : problem.plant.A.shape[0]]
    A = problem.plant.A[None] - problem.plant.B[None] * k_x[:, None, :]
    ev = np.linalg.eigvals(A)
    order = np.argsort(-ev.real, axis=1)
    return np.take_along_axis(ev, order, axis=1)


def fig8_cells(problem: PIDProblem, splits: tuple[int, ...] = (3, 7)
               ) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Where the Fig. 8 gains sit on the first grid split f x f x f, for each f of `splits`.

    Parameters
    ----------
    problem : PIDProblem
        The Sect. 4.2 problem (its first grid is split).
    splits : tuple of int
        Subdivisions per axis to try.

    Returns
    -------
    list of (f, centre, offset)
        The nearest cell centre and the gains' offset from it in cell widths.
    """
    g8 = np.array(SECT42["fig8_gains"])
    out = []
    for f in splits:
        grid = CellGrid(problem.bounds, np.array(problem.divisions) * f)
        centre = grid.centres(grid.locate(g8[None]))[0]
        out.append((f, centre, np.abs(g8 - centre) / grid.widths))
    return out
