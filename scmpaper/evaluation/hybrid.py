"""SCM followed by the continuous descent phase, as one method of a comparison at equal cost.

:func:`scm_descent` runs :func:`scmpaper.cellmapping.scm.solve` and then
:func:`scmpaper.cellmapping.polish.polish` from the centre of every kept cell; the
:class:`SCMDescent` it returns counts the evaluations of both phases together and returns,
as the evolutionary baselines do (:func:`scmpaper.evaluation.baseline.run_moea`), the
non-dominated designs among everything it evaluated, with a history of that archive against
evaluations for quality curves.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..cellmapping.polish import Polished, polish
from ..cellmapping.scm import SCMResult, solve
from .baseline import History

#: The difference step of the comparisons (a thousandth of the box, see ``polish``'s ``h``).
STEP = 1e-3


@dataclass
class SCMDescent:
    """An SCM run and the descent phase after it.

    Attributes
    ----------
    scm : SCMResult
        The cell-mapping run.
    polished : Polished
        The descent phase from its kept cells' centres.
    scm_seconds, descent_seconds : float
        Wall time of each phase.
    """

    scm: SCMResult
    polished: Polished
    scm_seconds: float
    descent_seconds: float

    @property
    def n_evaluations(self) -> int:
        """Evaluations of both phases together."""
        return int(self.scm.n_evaluations + self.polished.n_evaluations)

    @property
    def X(self) -> np.ndarray:
        """Non-dominated designs among the kept centres and everything the descent evaluated."""
        return self.polished.archive_X

    @property
    def F(self) -> np.ndarray:
        """Their objective values."""
        return self.polished.archive_F

    @property
    def history(self) -> History:
        """``(evaluations of both phases so far, archive front then)`` per descent iteration."""
        return [(self.scm.n_evaluations + n, F) for n, F in self.polished.history]


def scm_descent(problem: Any, *, budget: int = 16, h: float = STEP,
                **solve_options: Any) -> SCMDescent:
    """SCM on `problem`, then the descent phase from the centres of its kept cells.

    Parameters
    ----------
    problem : Problem
        Anything :func:`scmpaper.cellmapping.scm.solve` takes with its own ``bounds``.
    budget : int
        Evaluations each kept centre may spend in the descent (``polish``'s ``budget``).
    h : float
        Difference step in scaled coordinates (``polish``'s ``h``).
    **solve_options
        Passed to :func:`scmpaper.cellmapping.scm.solve` (``refine``, ``divisions``, ...).

    Returns
    -------
    SCMDescent
    """
    solve_options.setdefault("progress", False)
    t0 = time.perf_counter()
    result: SCMResult = solve(problem, **solve_options)
    t1 = time.perf_counter()
    out = polish(problem.evaluate, result.pareto_set, result.pareto_front, result.grid.bounds,
                 budget=budget, h=h, history=True)
    return SCMDescent(result, out, t1 - t0, time.perf_counter() - t1)
