"""The problem builders of the control problems: one plant, or a family of plants.

:func:`pid_problem` builds a :class:`~scmpaper.problems.pid_gains.PIDProblem` (the
controller structure's variable names filled in) for one plant, or, with ``plants=``, the
robust :class:`~scmpaper.problems.family.FamilyProblem` over a family of plants, which
:func:`family_problem` builds member by member. They live here, above both classes, so that
neither module imports the other.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import control
import numpy as np

from .._checks import one_of, positive
from ..control import objectives as obj
from ..control.controllers import STRUCTURES, check_structure
from .family import AGGREGATES, FamilyProblem, PlantFamily, check_member
from .pid_gains import PIDProblem


def pid_problem(plant: control.StateSpace | control.TransferFunction | None = None,
                bounds: np.ndarray | None = None, divisions: tuple[int, ...] | None = None, *,
                controller: str = "pid", objectives: tuple[str, ...] = obj.DEFAULT,
                refine: tuple[tuple[int, ...], ...] = (), t_final: float = 20.0,
                delay: float = 0.0, name: str | None = None, plants: object = None,
                **options: object) -> PIDProblem:
    """A :class:`PIDProblem` with the variable names of its controller structure.

    With ``plants=`` instead of `plant`, the robust problem over a family of plants
    (:func:`family_problem`, which takes ``aggregate`` and
    ``level`` among the `options`).

    Parameters
    ----------
    plant : control.StateSpace or control.TransferFunction
        Strictly proper continuous SISO plant (without its delay).
    bounds : array_like, shape (q, 2)
        Box of the controller's variables (``STRUCTURES[controller][0]``).
    divisions : tuple of int
        Cells per variable of the first grid.
    controller : str
        A key of :data:`scmpaper.control.controllers.STRUCTURES`.
    objectives : tuple of str
        Two or more names of :data:`scmpaper.control.objectives.REGISTRY`.
    refine : sequence of sequence of int
        Default refinement rounds, each with one subdivision per variable.
    t_final : float
        Horizon ``T_ss`` of the step response (s).
    delay : float
        Input delay of the plant (s), see :class:`PIDProblem`.
    name : str, optional
        Title (default from the controller).
    plants : PlantFamily or sequence, optional
        A family of plants (the nominal first) in place of `plant`: the result is a
        :class:`scmpaper.problems.family.FamilyProblem`.
    **options
        Further fields of :class:`PIDProblem` (``filter_N``, ``cta_order``,
        ``cta_scheme``, ``n_samples``, ``frequencies``, ``backend``).

    Returns
    -------
    PIDProblem
        Or a ``FamilyProblem`` with ``plants=``.

    Examples
    --------
    A PI controller for a first order lag, two objectives. With k_p = k_i = 1 the loop is
    1 / s, so e(t) = exp(-t): ISE = 1/2 and the control u = 1 throughout.

    >>> import control
    >>> p = pid_problem(control.tf([1], [1, 1]), [[0.1, 5], [0.1, 5]], (10, 10),
    ...                 controller="pi", objectives=("ISE", "u_max"), t_final=10.0)
    >>> p.variable_names
    ('k_p', 'k_i')
    >>> p.evaluate([[1.0, 1.0]]).round(3)
    array([[0.5, 1. ]])
    """
    if bounds is None or divisions is None:
        raise ValueError("bounds and divisions must be given")
    if plants is not None:
        if plant is not None:
            raise ValueError("give plant or plants, not both")
        return family_problem(plants, bounds, divisions, controller=controller,
                              objectives=objectives, refine=refine, t_final=t_final,
                              delay=delay, name=name, **options)
    check_structure(controller)
    return PIDProblem(
        name=name or f"{controller} controller",
        variable_names=STRUCTURES[controller][0],
        bounds=np.asarray(bounds, dtype=float),
        divisions=tuple(divisions),
        refine=refine,
        objective_names=obj.check_objectives(objectives, name="objectives"),
        plant=plant, t_final=t_final, controller=controller, delay=delay, **options)


def family_problem(plants: PlantFamily | Sequence[Any], bounds: np.ndarray,
                   divisions: tuple[int, ...], *, aggregate: str = "worst",
                   level: float = 0.9, name: str | None = None, delay: float = 0.0,
                   **options: Any) -> FamilyProblem:
    """A :class:`FamilyProblem`: the problem of :func:`pid_problem` over a family of plants.

    Every member is checked (continuous, SISO, strictly proper, valid for the controller)
    before anything is evaluated.

    Parameters
    ----------
    plants : PlantFamily or sequence
        The family (:func:`plant_family`), or plants (each a python-control system or a
        ``(plant, delay)`` pair); the first is the nominal.
    bounds : array_like, shape (q, 2)
        Box of the controller's variables.
    divisions : tuple of int
        Cells per variable of the first grid.
    aggregate : {"worst", "mean", "quantile"}
        How each objective is aggregated over the members.
    level : float
        Fraction of the members of the ``"quantile"`` aggregate.
    name : str, optional
        Title (default from the controller and the family size).
    delay : float
        Input delay of the members given without one (s).
    **options
        Everything else :func:`pid_problem` takes (``controller``, ``objectives``,
        ``refine``, ``t_final``, ``filter_N``, ``backend``, ...), the same for every member.

    Returns
    -------
    FamilyProblem

    Raises
    ------
    ValueError
        Naming the member (``plants[3]: ...``) that is not a continuous strictly proper
        SISO system or does not suit the controller; for an empty family or a bad
        aggregate or level.

    Examples
    --------
    A family of one is the nominal problem:

    >>> import numpy as np
    >>> from scmpaper.control.plants import oscillator
    >>> from scmpaper.paper.printed import SECT42
    >>> p = family_problem([oscillator()], SECT42["bounds"], SECT42["divisions"])
    >>> p.evaluate([40.0, 2.8796, 1.9792]).round(4)
    array([[0.1555, 0.    , 0.274 ]])
    """
    one_of(aggregate, AGGREGATES, "aggregate")
    if isinstance(plants, PlantFamily):
        items = list(zip(plants.plants, plants.delays, strict=True))
        names, values = plants.parameter_names, plants.parameters
    else:
        if isinstance(plants, control.StateSpace | control.TransferFunction) or \
                not isinstance(plants, Sequence):
            raise ValueError("plants must be a sequence of plants (or a PlantFamily); for one "
                             "plant use plant=")
        items = [p if isinstance(p, tuple) else (p, delay) for p in plants]
        names, values = (), np.zeros((len(items), 0))
    if not items:
        raise ValueError("plants must hold at least one plant")
    for i, (p, tau) in enumerate(items):  # every member checked before any evaluation
        check_member(p, f"plants[{i}]")
        positive(tau, f"plants[{i}]: delay", allow_zero=True)
    members = []
    for i, (p, tau) in enumerate(items):
        try:
            members.append(pid_problem(p, bounds, divisions, delay=float(tau), **options))
        except ValueError as exc:
            raise ValueError(f"plants[{i}]: {exc}") from None
    nom = members[0]
    return FamilyProblem(
        name=name or f"{nom.controller} controller, {len(members)} plants ({aggregate})",
        variable_names=nom.variable_names, bounds=nom.bounds, divisions=nom.divisions,
        refine=nom.refine, objective_names=nom.objective_names, backend=nom.backend,
        region=nom.region, max_memory=nom.max_memory, members=tuple(members),
        aggregate=aggregate, level=level, parameter_names=tuple(names),
        parameters=np.asarray(values, dtype=float))


__all__ = ["family_problem", "pid_problem"]
