"""The paper's problems, built from the numbers it prints by the general builders.

* :func:`lqr_foptd` -- Sect. 4.1: the LQR weights of a first order plant with delay
  (:class:`scmpaper.problems.lqr_weights.LQRDelayProblem`);
* :func:`pid_oscillator` -- Sect. 4.2: the PID gains of a lightly damped oscillator
  (:func:`scmpaper.problems.builders.pid_problem`);
* :func:`oscillator_gains` -- the same oscillator with 3 to 6 controller parameters, the
  ladder of notebook 06 (:func:`scmpaper.problems.more_gains.ladder_box`);
* :data:`SECT42_REGION` -- where methods are compared on the Sect. 4.2 objectives.

The plants, boxes and grids come from :mod:`.printed`; the general builders live in
:mod:`scmpaper.problems`, which knows nothing of the paper. The package face offers these
instances as ``scmpaper.lqr_foptd`` and so on.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._checks import one_of
from ..control import objectives as obj
from ..control.plants import foptd, oscillator
from ..problems.builders import pid_problem
from ..problems.lqr_weights import LQRDelayProblem
from ..problems.more_gains import ladder_box
from ..problems.pid_gains import PIDProblem
from ..problems.quotient import QuotientProblem
from .printed import SECT41, SECT42

#: Where methods are compared on the Sect. 4.2 objectives: responses that peak within 1 s
#: with an IAE below 1 s. The paper's front lies inside (t_p <= 0.31 s, e_IAE <= 0.41 s on
#: its final grid); cut off are slow responses that creep up to the horizon (t_p = T_ss),
#: Pareto optimal only through their M_p = 0, one of which would set the scale of t_p.
SECT42_REGION = {"t_p": 1.0, "e_IAE": 1.0}


def sect42_region(objectives: tuple[str, ...]) -> dict[str, float] | None:
    """:data:`SECT42_REGION` for the objectives a problem has (None if it has neither).

    Parameters
    ----------
    objectives : tuple of str
        The problem's objective names.

    Returns
    -------
    dict or None
    """
    return {n: u for n, u in SECT42_REGION.items() if n in objectives} or None


def lqr_foptd(K: float = SECT41["K"], T: float = SECT41["T"], tau: float = SECT41["tau"],
              dt: float = SECT41["dt"], t_final: float = 5.0, *,
              objectives: tuple[str, ...] = obj.DEFAULT,
              overshoot: str = "clipped", backend: str = "compiled",
              parametrisation: str = "weights") -> LQRDelayProblem | QuotientProblem:
    """The LQR-weight MOP of Sect. 4.1: FOPTD plant (17)-(18), box (22), grid 20 x 30 x 10.

    Parameters
    ----------
    K, T, tau : float
        Gain, time constant (s) and input delay (s) of the plant (17); the paper's
        1, 1 and 0.5 by default.
    dt : float
        Sample time (s); the paper's 0.05 by default, so the delay is N = 10 samples.
    t_final : float
        Horizon of the sampled step response (s). The paper gives none; its responses
        settle within about 2 s, and 5 s is used here.
    objectives : tuple of str
        Objective names; the paper's ``(t_p, M_p, e_IAE)`` by default.
    overshoot : {"clipped", "signed"}
        Convention of M_p (:mod:`scmpaper.control.overshoot`): the clip at 0 by default.
    backend : {"numpy", "compiled"}
        Implementation of the objectives (see
        :meth:`scmpaper.problems.lqr_weights.LQRDelayProblem.evaluate`).
    parametrisation : {"weights", "ratios"}
        ``"weights"``: the paper's ``[Q1, Q2, R]``. ``"ratios"``: the same problem in
        ``(log Q1/R, log Q2/R)`` (:class:`scmpaper.problems.quotient.QuotientProblem`): the
        gain of ``c (Q1, Q2, R)`` is that of ``(Q1, Q2, R)``, so the objectives depend on
        the ratios only (the invariance :func:`scmpaper.cellmapping.invariance.
        detect_invariance` finds in the paper's box), and a grid of the ratios spends its
        cells on the 2-D problem there is.

    Returns
    -------
    LQRDelayProblem or QuotientProblem
        Box and grid as printed in the paper (:data:`scmpaper.paper.printed.SECT41`), or
        their ratios.

    Examples
    --------
    >>> p = lqr_foptd()
    >>> p.gains([3.10, 495.0, 0.012])[0, :2].round(2)  # the Fig. 4 gains k_x
    array([ 53.62, 110.93])
    """
    one_of(parametrisation, ("weights", "ratios"), "parametrisation")
    problem = LQRDelayProblem(
        name="LQR weights, first order plant with delay (Sect. 4.1)",
        variable_names=("Q_1", "Q_2", "R"),
        bounds=np.array(SECT41["bounds"]),
        divisions=SECT41["divisions"],
        objective_names=obj.check_objectives(objectives, name="objectives"),
        plant=foptd(K, T, tau),
        dt=dt,
        t_final=t_final,
        overshoot=overshoot,
        backend=backend,
    )
    return problem if parametrisation == "weights" else QuotientProblem(problem)


def pid_oscillator(omega_n: float = SECT42["omega_n"], zeta: float = SECT42["zeta"],
                   t_final: float = SECT42["t_final"], *,
                   objectives: tuple[str, ...] = obj.DEFAULT,
                   overshoot: str = "clipped", backend: str = "compiled") -> PIDProblem:
    """The PID-gain MOP of Sect. 4.2: oscillator (23), law (24), box (25), grid 30 x 18 x 8.

    Parameters
    ----------
    omega_n, zeta : float
        Natural frequency (rad/s) and damping ratio of the oscillator (23); the paper's
        5 and 0.01 by default.
    t_final : float
        Horizon ``T_ss`` (s); the paper's 20 s by default.
    objectives : tuple of str
        Objective names; the paper's ``(t_p, M_p, e_IAE)`` by default.
    overshoot : {"clipped", "signed"}
        Convention of M_p (:mod:`scmpaper.control.overshoot`): the clip at 0 by default.
    backend : {"numpy", "compiled"}
        Implementation of the objectives (see :class:`scmpaper.problems.base.Problem`).

    Returns
    -------
    PIDProblem
        Box, grid and refinement as printed in the paper (:data:`scmpaper.paper.printed.SECT42`).

    Examples
    --------
    >>> p = pid_oscillator()
    >>> p.divisions, p.refine
    ((30, 18, 8), ((7, 7, 7),))
    >>> p.evaluate([40.0, 2.8796, 1.9792]).round(4)  # the Fig. 8 design
    array([[0.1555, 0.    , 0.274 ]])
    """
    return pid_problem(
        oscillator(omega_n, zeta), np.array(SECT42["bounds"]), SECT42["divisions"],
        controller="pid", objectives=objectives, refine=(SECT42["refine"],),
        t_final=t_final, name="PID gains, second order oscillator (Sect. 4.2)",
        overshoot=overshoot, backend=backend, region=sect42_region(objectives))


def oscillator_gains(q: int = 5, *, divisions: Sequence[int] | None = None,
                     gain_divisions: Sequence[int] = SECT42["divisions"],
                     refine: Sequence[Sequence[int]] = (),
                     objectives: tuple[str, ...] = obj.DEFAULT) -> PIDProblem:
    """The oscillator of Sect. 4.2 under a controller with `q` design variables.

    Parameters
    ----------
    q : {3, 4, 5, 6}
        Design variables: ``[kp, ki, kd]`` (the paper's law (24), structure "pid"), with
        ``T_f`` ("pidf_t"), with ``b`` ("pidf_tb"), with ``c`` ("pidf_tbc").
    divisions : sequence of int, optional
        Cells per variable of the first grid; default `gain_divisions` for the gains and
        :data:`scmpaper.problems.more_gains.EXTRA` for the others.
    gain_divisions : sequence of 3 int
        Cells of the gains' axes when `divisions` is not given; the paper's 30 x 18 x 8.
    refine : sequence of sequence of int
        Refinement rounds (default none).
    objectives : tuple of str
        Objective names; the paper's ``(t_p, M_p, e_IAE)`` by default.

    Returns
    -------
    PIDProblem
        The box (25) for the gains, :data:`scmpaper.problems.more_gains.EXTRA` for
        ``T_f``, ``b`` and ``c``; horizon 20 s.

    Examples
    --------
    >>> p = oscillator_gains(5)
    >>> p.variable_names, p.divisions
    (('k_p', 'k_i', 'k_d', 'T_f', 'b'), (30, 18, 8, 6, 6))

    The paper's Fig. 8 gains (``t_p = 0.1555``, ``M_p = 0``, ``e_IAE = 0.274`` under law
    (24)) with the fastest filter and ``b = 1``: the response no longer touches 1 at 0.16 s
    but creeps up to it, so its peak is at the horizon, ``t_p = T_ss = 20`` s, while
    ``e_IAE`` barely moves (the peak time is a discontinuous objective):

    >>> p.evaluate([40.0, 2.8796, 1.9792, 0.002, 1.0]).round(3)
    array([[20.   ,  0.   ,  0.274]])
    """
    structure, bounds, divisions = ladder_box(q, SECT42["bounds"], gain_divisions, divisions)
    return pid_problem(oscillator(SECT42["omega_n"], SECT42["zeta"]), bounds, divisions,
                       controller=structure, objectives=objectives, refine=tuple(refine),
                       t_final=SECT42["t_final"], region=sect42_region(objectives),
                       name=f"{q} parameters ({structure}), oscillator of Sect. 4.2")


__all__ = ["SECT42_REGION", "lqr_foptd", "oscillator_gains", "pid_oscillator", "sect42_region"]
