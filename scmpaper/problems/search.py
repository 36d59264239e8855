"""Tie-free search objectives of a control problem, with the map back to the true ones.

Two of the paper's objectives have plateaus on which designs tie:

* the overshoot ``M_p = max(0, (max y - r) / r)`` is 0 for every response that stays
  below the reference; its **signed** value ``(max y - r) / r`` (:mod:`scmpaper.control.
  overshoot`) says how far below, and clipping it at 0 gives ``M_p`` back;
* the peak time of a **sampled** response is a whole number of samples; the peak placed
  between the samples (:func:`scmpaper.control.peak_time.interpolated_peak_time`) lies
  within half a sample of the sampled one, which rounding gives back exactly.

:func:`tie_free` builds, for a problem with such objectives, a :class:`TieFree` object: its
``evaluate`` gives the surrogates, its ``true_objectives`` the problem's own values from
them without another evaluation. :func:`scmpaper.cellmapping.exploration.explore` searches on
the surrogates where the first grid shows ties, and reports the true objectives.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .._checks import as_designs
from ..control import digital
from ..control.peak_time import interpolated_peak_time, sampled_peak_time


class _Problem(Protocol):
    """What this module needs of a problem (:class:`scmpaper.problems.base.Problem` has it).

    A protocol rather than an import: :meth:`scmpaper.problems.base.Problem.search_objectives`
    calls :func:`tie_free`, so this module may not import the base class back.
    """

    objective_names: tuple[str, ...]

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Objective values (n, k) of designs (n, q)."""


@dataclass
class TieFree:
    """A problem's objectives with their plateaus replaced by tie-free surrogates.

    Attributes
    ----------
    problem : Problem
        The problem whose true objectives are reported.
    search : Problem
        The problem evaluated: `problem` with the signed overshoot where it has ``M_p``.
    signed : tuple of int
        Columns holding the signed overshoot (clipped at 0 by :meth:`true_objectives`).
    peak : int or None
        The column of the sampled peak time replaced by the interpolated one (rounded to the
        sample by :meth:`true_objectives`), or None.
    description : str
        The surrogates in words.
    """

    problem: _Problem
    search: _Problem
    signed: tuple[int, ...]
    peak: int | None
    description: str

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Search values (n, k): the problem's objectives with the surrogates in place.

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs.

        Returns
        -------
        ndarray, shape (n, k)
        """
        X = as_designs(X, self.problem.n_var)
        F = np.array(self.search.evaluate(X), dtype=float)
        if self.peak is not None and F.shape[0]:
            rows = np.flatnonzero(np.all(np.isfinite(F), axis=1))
            if rows.size:
                loops = self.search.closed_loop(X[rows])
                y = digital.step_response(loops.A, loops.B, loops.C, self.search.n_steps)
                t = interpolated_peak_time(y, self.search.dt, digital.PEAK_TOL)
                # a peak the response's own arithmetic puts on another sample keeps t_p
                same = sampled_peak_time(t, self.search.dt) == F[rows, self.peak]
                F[rows[same], self.peak] = t[same]
        return F

    __call__ = evaluate

    def true_objectives(self, F: np.ndarray) -> np.ndarray:
        """The problem's own objectives (n, k) from search values, without an evaluation.

        Parameters
        ----------
        F : array_like, shape (n, k)
            Search values from :meth:`evaluate`.

        Returns
        -------
        ndarray, shape (n, k)
        """
        T = np.array(F, dtype=float)
        for j in self.signed:
            T[:, j] = np.maximum(0.0, T[:, j])
        if self.peak is not None:
            T[:, self.peak] = sampled_peak_time(T[:, self.peak], self.search.dt)
        return T


def tie_free(problem: _Problem) -> TieFree | None:
    """The tie-free search objectives of `problem`, or None if it has no plateau to remove.

    Parameters
    ----------
    problem : Problem
        A problem with an ``overshoot`` convention (``"clipped"`` has a plateau at 0) and,
        for a sampled (digital) loop, the sampled peak time ``t_p``.

    Returns
    -------
    TieFree or None

    Examples
    --------
    >>> from scmpaper.paper import pid_oscillator
    >>> tf = tie_free(pid_oscillator())
    >>> tf.description
    'signed overshoot M_p'
    >>> F = tf.evaluate([[40.0, 2.8796, 1.9792]])   # the paper's Fig. 8 gains
    >>> bool(F[0, 1] < 0), float(tf.true_objectives(F)[0, 1])
    (True, 0.0)
    """
    names = tuple(problem.objective_names)
    signed = tuple(j for j, nm in enumerate(names) if nm == "M_p") \
        if getattr(problem, "overshoot", "signed") == "clipped" else ()
    digital_loop = hasattr(problem, "n_steps") and hasattr(problem, "dt")
    peak = names.index("t_p") if digital_loop and "t_p" in names else None
    if not signed and peak is None:
        return None
    search = dataclasses.replace(problem, overshoot="signed") if signed else problem
    parts = (["signed overshoot M_p"] if signed else []) + \
        (["peak time between the samples"] if peak is not None else [])
    return TieFree(problem, search, signed, peak, " and ".join(parts))


__all__ = ["TieFree", "tie_free"]
