"""A problem on the quotient by a scale invariance: its design ratios, mapped back.

The LQR weights ``(Q1, Q2, R)`` and ``c (Q1, Q2, R)`` give the same gain, so the Sect. 4.1
objectives depend on the ratios ``Q1 / R`` and ``Q2 / R`` only (the paper says so, and
:func:`scmpaper.cellmapping.invariance.detect_invariance` finds it in the objective values).
:class:`QuotientProblem` wraps any problem with a scale invariance: its design variables are
the log-ratios ``y_j = log(x_j / x_r)`` to a reference variable (the last by default), its
box the one of every ratio some design of the original box has, and every evaluation maps
``y`` back to a design of that box (:class:`scmpaper.cellmapping.invariance.ScaleQuotient`).
Ratios no design of the box has are outside the problem's domain (:meth:`in_domain`): they
are infeasible without an evaluation (+inf), and :func:`scmpaper.explore` does not count
them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._checks import as_designs
from ..cellmapping.grid import as_counts
from ..cellmapping.invariance import ScaleQuotient


class QuotientProblem:
    """A problem in the log-ratios of its design variables to one of them.

    Parameters
    ----------
    problem : Problem
        A problem whose objectives are invariant under ``x -> c x`` (``c > 0``), on a box
        of positive values.
    reference : int
        The variable the others are divided by (default the last).
    divisions : sequence of int, optional
        Cells per log-ratio of the first grid (default the problem's own divisions of the
        other variables).

    Attributes
    ----------
    problem : Problem
        The wrapped problem (its designs are what :meth:`to_design` returns).
    quotient : ScaleQuotient
        The map between log-ratios and designs.
    bounds : ndarray, shape (q - 1, 2)
        The box of the log-ratios.
    divisions : tuple of int
        The first grid.
    refine : tuple
        No refinement rounds.
    name, variable_names, objective_names : str, tuple of str
        Names, the variables as ``log(x_j/x_r)``.
    region : dict or None
        The wrapped problem's region of interest.

    Examples
    --------
    The Sect. 4.1 problem in ``(log Q1/R, log Q2/R)``: a design of the quotient has the
    objectives of the weights it maps back to.

    >>> from scmpaper.paper import lqr_foptd
    >>> full = lqr_foptd()
    >>> ratios = QuotientProblem(full)
    >>> ratios.variable_names
    ('log(Q_1/R)', 'log(Q_2/R)')
    >>> y = ratios.quotient.from_design([[2.0, 300.0, 0.012]])
    >>> bool(np.allclose(ratios.evaluate(y), full.evaluate(ratios.to_design(y))))
    True
    """

    def __init__(self, problem: Any, reference: int = -1,
                 divisions: Sequence[int] | None = None) -> None:
        self.problem = problem
        self.quotient = ScaleQuotient(problem.bounds, reference)
        others = self.quotient.others
        names = tuple(getattr(problem, "variable_names", None)
                      or (f"x{j + 1}" for j in range(problem.bounds.shape[0])))
        ref = names[self.quotient.reference]
        self.variable_names = tuple(f"log({names[j]}/{ref})" for j in others)
        self.objective_names = tuple(getattr(problem, "objective_names", ()))
        self.region = getattr(problem, "region", None)
        self.name = f"{getattr(problem, 'name', 'problem')}, in the ratios to {ref}"
        self.bounds = self.quotient.bounds
        default = [problem.divisions[j] for j in others]
        self.divisions = tuple(int(d) for d in as_counts(
            default if divisions is None else divisions, len(others), "divisions"))
        self.refine: tuple = ()

    @property
    def n_var(self) -> int:
        """Number of log-ratios."""
        return self.bounds.shape[0]

    @property
    def n_obj(self) -> int:
        """Number of objectives."""
        return len(self.objective_names)

    def in_domain(self, Y: np.ndarray) -> np.ndarray:
        """Which log-ratios (n,) some design of the original box has.

        Parameters
        ----------
        Y : array_like, shape (n, q - 1)
            Log-ratios.

        Returns
        -------
        ndarray of bool, shape (n,)
        """
        return self.quotient.in_domain(as_designs(Y, self.n_var))

    def to_design(self, Y: np.ndarray) -> np.ndarray:
        """The designs (n, q) of the original box with log-ratios Y.

        Parameters
        ----------
        Y : array_like, shape (n, q - 1)
            Log-ratios.

        Returns
        -------
        ndarray, shape (n, q)
        """
        return self.quotient.to_design(as_designs(Y, self.n_var))

    def evaluate(self, Y: np.ndarray) -> np.ndarray:
        """Objectives (n, k) of log-ratios Y; +inf outside the domain, not evaluated.

        Parameters
        ----------
        Y : array_like, shape (n, q - 1)
            Log-ratios.

        Returns
        -------
        ndarray, shape (n, k)
        """
        return self.quotient.values(self.problem.evaluate, as_designs(Y, self.n_var),
                                    self.n_obj)

    __call__ = evaluate

    def response(self, y: np.ndarray, **kwargs: Any) -> Any:
        """The step response of the design a point of the quotient maps to.

        Parameters
        ----------
        y : array_like, shape (q - 1,)
            Log-ratios.
        **kwargs
            Passed to the problem's ``response``.

        Returns
        -------
        StepResponse
        """
        return self.problem.response(self.to_design(y)[0], **kwargs)

    def search_objectives(self) -> Any:
        """The wrapped problem's tie-free search objectives, on log-ratios (or None).

        Returns
        -------
        object or None
            With ``evaluate``, ``true_objectives`` and ``description``.
        """
        inner = getattr(self.problem, "search_objectives", lambda: None)()
        return None if inner is None else _QuotientSearch(self, inner)


class _QuotientSearch:
    """A problem's search objectives seen through the quotient map."""

    def __init__(self, quotient: QuotientProblem, inner: Any) -> None:
        self.quotient, self.inner = quotient, inner
        self.description = inner.description

    def evaluate(self, Y: np.ndarray) -> np.ndarray:
        return self.quotient.quotient.values(self.inner.evaluate,
                                             as_designs(Y, self.quotient.n_var),
                                             self.quotient.n_obj)

    def true_objectives(self, F: np.ndarray) -> np.ndarray:
        return self.inner.true_objectives(F)


__all__ = ["QuotientProblem"]
