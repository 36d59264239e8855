"""Beyond three gains: the same plant with 3, 4, 5 or 6 controller parameters.

The paper's law (24), ``u = kp e + ki int e - kd y'``, is the limit ``T_f -> 0``, ``b = 1``,
``c = 0`` of the two-degree-of-freedom filtered PID

    u = kp (b r - y) + ki int (r - y) + kd s / (1 + T_f s) (c r - y),

so one plant gives a ladder of problems with q = 3 to 6 design variables
(:data:`LADDER`): the derivative filter's time constant ``T_f``, then the set-point weight
``b`` of the proportional term, then ``c`` of the derivative term, each added to the box of
the one before. The set-point weights do not move the poles; they shape the response to the
reference (``b < 1`` softens the proportional kick, ``c > 0`` adds a derivative one).

:func:`ladder_box` gives a rung's structure, box and grid for any plant's gains;
:func:`dc_motor_gains` is the ladder on the DC motor speed loop of notebook 05
(``examples/dc_motor.toml``) with that notebook's four objectives, and
:func:`scmpaper.paper.instances.oscillator_gains` the ladder on the lightly damped
oscillator of Sect. 4.2 with the paper's objectives.
"""

from __future__ import annotations

from collections.abc import Sequence

import control
import numpy as np

from .._checks import whole_number
from ..cellmapping.grid import as_counts
from ..control.controllers import STRUCTURES
from .builders import pid_problem
from .pid_gains import PIDProblem

#: Controller structure for each number of design variables: the paper's law (24), then
#: the filter time constant, then the set-point weights.
LADDER = {3: "pid", 4: "pidf_t", 5: "pidf_tb", 6: "pidf_tbc"}

#: Box and first-grid divisions of the variables beyond the three gains.
EXTRA = {"T_f": ((0.002, 0.05), 6), "b": ((0.0, 1.0), 6), "c": ((0.0, 1.0), 4)}


def ladder_box(q: int, gain_bounds: Sequence[Sequence[float]], gain_divisions: Sequence[int],
               divisions: Sequence[int] | None = None, extra: dict | None = None
               ) -> tuple[str, np.ndarray, tuple[int, ...]]:
    """The controller structure, box and first grid of the ladder's rung with `q` variables.

    Parameters
    ----------
    q : {3, 4, 5, 6}
        Design variables (:data:`LADDER`).
    gain_bounds : sequence of 3 (low, high)
        Box of the gains ``k_p, k_i, k_d``.
    gain_divisions : sequence of 3 int
        Cells of the gains' axes when `divisions` is not given.
    divisions : sequence of int, optional
        Cells per variable of the first grid (default `gain_divisions` and :data:`EXTRA`).
    extra : dict, optional
        Entries of :data:`EXTRA` to replace (``{"T_f": ((low, high), cells)}``).

    Returns
    -------
    structure : str
        The key of :data:`scmpaper.control.controllers.STRUCTURES`.
    bounds : ndarray, shape (q, 2)
    divisions : tuple of int

    Examples
    --------
    >>> ladder_box(4, ((10, 50), (1, 30), (1, 2)), (30, 18, 8))[0::2]
    ('pidf_t', (30, 18, 8, 6))
    """
    extra_box = {**EXTRA, **(extra or {})}
    q = whole_number(q, "q")
    if q not in LADDER:
        raise ValueError(f"q must be one of {sorted(LADDER)} (the number of design variables); "
                         f"got {q}")
    structure = LADDER[q]
    names = STRUCTURES[structure][0][3:]
    bounds = np.array([*gain_bounds, *(extra_box[v][0] for v in names)], dtype=float)
    if divisions is None:
        divisions = (*gain_divisions, *(extra_box[v][1] for v in names))
    if len(tuple(gain_divisions)) != 3:
        raise ValueError(f"gain_divisions must have 3 entries (k_p, k_i, k_d); got "
                         f"{len(tuple(gain_divisions))}")
    if np.ndim(divisions) == 1 and len(divisions) != q:
        raise ValueError(f"divisions must have {q} entries (one per variable "
                         f"{list(STRUCTURES[structure][0])}); got {len(divisions)}")
    # whole numbers >= 1, not truncated: 30.7 cells is a mistake, not 30
    return structure, bounds, tuple(int(d) for d in as_counts(divisions, q, "divisions"))


#: DC motor speed (CTMS): J = 0.01, b = 0.1, K = 0.01, R = 1, L = 0.5 (notebook 05).
DC_MOTOR = ((0.01,), (0.005, 0.06, 0.1001))


def dc_motor_gains(q: int = 5, *, divisions: Sequence[int] | None = None,
                   gain_divisions: Sequence[int] = (10, 10, 8),
                   refine: Sequence[Sequence[int]] = (),
                   objectives: tuple[str, ...] = ("ITAE", "M_p", "u_max", "phase_margin")
                   ) -> PIDProblem:
    """The DC motor speed loop of notebook 05 under a controller with `q` design variables.

    Parameters
    ----------
    q : {3, 4, 5, 6}
        Design variables, as for :func:`oscillator_gains`.
    divisions : sequence of int, optional
        Cells per variable of the first grid; default `gain_divisions` for the gains and
        :data:`EXTRA` for the others.
    gain_divisions : sequence of 3 int
        Cells of the gains' axes when `divisions` is not given; notebook 05's 10 x 10 x 8.
    refine : sequence of sequence of int
        Refinement rounds (default none).
    objectives : tuple of str
        Objective names; notebook 05's ``(ITAE, M_p, u_max, phase_margin)`` by default.

    Returns
    -------
    PIDProblem
        Plant ``0.01 / (0.005 s^2 + 0.06 s + 0.1001)`` (:data:`DC_MOTOR`), gains in
        ``[1, 200] x [1, 300] x [0.1, 10]``, ``T_f`` in ``[0.005, 0.05]`` (a faster filter
        would need more samples of the 3 s horizon for ITAE and u_max), horizon 3 s with
        2401 samples.

    Examples
    --------
    >>> dc_motor_gains(4).variable_names
    ('k_p', 'k_i', 'k_d', 'T_f')
    """
    structure, bounds, divisions = ladder_box(q, ((1.0, 200.0), (1.0, 300.0), (0.1, 10.0)),
                                               gain_divisions, divisions,
                                               {"T_f": ((0.005, 0.05), 6)})
    return pid_problem(control.tf(*DC_MOTOR), bounds, divisions, controller=structure,
                       objectives=objectives, refine=tuple(refine), t_final=3.0,
                       n_samples=2401, name=f"{q} parameters ({structure}), DC motor speed")


__all__ = ["DC_MOTOR", "EXTRA", "LADDER", "dc_motor_gains", "ladder_box"]
