"""The problem contract: what :func:`scmpaper.cellmapping.scm.solve` and the views need.

A :class:`Problem` is a box of design parameters with a default cell grid, a vectorised
``evaluate`` (a batch of designs (n, q) to objectives (n, k), like a pymoo problem) and the
``response`` of one design for the views. Like pymoo's ``Problem``, the public ``evaluate``
checks shapes, cuts the batch into chunks that fit in a memory budget
(:meth:`Problem.evaluation_memory`, a hook too) and hands each chunk to hooks that
subclasses implement:

* :meth:`Problem._evaluate_batch` -- the objectives of a chunk of checked designs, from the
  control half's loop family of the problem (:class:`scmpaper.control.pid_loops.PIDLoops`,
  :class:`scmpaper.control.lqr_delay.LQRDelayLoops`), which owns the kernels and both
  implementations; the problem passes its ``backend`` down;
* :meth:`Problem.closed_loop` -- the batch of closed loops of the designs;
* :meth:`Problem.responses` -- step responses of a batch of designs.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .._backend import check_backend
from .._checks import MAX_COUNT, as_bounds, as_designs, check_resolution, whole_number
from ..cellmapping.grid import as_rounds
from ..cellmapping.memory import EvaluationMemory, as_budget, check_memory, evaluation_budget
from ..control import objectives as obj
from ..control.controllers import ClosedLoop
from .search import TieFree, tie_free


def _designs(X: np.ndarray, q: int) -> np.ndarray:
    """:func:`scmpaper._checks.as_designs`, with a fast path for one finite design.

    numpy's reductions cost microseconds on a handful of numbers; a single design (the
    call of a linked view, a line search, a user's own optimiser) is checked in Python.
    """
    arr = np.asarray(X, dtype=float)
    if arr.size == q and (arr.ndim == 1 or arr.shape == (1, q)):
        if all(math.isfinite(v) for v in arr.ravel().tolist()):
            return arr.reshape(1, q)
    return as_designs(arr, q)

#: Bytes per design that :meth:`Problem.evaluation_memory` allows by default.
DESIGN_BYTES = 16 * 2**10


class StepResponse(NamedTuple):
    """Step response of one design (or a batch): time ``t``, output ``y`` and control ``u``."""

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray


@dataclass
class Problem(ABC):
    """A multi-objective design problem over a box.

    Attributes
    ----------
    name : str
        Short title used in figures.
    variable_names : tuple of str
        Names of the q design variables.
    bounds : ndarray, shape (q, 2)
        ``[[lo, hi], ...]`` of the design box Q.
    divisions : tuple of int
        The default cell grid over the box.
    refine : tuple of tuple of int
        The default refinement rounds (subdivisions per cell and axis, per round).
    objective_names : tuple of str
        Names of the k objectives, from :data:`scmpaper.control.objectives.REGISTRY`.
    backend : {"numpy", "compiled"}
        Implementation of the hot objectives: the numba kernels (default) or the
        vectorised numpy reference (:mod:`scmpaper.control.kernels`). Both give the same
        numbers to rounding; set it on a built problem (``problem.backend = "numpy"``) or
        pass it to the builder.
    region : dict of str to float, optional
        The region of interest of the objectives where methods are compared, as upper bounds
        by objective name (objectives not named are free), e.g. ``{"t_p": 1.0, "e_IAE":
        1.0}``; None: the comparison's default rule
        (:class:`scmpaper.evaluation.normalisation.Region`).
    max_memory : float or None
        Memory budget (bytes) of the working set of one :meth:`evaluate` call, which works
        through a larger batch in chunks; None for
        :func:`scmpaper.cellmapping.memory.evaluation_budget`'s default.
    omega : ndarray
        Frequency grid (rad/s) of the frequency-domain objectives; set by the subclass.
    """

    name: str
    variable_names: tuple[str, ...]
    bounds: np.ndarray
    divisions: tuple[int, ...]
    refine: tuple[tuple[int, ...], ...] = ()
    objective_names: tuple[str, ...] = obj.DEFAULT
    backend: str = "compiled"
    region: dict[str, float] | None = None
    max_memory: float | None = field(default=None, repr=False)
    omega: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.bounds = as_bounds(self.bounds)
        q = self.bounds.shape[0]
        if len(self.variable_names) != q:
            raise ValueError(f"variable_names must have {q} entries to match bounds; "
                             f"got {len(self.variable_names)}")
        if isinstance(self.divisions, str) or len(self.divisions) != q:
            raise ValueError(f"divisions must have {q} entries to match bounds; "
                             f"got {self.divisions!r}")
        self.divisions = tuple(whole_number(d, "divisions") for d in self.divisions)
        self.refine = as_rounds(self.refine, q)
        self.objective_names = obj.check_objectives(self.objective_names,
                                                    name="objective_names")
        self.backend = check_backend(self.backend)
        if self.region is not None:
            unknown = sorted(set(self.region) - set(self.objective_names))
            if unknown:
                raise ValueError(f"region names objectives the problem does not have: "
                                 f"{unknown}; objectives are {list(self.objective_names)}")
            self.region = {n: float(u) for n, u in self.region.items()}
        if self.max_memory is not None:
            self.max_memory = as_budget(self.max_memory)
        check_resolution(self.bounds, self.divisions, self.refine)

    @property
    def n_var(self) -> int:
        """Number of design variables q."""
        return self.bounds.shape[0]

    @property
    def n_obj(self) -> int:
        """Number of objectives k."""
        return len(self.objective_names)

    # -- the public face ---------------------------------------------------------------
    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Objectives of a batch of designs; unstable designs get +inf in every objective.

        A batch of any size is evaluated in chunks whose working set fits in
        :attr:`max_memory` (the rows per chunk come from :meth:`evaluation_memory`, before
        anything is allocated); each design's values do not depend on the chunk it is in,
        so they are those of one call on the whole batch.

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs, one per row (a single design (q,) is accepted).

        Returns
        -------
        ndarray, shape (n, k)
            Columns in the order of ``objective_names``; +inf in every column for a design
            that is unstable or not settled, NaN in every column for a failed evaluation
            (the closed loop could not be built or its eigenvalues not computed).

        Raises
        ------
        MemoryBudgetError
            If the working set of one design alone exceeds :attr:`max_memory`.
        """
        X = _designs(X, self.n_var)
        n = X.shape[0]
        if n <= 1:  # no chunks: one design fits (checked when the problem was built)
            return self._evaluate_batch(X) if n else np.empty((0, self.n_obj))
        rows = self.chunk_rows()
        if rows >= n:
            return self._evaluate_batch(X)
        F = np.empty((n, self.n_obj))
        for lo in range(0, n, rows):  # chunks bound the memory; not a loop over designs
            F[lo:lo + rows] = self._evaluate_batch(X[lo:lo + rows])
        return F

    def evaluation_memory(self) -> EvaluationMemory:
        """The working set of :meth:`evaluate`: fixed bytes and bytes per design of a chunk.

        The hook that sizes the chunks; a problem whose objectives hold more per design
        (long sampled responses, many states) overrides it. This default allows
        :data:`DESIGN_BYTES` per design.

        Returns
        -------
        EvaluationMemory
        """
        return EvaluationMemory(0, DESIGN_BYTES, f"{self.n_obj} objectives")

    def chunk_rows(self) -> int:
        """Most designs :meth:`evaluate` handles at once within :attr:`max_memory`.

        Returns
        -------
        int

        Raises
        ------
        MemoryBudgetError
            If one design alone would not fit.
        """
        need = self.evaluation_memory()
        budget = evaluation_budget(self.max_memory)
        setting = f"{need.dominant}: " if need.dominant else ""  # named as the argument
        check_memory(need.fixed + need.per_design, budget,
                     f"{setting}evaluating one design ({need.what})",
                     f"lower {need.dominant or 'the settings that size it'}, or raise "
                     f"max_memory")
        if budget == float("inf"):  # the check switched off: one chunk
            return MAX_COUNT
        return max(1, int((budget - need.fixed) // need.per_design))

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return self.evaluate(X)

    def search_objectives(self) -> TieFree | None:
        """Tie-free search objectives, for :func:`scmpaper.explore` (None if none apply).

        Returns
        -------
        scmpaper.problems.search.TieFree or None
            The signed overshoot and, for a sampled loop, the peak time between the samples,
            with the map back to these objectives (:func:`scmpaper.problems.search.tie_free`).
        """
        return tie_free(self)

    def poles(self, X: np.ndarray) -> np.ndarray:
        """Closed-loop poles of a batch of designs, shape (n, s).

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs.

        Returns
        -------
        ndarray of complex, shape (n, s)
        """
        return self.closed_loop(as_designs(X, self.n_var)).poles()

    def response(self, x: np.ndarray, *, n_points: int | None = None) -> StepResponse:
        """Step response of design x: output y and control u on ``[0, t_final]``.

        Parameters
        ----------
        x : array_like, shape (q,)
            One design.
        n_points : int, optional
            Points of the time grid (see :meth:`responses`).

        Returns
        -------
        StepResponse
            ``t``, ``y`` and ``u`` of shape (m,).
        """
        t, y, u = self.responses(as_designs(x, self.n_var)[:1], n_points=n_points)
        return StepResponse(t, y[0], u[0])

    # -- the hooks -------------------------------------------------------------------------
    @abstractmethod
    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        """The closed loops of a batch of validated designs X (n, q).

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Designs, already checked (finite, one per row).

        Returns
        -------
        ClosedLoop
            A batch of n closed loops.
        """

    @abstractmethod
    def _evaluate_batch(self, X: np.ndarray) -> np.ndarray:
        """Objectives (n, k) of a batch of checked designs X (n, q), n >= 1.

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Finite designs, one per row.

        Returns
        -------
        ndarray, shape (n, k)
            As :meth:`evaluate`.
        """

    @abstractmethod
    def responses(self, X: np.ndarray, *, n_points: int | None = None) -> StepResponse:
        """Step responses of a batch of designs; ``y`` and ``u`` have shape (n, m).

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs.
        n_points : int, optional
            Points m of the time grid on ``[0, t_final]``; None for the subclass's default.

        Returns
        -------
        StepResponse
            ``t`` (m,), ``y`` and ``u`` of shape (n, m).
        """
