"""Robust design over a plant family: objectives aggregated over plants not exactly known.

A :class:`FamilyProblem` is an ordinary :class:`~scmpaper.problems.base.Problem` (a box, a
grid, ``evaluate(X (n, q)) -> (n, k)``), so ``solve``, ``explore`` and the command line
take it as they take any problem. Each of its objectives aggregates the objective over the
members of a family of plants -- one :class:`~scmpaper.problems.pid_gains.PIDProblem` per
member, same controller, box and options:

* ``"worst"`` (default): the largest value over the members, the worst case;
* ``"mean"``: the average over the members;
* ``"quantile"``: the value that a fraction ``level`` of the members meet (the
  ``inverted_cdf`` quantile): the chance constraint ``P(f <= value) >= level`` over the
  members taken as equally likely.

Stability must hold for every member: a design that destabilises any member (an infinite
objective for that member) is infinite in every aggregated objective, whatever the
aggregate, and so never Pareto optimal. A member whose evaluation fails (NaN) makes the
design's row NaN.

**Vectorised over designs, one batch per plant.** Each member evaluates a chunk of designs
with its own problem's path (:class:`scmpaper.control.pid_loops.PIDLoops`: the compiled
one-pass kernel of every objective family, or the numpy reference), so each member's
objectives are exactly those of its own problem; the loop is over the plants, never over
designs.

:func:`plant_family` builds a family from a builder and ranges of uncertain parameters
(a grid, a uniform random sample or a Latin hypercube), the nominal plant first;
:func:`scmpaper.problems.builders.family_problem` (also ``pid_problem(plants=...)``) builds
the problem.
:meth:`FamilyProblem.evaluate_members` gives every member's objectives and, for each design
and objective, the member that is worst.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import control
import numpy as np
import scipy.stats

from .._checks import as_designs, one_of, positive, whole_number
from ..control.controllers import ClosedLoop
from .base import Problem, StepResponse
from .pid_gains import PIDProblem

__all__ = ["AGGREGATES", "FamilyProblem", "MemberObjectives", "PlantFamily", "plant_family"]

#: The aggregates over the members (see the module docstring).
AGGREGATES = ("worst", "mean", "quantile")
#: How :func:`plant_family` samples the parameter box.
SAMPLINGS = ("grid", "random", "lhs")


@dataclass(frozen=True)
class PlantFamily:
    """Plants with the uncertain parameters they were built from, the nominal one first.

    Attributes
    ----------
    plants : tuple
        Continuous SISO plants (python-control systems); ``plants[0]`` is the nominal.
    parameter_names : tuple of str
        Names of the uncertain parameters.
    parameters : ndarray, shape (m, p)
        Their values, one row per plant.
    delays : ndarray, shape (m,)
        Input delay of each plant (s).
    """

    plants: tuple
    parameter_names: tuple[str, ...] = ()
    parameters: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    delays: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __len__(self) -> int:
        return len(self.plants)


def _axis_points(ranges: Mapping[str, Sequence[float]], n: int | Mapping[str, int]
                 ) -> list[np.ndarray]:
    out = []
    for name, (lo, hi) in ranges.items():
        k = whole_number(n[name] if isinstance(n, Mapping) else n, f"n[{name!r}]")
        out.append(np.linspace(lo, hi, k) if k > 1 else np.array([(lo + hi) / 2]))
    return out


def plant_family(builder: Callable[..., Any], ranges: Mapping[str, Sequence[float]],
                 n: int | Mapping[str, int], *, sampling: str = "grid", seed: int = 0,
                 nominal: Mapping[str, float] | None = None) -> PlantFamily:
    """A family of plants over a box of uncertain parameters, the nominal plant first.

    Parameters
    ----------
    builder : callable
        ``builder(**parameters)`` returns a plant, or ``(plant, delay)`` for a plant with
        an uncertain input delay (e.g. :func:`scmpaper.control.plants.oscillator`).
    ranges : mapping of str to (lo, hi)
        The uncertain parameters and their intervals, ``lo <= hi``.
    n : int or mapping of str to int
        ``"grid"``: points per parameter (``linspace(lo, hi, n)``; one point is the middle);
        ``"random"`` and ``"lhs"``: the number of samples (an int).
    sampling : {"grid", "random", "lhs"}
        A full grid, a uniform random sample, or a Latin hypercube
        (:class:`scipy.stats.qmc.LatinHypercube`).
    seed : int
        Seed of the random samplings.
    nominal : mapping of str to float, optional
        The nominal parameters (default: the middle of each range); the nominal plant is
        member 0, and a sampled point equal to it is not repeated.

    Returns
    -------
    PlantFamily

    Raises
    ------
    ValueError
        For an empty or inverted range, a nominal outside its range or naming an unknown
        parameter, a bad count or sampling, or a builder that returns something other than
        a continuous SISO python-control system (the member is named).

    Examples
    --------
    The oscillator (23) with damping 0.005 to 0.02, three values, the paper's 0.01 as the
    nominal:

    >>> from scmpaper.control.plants import oscillator
    >>> fam = plant_family(oscillator, {"zeta": (0.005, 0.02)}, 3, nominal={"zeta": 0.01})
    >>> fam.parameters[:, 0].tolist()
    [0.01, 0.005, 0.0125, 0.02]
    """
    one_of(sampling, SAMPLINGS, "sampling")
    if not ranges:
        raise ValueError("ranges must name at least one uncertain parameter")
    names = tuple(ranges)
    box = np.array([[float(v) for v in ranges[k]] for k in names])
    if box.shape[1] != 2 or not np.all(np.isfinite(box)) or np.any(box[:, 0] > box[:, 1]):
        raise ValueError(f"ranges must map each parameter to a finite (lo, hi) with lo <= hi; "
                         f"got {dict(ranges)}")
    centre = dict(zip(names, box.mean(axis=1), strict=True))
    unknown = sorted(set(nominal or {}) - set(names))
    if unknown:
        raise ValueError(f"nominal names unknown parameter(s) {unknown}; the parameters are "
                         f"{list(names)}")
    centre.update(nominal or {})
    nom = np.array([float(centre[k]) for k in names])
    if np.any(nom < box[:, 0]) or np.any(nom > box[:, 1]):
        raise ValueError(f"nominal {dict(zip(names, nom.tolist(), strict=True))} lies outside "
                         f"the ranges {dict(ranges)}")
    if sampling == "grid":
        points = np.array(list(itertools.product(*_axis_points(ranges, n))))
    else:
        count = whole_number(n, "n")
        rng = np.random.default_rng(seed)
        unit = (rng.random((count, len(names))) if sampling == "random" else
                scipy.stats.qmc.LatinHypercube(d=len(names), seed=rng).random(count))
        points = box[:, 0] + unit * (box[:, 1] - box[:, 0])
    points = points[~np.all(points == nom, axis=1)]
    values = np.vstack([nom, points])
    plants, delays = [], []
    for i, row in enumerate(values):
        built = builder(**dict(zip(names, row.tolist(), strict=True)))
        plant, tau = built if isinstance(built, tuple) else (built, 0.0)
        check_member(plant, f"member {i} ({_describe(names, row)})")
        plants.append(plant)
        delays.append(positive(tau, f"member {i}: delay", allow_zero=True))
    return PlantFamily(tuple(plants), names, values, np.array(delays))


def _describe(names: Sequence[str], row: np.ndarray) -> str:
    return ", ".join(f"{k}={v:.4g}" for k, v in zip(names, row, strict=True))


def check_member(plant: Any, where: str) -> None:
    """Refuse a member that is not a continuous, strictly proper SISO python-control system.

    Parameters
    ----------
    plant : object
        The member.
    where : str
        How the member is named in the error, e.g. ``"plants[3]"``.

    Raises
    ------
    ValueError
        ``"<where>: ..."`` saying what is wrong.
    """
    if not isinstance(plant, control.StateSpace | control.TransferFunction):
        raise ValueError(f"{where}: must be a python-control StateSpace or TransferFunction; "
                         f"got {type(plant).__name__}")
    if plant.ninputs != 1 or plant.noutputs != 1:
        raise ValueError(f"{where}: must be SISO; got {plant.ninputs} inputs and "
                         f"{plant.noutputs} outputs")
    if plant.dt not in (0, None):
        raise ValueError(f"{where}: must be continuous-time; got dt={plant.dt!r}")
    if isinstance(plant, control.TransferFunction):
        num = np.trim_zeros(np.atleast_1d(plant.num[0][0]), "f")
        den = np.trim_zeros(np.atleast_1d(plant.den[0][0]), "f")
        if num.size >= den.size:
            raise ValueError(f"{where}: must be strictly proper (degree of den > degree of "
                             f"num); got degrees {num.size - 1} and {den.size - 1}")
    elif np.any(np.asarray(plant.D) != 0):
        raise ValueError(f"{where}: must be strictly proper (D = 0); got D = "
                         f"{np.asarray(plant.D).tolist()}")


class MemberObjectives(NamedTuple):
    """Every member's objectives for a batch of designs, their aggregate and the worst.

    Attributes
    ----------
    F : ndarray, shape (n, m, k)
        Objectives of design i on member j (as minimised; infinite for a member the design
        destabilises).
    aggregate : ndarray, shape (n, k)
        What :meth:`FamilyProblem.evaluate` returns.
    worst : ndarray of int, shape (n, k)
        For each design and objective, the member with the largest value (the first one
        when several tie; an infinite one when the design destabilises a member).
    """

    F: np.ndarray
    aggregate: np.ndarray
    worst: np.ndarray


@dataclass
class FamilyProblem(Problem):
    """A PID-type design over a family of plants, each objective aggregated over members.

    Build it with :func:`~scmpaper.problems.builders.family_problem` or
    ``pid_problem(plants=...)``. The views and the
    command line read a problem's controller, horizon and responses: those are the
    nominal member's (member 0).

    Attributes
    ----------
    name, variable_names, bounds, divisions, refine, objective_names, backend, region
        See :class:`Problem` (the nominal member's).
    max_memory : float or None
        The members' memory budget (the nominal's): :meth:`evaluate_members` works through
        a batch in chunks of designs whose stacked loops, every member's together, stay
        within it.
    members : tuple of PIDProblem
        One problem per plant, the nominal first, all with the same box and options.
    aggregate : {"worst", "mean", "quantile"}
        How each objective is aggregated over the members.
    level : float
        The fraction of members of the ``"quantile"`` aggregate, in (0, 1].
    parameter_names : tuple of str
        Names of the uncertain parameters (empty for a list of plants).
    parameters : ndarray, shape (m, p)
        Their values per member.
    """

    members: tuple[PIDProblem, ...] = ()
    aggregate: str = "worst"
    level: float = 0.9
    parameter_names: tuple[str, ...] = ()
    parameters: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.members:
            raise ValueError("members must hold at least one plant's problem")
        one_of(self.aggregate, AGGREGATES, "aggregate")
        self.level = float(self.level)
        if not 0 < self.level <= 1:
            raise ValueError(f"level must be in (0, 1] (a fraction of the members); got "
                             f"{self.level!r}")
        self.omega = self.members[0].omega  # each member's margins use its own grid
        for m in self.members:
            m.backend = self.backend
        self._groups = _groups(self.members)

    # -- what the views and the command line read: the nominal member's ---------------
    @property
    def nominal(self) -> PIDProblem:
        """The nominal member's problem (member 0)."""
        return self.members[0]

    @property
    def n_members(self) -> int:
        """Number of plants in the family."""
        return len(self.members)

    def __getattr__(self, name: str) -> Any:
        # controller, t_final, overshoot, plant, delay, filter_N, n_samples, ...: the
        # nominal's (only reached for attributes the family does not have itself)
        if name.startswith("_") or name == "members":
            raise AttributeError(name)
        return getattr(self.members[0], name)

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        """The nominal member's closed loops (the family's objectives need all members).

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Designs.

        Returns
        -------
        ClosedLoop
        """
        return self.nominal.closed_loop(X)

    def responses(self, X: np.ndarray, *, n_points: int | None = None) -> StepResponse:
        """Step responses of the nominal member (see :meth:`member_responses` for all).

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs.
        n_points : int, optional
            Points of the time grid.

        Returns
        -------
        StepResponse
        """
        return self.nominal.responses(X, n_points=n_points)

    def member_responses(self, x: np.ndarray, *, n_points: int | None = None
                         ) -> StepResponse:
        """Step responses of one design on every member.

        Parameters
        ----------
        x : array_like, shape (q,)
            One design.
        n_points : int, optional
            Points of the time grid.

        Returns
        -------
        StepResponse
            ``t`` (p,), ``y`` and ``u`` of shape (m, p), one row per member.
        """
        x = as_designs(x, self.n_var)[:1]
        rs = [m.responses(x, n_points=n_points) for m in self.members]
        return StepResponse(rs[0].t, np.vstack([r.y for r in rs]), np.vstack([r.u for r in rs]))

    # -- the objectives ----------------------------------------------------------------
    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Aggregated objectives of a batch of designs over the family.

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs.

        Returns
        -------
        ndarray, shape (n, k)
            +inf in every column for a design that destabilises any member (or leaves one
            unsettled); NaN in every column when a member's evaluation failed.
        """
        return self.evaluate_members(X).aggregate

    def evaluate_members(self, X: np.ndarray) -> MemberObjectives:
        """Every member's objectives, their aggregate and the worst member per objective.

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs.

        Returns
        -------
        MemberObjectives
        """
        X = as_designs(X, self.n_var)
        n, k, m = X.shape[0], self.n_obj, self.n_members
        F = np.full((n, m, k), np.nan)
        # a stacked batch holds every member's loops of its designs: chunks of designs
        # sized so that the members together stay within one member's memory budget
        rows = max(1, min(p.chunk_rows() for p in self.members) // m) if n else 1
        for lo in range(0, n, rows):  # chunks bound the memory; not a loop over designs
            chunk = slice(lo, lo + rows)
            for group in self._groups:  # members of one loop size: one stacked batch
                F[chunk, group, :] = self._stacked(group, X[chunk])
        return MemberObjectives(F, self._aggregate(F), _worst(F))

    def _aggregate(self, F: np.ndarray) -> np.ndarray:
        if self.aggregate == "worst":
            out = F.max(axis=1)
        elif self.aggregate == "mean":
            out = F.mean(axis=1)
        else:
            finite = np.where(np.isfinite(F), F, 0.0)
            out = np.quantile(finite, self.level, axis=1, method="inverted_cdf")
        infeasible = np.any(np.isinf(F), axis=(1, 2))  # any member unstable: every column
        failed = np.any(np.isnan(F), axis=(1, 2))
        out[infeasible] = np.inf
        out[failed] = np.nan
        return out

    def _stacked(self, group: list[int], X: np.ndarray) -> np.ndarray:
        """Objectives (n, len(group), k) of the designs X on the members of `group`.

        Each member's own problem evaluates the chunk (a loop over plants, each a batch of
        designs): its values are those of :meth:`PIDProblem.evaluate` on that member.
        """
        return np.stack([self.members[j]._evaluate_batch(X) for j in group], axis=1)

    # -- the hook of Problem ---------------------------------------------------------------
    def _evaluate_batch(self, X: np.ndarray) -> np.ndarray:
        return self.evaluate_members(X).aggregate


def _worst(F: np.ndarray) -> np.ndarray:
    """Per design and objective the member with the largest value (NaN first, then inf)."""
    key = np.where(np.isnan(F), np.inf, F)
    return np.argmax(key, axis=1)


def _groups(members: Sequence[PIDProblem]) -> list[list[int]]:
    """Member indices grouped by the state size of their closed loops."""
    size: dict[int, list[int]] = {}
    for j, m in enumerate(members):
        size.setdefault(m.closed_loop(np.zeros((0, m.n_var))).A.shape[1], []).append(j)
    return list(size.values())
