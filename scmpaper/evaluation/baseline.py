"""Evolutionary baseline: pymoo's multi-objective algorithms on any scmpaper problem.

The paper compares the simple cell mapping (SCM) method with nothing; the usual reference for
a three-objective design problem is an evolutionary algorithm such as NSGA-II [1]_. This module
runs pymoo's [2]_ algorithms on the same vectorised ``evaluate(X (n, q)) -> (n, k)`` that
:func:`scmpaper.cellmapping.scm.solve` takes, with the **same number of objective
evaluations** as an SCM run used (``SCMResult.n_evaluations``), so quality can be compared
at equal cost.

* :class:`PymooProblem` wraps a problem for pymoo. Evaluation is batched (pymoo's
  ``elementwise`` mode is off): ``_evaluate`` hands the whole population to
  ``problem.evaluate`` in one call. Designs with a non-finite objective (an unstable loop,
  NaN) cannot enter pymoo's survival as they are (``inf - inf`` in the crowding distance is
  NaN), so every non-finite objective is replaced by a finite ``penalty`` and, for the
  algorithms that support constraints, the design is also marked infeasible through one
  inequality constraint ``G = 1`` (``G = 0`` for a finite design). pymoo's survival then ranks
  every finite design before every penalised one, and the penalty never enters the
  normalisation of NSGA-III or the crowding distance of the feasible fronts. MOEA/D in pymoo
  supports no constraints; there the penalty alone ranks the design last.
* :func:`run_moea` runs one algorithm with an exact evaluation budget and an explicit seed and
  records the quality history against evaluations.

References
----------
.. [1] K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective genetic
   algorithm: NSGA-II", IEEE TEVC 6 (2002) 182-197.
.. [2] J. Blank, K. Deb, "pymoo: Multi-objective optimization in Python", IEEE Access 8 (2020)
   89497-89509.
.. [3] K. Deb, H. Jain, "An evolutionary many-objective optimization algorithm using
   reference-point-based nondominated sorting approach, part I", IEEE TEVC 18 (2014) 577-601
   (NSGA-III).
.. [4] N. Beume, B. Naujoks, M. Emmerich, "SMS-EMOA: multiobjective selection based on
   dominated hypervolume", EJOR 181 (2007) 1653-1669.
.. [5] Q. Zhang, H. Li, "MOEA/D: a multiobjective evolutionary algorithm based on
   decomposition", IEEE TEVC 11 (2007) 712-731.
"""

from __future__ import annotations

from collections.abc import Callable
from math import comb
from typing import Any, Protocol

import numpy as np
from pymoo.core.problem import Problem as _PymooBase

from .._checks import as_bounds, one_of, positive, whole_number
from ..cellmapping.pareto import nondominated

__all__ = ["ALGORITHMS", "History", "PymooProblem", "make_algorithm", "run_moea", "run_moea_built"]

ALGORITHMS = ("nsga2", "nsga3", "smsemoa", "moead")

#: Default objective value given to a design whose objectives are not finite.
PENALTY = 1e10

#: A history: (evaluations so far, non-dominated objective vectors so far) per checkpoint.
History = list[tuple[int, np.ndarray]]


class _Evaluable(Protocol):
    bounds: np.ndarray

    def evaluate(self, X: np.ndarray) -> np.ndarray: ...


class PymooProblem(_PymooBase):
    """A pymoo ``Problem`` around an scmpaper problem, evaluated a population at a time.

    Parameters
    ----------
    problem : object with ``bounds`` (q, 2) and ``evaluate(X (n, q)) -> (n, k)``
        A :class:`scmpaper.problems.Problem`, a :mod:`scmpaper.evaluation.testproblems`
        problem or any object of that shape. ``n_obj`` is read from the problem or, failing
        that, from one probe evaluation at the centre of the box (counted in :attr:`n_evaluations`).
    penalty : float
        Finite value that replaces every non-finite objective (see the module docstring).
    constraint : bool
        Also mark non-finite designs infeasible through one inequality constraint
        (``G = 1``, feasible ``G = 0``). Off for algorithms without constraint handling.

    Attributes
    ----------
    n_evaluations : int
        Rows passed to ``problem.evaluate`` so far.
    n_penalised : int
        Of those, rows with a non-finite objective.
    """

    def __init__(self, problem: _Evaluable, *, penalty: float = PENALTY,
                 constraint: bool = True) -> None:
        bounds = as_bounds(problem.bounds, "problem.bounds")
        if not callable(getattr(problem, "evaluate", None)):
            raise ValueError("problem must have a method evaluate(X) -> F")
        self.penalty = positive(penalty, "penalty")
        self.source = problem
        self.constraint = bool(constraint)
        self.n_evaluations = 0
        self.n_penalised = 0
        self.last: tuple[np.ndarray, np.ndarray] | None = None
        n_obj = getattr(problem, "n_obj", None)
        if n_obj is None:
            n_obj = self._objectives(bounds.mean(axis=1, keepdims=True).T).shape[1]
        super().__init__(n_var=bounds.shape[0], n_obj=int(n_obj),
                         n_ieq_constr=1 if self.constraint else 0,
                         xl=bounds[:, 0], xu=bounds[:, 1], elementwise=False)

    def _objectives(self, X: np.ndarray) -> np.ndarray:
        """Raw objectives of a batch, counted; non-finite values are left in place."""
        F = np.asarray(self.source.evaluate(X), dtype=float)
        if F.ndim != 2 or F.shape[0] != X.shape[0]:
            raise ValueError(f"problem.evaluate must return shape ({X.shape[0]}, k); "
                             f"got shape {F.shape}")
        self.n_evaluations += X.shape[0]
        return F

    def penalise(self, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Replace non-finite objectives by the penalty; also return the infeasible-row mask.

        Parameters
        ----------
        F : ndarray, shape (n, k)
            Raw objective values.

        Returns
        -------
        F : ndarray, shape (n, k)
            `F` with every non-finite value replaced by :attr:`penalty`.
        bad : ndarray of bool, shape (n,)
            Rows that held a non-finite value.
        """
        bad = ~np.all(np.isfinite(F), axis=1)
        return np.where(np.isfinite(F), F, self.penalty), bad

    def _evaluate(self, X: np.ndarray, out: dict[str, Any], *args: Any, **kwargs: Any) -> None:
        X = np.atleast_2d(X)
        raw = self._objectives(X)
        self.last = (X, raw)  # run_moea keeps the unpenalised values for its archive
        F, bad = self.penalise(raw)
        self.n_penalised += int(bad.sum())
        out["F"] = F
        if self.constraint:
            out["G"] = bad.astype(float)[:, None]


def _n_partitions(n_obj: int, n_points: int) -> int:
    """Largest Das-Dennis partition count with at most `n_points` directions (at least 1)."""
    p = 1
    while comb(p + 1 + n_obj - 1, n_obj - 1) <= n_points:
        p += 1
    return p


def make_algorithm(name: str, n_obj: int, pop_size: int) -> Any:
    """A pymoo algorithm object with its default operators (SBX crossover, polynomial mutation).

    Parameters
    ----------
    name : {"nsga2", "nsga3", "smsemoa", "moead"}
        NSGA-II [1]_, NSGA-III [3]_, SMS-EMOA [4]_ or MOEA/D [5]_ (pymoo's batched
        ``ParallelMOEAD``, which breeds a whole population per generation).
    n_obj : int
        Number of objectives (for the reference directions of NSGA-III and MOEA/D).
    pop_size : int
        Population size. NSGA-III and MOEA/D use the largest Das-Dennis set of at most
        `pop_size` reference directions; MOEA/D's population is that set's size.
    """
    one_of(name, ALGORITHMS, "algorithm")
    pop_size = whole_number(pop_size, "pop_size", minimum=4)
    if name == "nsga2":
        from pymoo.algorithms.moo.nsga2 import NSGA2
        return NSGA2(pop_size=pop_size)
    if name == "smsemoa":
        from pymoo.algorithms.moo.sms import SMSEMOA
        return SMSEMOA(pop_size=pop_size)
    from pymoo.util.ref_dirs import get_reference_directions
    ref_dirs = get_reference_directions("das-dennis", n_obj,
                                        n_partitions=_n_partitions(n_obj, pop_size))
    if name == "nsga3":
        from pymoo.algorithms.moo.nsga3 import NSGA3
        return NSGA3(ref_dirs=ref_dirs, pop_size=pop_size)
    from pymoo.algorithms.moo.moead import ParallelMOEAD
    return ParallelMOEAD(ref_dirs=ref_dirs, n_neighbors=min(20, len(ref_dirs)))


def _checkpoints(first: int, budget: int, n_history: int) -> np.ndarray:
    """Evaluation counts, roughly log-spaced from `first` to `budget`, at which to record."""
    if n_history <= 1 or budget <= first:
        return np.array([budget])
    pts = np.geomspace(first, budget, n_history)
    return np.unique(np.round(pts).astype(np.int64))


def run_moea(problem: _Evaluable, algorithm: str = "nsga2", n_evaluations: int = 10_000,
             seed: int = 0, *, pop_size: int = 100, archive: bool = True,
             n_history: int = 20, penalty: float = PENALTY, constraint: bool = True
             ) -> tuple[np.ndarray, np.ndarray, History]:
    """Run a pymoo algorithm on `problem` with exactly `n_evaluations` objective evaluations.

    Parameters
    ----------
    problem : object with ``bounds`` and a vectorised ``evaluate``
        See :class:`PymooProblem`.
    algorithm : {"nsga2", "nsga3", "smsemoa", "moead"}
        See :func:`make_algorithm`.
    n_evaluations : int
        The budget, at least one population; pass ``SCMResult.n_evaluations`` for a comparison
        at equal cost. The last generation's offspring are cut to what is left of the budget,
        so exactly this many designs are evaluated.
    seed : int
        Seed of pymoo's random generator (required: runs are reproducible).
    pop_size : int
        Population size (see :func:`make_algorithm` for NSGA-III and MOEA/D).
    archive : bool
        Return (and record) the non-dominated designs among *all* evaluated ones, an external
        archive that costs no extra evaluations; if False, those of the current population,
        which is what pymoo's ``Result.opt`` holds.
    n_history : int
        Number of checkpoints, log-spaced in evaluations from the first population to the
        budget, at which the non-dominated objective vectors are recorded.
    penalty : float
        Value of non-finite objectives inside pymoo, see :class:`PymooProblem`.
    constraint : bool
        Also mark non-finite designs infeasible through a constraint, see
        :class:`PymooProblem`; always off for ``"moead"``, which handles no constraints.

    Returns
    -------
    X : ndarray, shape (m, q)
        Non-dominated designs found (with finite objectives).
    F : ndarray, shape (m, k)
        Their objective values (the problem's own, not penalised).
    history : list of (int, ndarray (m_j, k))
        ``(evaluations so far, non-dominated objective vectors so far)`` at each checkpoint,
        the last one at ``n_evaluations``.

    Raises
    ------
    ValueError
        For an unknown `algorithm`, a `seed` that is not a whole number, or a budget smaller
        than one population, before any evaluation.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a whole number >= 0; got {seed!r}")
    n_history = whole_number(n_history, "n_history")
    budget = whole_number(n_evaluations, "n_evaluations")
    wrapper = PymooProblem(problem, penalty=penalty, constraint=constraint and algorithm != "moead")
    algo = make_algorithm(algorithm, wrapper.n_obj, pop_size)
    first = len(algo.ref_dirs) if algorithm == "moead" else algo.pop_size
    if budget < first:
        raise ValueError(f"n_evaluations must be at least one population ({first}); "
                         f"got {budget}")
    algo.setup(wrapper, termination=("n_eval", budget), seed=int(seed), verbose=False)

    q = wrapper.n_var
    X_all = np.empty((budget, q))
    F_all = np.empty((budget, wrapper.n_obj))
    start = wrapper.n_evaluations  # a probe for n_obj is not part of the run
    done = 0
    checkpoints = _checkpoints(first, budget, n_history)
    next_cp = 0
    front_F = np.empty((0, wrapper.n_obj))
    front_X = np.empty((0, q))
    recorded = 0  # rows of X_all already merged into the archive front
    history: History = []
    while done < budget:
        off = algo.ask()
        if off is None or len(off) == 0:
            raise RuntimeError(f"{algorithm} produced no offspring after {done} evaluations")
        if len(off) > budget - done:
            off = off[: budget - done]
            if algorithm == "moead":  # ParallelMOEAD pairs each offspring with a subproblem
                algo.indices = algo.indices[: len(off)]
        algo.evaluator.eval(wrapper, off)
        algo.tell(infills=off)
        X, F = wrapper.last
        if X.shape[0] != len(off):  # pragma: no cover - pymoo evaluated a partial batch
            raise RuntimeError(f"pymoo evaluated {X.shape[0]} of {len(off)} offspring")
        X_all[done:done + len(off)], F_all[done:done + len(off)] = X, F
        done += len(off)
        if next_cp < checkpoints.size and done >= checkpoints[next_cp]:
            # One record per generation, however many checkpoints it passed.
            next_cp = int(np.searchsorted(checkpoints, done, side="right"))
            if archive:
                cand_X = np.concatenate([front_X, X_all[recorded:done]])
                cand_F = np.concatenate([front_F, F_all[recorded:done]])
                keep = nondominated(cand_F)
                front_X, front_F, recorded = cand_X[keep], cand_F[keep], done
                history.append((done, front_F.copy()))
            else:
                history.append((done, _population_front(algo, wrapper)[1]))
    if wrapper.n_evaluations - start != budget:  # pragma: no cover - guards the loop above
        raise RuntimeError(f"evaluated {wrapper.n_evaluations - start} designs, not {budget}")
    if archive:
        return front_X, front_F, history
    X, F = _population_front(algo, wrapper)
    return X, F, history


def _population_front(algo: Any, wrapper: PymooProblem) -> tuple[np.ndarray, np.ndarray]:
    """Non-dominated finite designs of the current population, with their raw objectives."""
    X = algo.pop.get("X")
    F = algo.pop.get("F")
    # Penalised rows (the penalty replaced a non-finite value exactly) are not part of a front.
    F = np.where(np.any(F == wrapper.penalty, axis=1, keepdims=True), np.inf, F)
    keep = nondominated(F)
    return X[keep], F[keep]


def run_moea_built(build: Callable[[], _Evaluable], *args: Any, **kwargs: Any
                   ) -> tuple[np.ndarray, np.ndarray, History]:
    """:func:`run_moea` on ``build()``: for worker processes, where the problem must not pickle.

    A :class:`scmpaper.problems.PIDProblem` holds a python-control system, which does not
    pickle; a module-level builder such as :func:`scmpaper.paper.pid_oscillator` does, so
    ``executor.submit(run_moea_built, pid_oscillator, "nsga2", budget, seed)`` works with a
    ``ProcessPoolExecutor``.

    Parameters
    ----------
    build : callable
        ``build()`` returns the problem; it must pickle (a module-level function).
    *args, **kwargs
        Passed on to :func:`run_moea` after the problem.

    Returns
    -------
    X, F, history
        As returned by :func:`run_moea`.
    """
    return run_moea(build(), *args, **kwargs)
