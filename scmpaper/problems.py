"""Design problems: the join between the control half and the cell mapping method.

A :class:`Problem` is what :func:`scmpaper.scm.solve` needs (bounds, a default
grid and a vectorised ``evaluate``) plus what the views need (``response`` of
one design and the closed-loop ``poles``). Like a pymoo problem, ``evaluate``
takes a whole batch of designs, shape (n, q), and returns (n, k).

Two builders cover the paper:

* :class:`PIDProblem`: PID gains ``[kp, ki, kd]`` of any continuous SISO plant,
  objectives from the exact closed-form step response;
* :class:`LQRDelayProblem`: LQR weights ``[Q1, Q2, R]`` of a plant with an input
  delay that is a whole number of samples, digital control, objectives from
  the sampled step response.

:func:`pid_oscillator` and :func:`lqr_foptd` return the paper's two instances.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import control
import numpy as np

from . import continuous, digital, lqr
from ._checks import as_bounds, as_designs, positive, whole_number
from .controllers import ClosedLoop, pid_closed_loop
from .plants import DelayedPlant, foptd, oscillator

OBJECTIVES = ("t_p", "M_p", "e_IAE")


class StepResponse(NamedTuple):
    """Step response of one design: time t (m,), output y (m,) and control u (m,)."""

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray


@dataclass
class Problem:
    """A multi-objective design problem over a box.

    Attributes
    ----------
    name : str
        Short title used in figures.
    variable_names, objective_names : tuple of str
    bounds : ndarray, shape (q, 2)
        ``[[lo, hi], ...]`` of the design box Q.
    divisions : tuple of int
        The paper's cell grid over the box.
    refine : tuple of tuple of int
        The paper's refinement rounds (subdivisions per cell per round).
    """

    name: str
    variable_names: tuple[str, ...]
    bounds: np.ndarray
    divisions: tuple[int, ...]
    refine: tuple[tuple[int, ...], ...] = ()
    objective_names: tuple[str, ...] = OBJECTIVES

    def __post_init__(self) -> None:
        self.bounds = as_bounds(self.bounds)
        q = self.bounds.shape[0]
        if len(self.variable_names) != q:
            raise ValueError(f"variable_names must have {q} entries to match bounds; "
                             f"got {len(self.variable_names)}")
        if len(self.divisions) != q:
            raise ValueError(f"divisions must have {q} entries to match bounds; "
                             f"got {len(self.divisions)}")
        self.divisions = tuple(whole_number(d, "divisions") for d in self.divisions)

    @property
    def n_var(self) -> int:
        return self.bounds.shape[0]

    @property
    def n_obj(self) -> int:
        return len(self.objective_names)

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:  # pragma: no cover - abstract
        raise NotImplementedError

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Objectives of a batch of designs, shape (n, k); unstable designs get +inf."""
        X = as_designs(X, self.n_var)
        if X.shape[0] == 0:
            return np.empty((0, self.n_obj))
        return self._objectives(self.closed_loop(X))

    def poles(self, X: np.ndarray) -> np.ndarray:
        """Closed-loop poles of a batch of designs, shape (n, s)."""
        X = as_designs(X, self.n_var)
        return self.closed_loop(X).poles()

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return self.evaluate(X)


@dataclass
class PIDProblem(Problem):
    """PID gains ``[kp, ki, kd]`` of a continuous SISO plant under law (24).

    Objectives ``[t_p, M_p, e_IAE]`` of the unit step response on
    ``[0, t_final]``, computed from the closed-form response (exact peak and
    exact integral); see :func:`scmpaper.continuous.step_objectives`.
    """

    plant: control.StateSpace | control.TransferFunction | None = None
    t_final: float = 20.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.n_var != 3:
            raise ValueError(f"bounds must have 3 rows [kp, ki, kd]; got {self.n_var}")
        if self.plant is None:
            raise ValueError("plant must be given")
        self.t_final = positive(self.t_final, "t_final")
        pid_closed_loop(self.plant, np.zeros((0, 3)))  # validates the plant now

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        return pid_closed_loop(self.plant, X)

    def _objectives(self, loops: ClosedLoop) -> np.ndarray:
        return continuous.step_objectives(loops.A, loops.B, loops.C, loops.D,
                                          t_final=self.t_final)

    def responses(self, X: np.ndarray, n_points: int = 2001) -> StepResponse:
        """Closed-form step responses of a batch of designs on ``[0, t_final]``.

        Returns a StepResponse whose ``y`` and ``u`` have shape (n, n_points).
        """
        loops = self.closed_loop(as_designs(X, 3))
        t = np.linspace(0.0, self.t_final, n_points)
        y = continuous.step_response(loops.A, loops.B, loops.C, loops.D, t)
        u = continuous.step_response(loops.A, loops.B, loops.Cu, loops.Du, t)
        return StepResponse(t, y, u)

    def response(self, x: np.ndarray, n_points: int = 2001) -> StepResponse:
        """Closed-form step response of design x on ``[0, t_final]``."""
        t, y, u = self.responses(as_designs(x, 3)[:1], n_points)
        return StepResponse(t, y[0], u[0])


@dataclass
class LQRDelayProblem(Problem):
    """LQR weights ``[Q1, Q2, R]`` for a plant with input delay, digital control.

    The plant is discretised with a zero-order hold at ``dt``; the delay
    ``tau = N dt`` becomes a shift register of the N past controls (19)-(20),
    and the discrete LQR (21) with ``Q = diag(Q1, Q2, 0, ..., 0)`` gives the
    gain ``K = [k_x, k_1, ..., k_N]``. Objectives are those of the sampled unit
    step response over ``n_steps = t_final / dt`` samples.
    """

    plant: DelayedPlant | None = None
    dt: float = 0.05
    t_final: float = 5.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.plant is None:
            raise ValueError("plant must be given")
        s = self.plant.A.shape[0]
        if self.n_var != s + 1:
            raise ValueError(f"bounds must have {s + 1} rows (one Q weight per plant state "
                             f"and R); got {self.n_var}")
        self.dt = positive(self.dt, "dt")
        self.t_final = positive(self.t_final, "t_final")
        self.n_delay = digital.delay_samples(self.plant.tau, self.dt)
        ratio = self.t_final / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise ValueError(f"t_final must be a whole number of samples dt; got "
                             f"t_final={self.t_final!r}, dt={self.dt!r}")
        self.n_steps = int(round(ratio))
        Phi, Gam = digital.zoh(self.plant.A, np.hstack([self.plant.B, self.plant.E]), self.dt)
        self.Az, self.Bz, self.Ez = digital.input_delay_extension(
            Phi, Gam[:, :1], Gam[:, 1:], self.n_delay)
        self.Cz = np.zeros(self.Az.shape[0])
        self.Cz[:s] = self.plant.C[0]

    def gains(self, X: np.ndarray) -> np.ndarray:
        """LQR gains ``K = [k_x, k_1, ..., k_N]`` of a batch of weights, shape (n, s + N)."""
        X = as_designs(X, self.n_var)
        if np.any(X[:, -1] <= 0) or np.any(X[:, :-1] < 0):
            raise ValueError("X must hold weights Q_i >= 0 and R > 0")
        nz, s = self.Az.shape[0], self.plant.A.shape[0]
        Q = np.zeros((X.shape[0], nz, nz))
        Q[:, np.arange(s), np.arange(s)] = X[:, :s]
        R = X[:, s:][:, :, None]
        return lqr.dlqr(self.Az, self.Bz, Q, R)[:, 0, :]

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        """Discrete closed loops ``z(k+1) = (Az - Bz K) z(k) + Ez r`` (poles in the z-plane)."""
        K = self.gains(X)
        n = K.shape[0]
        A = self.Az[None] - self.Bz[None, :, :1] * K[:, None, :]
        B = np.broadcast_to(self.Ez[:, 0], (n, self.Ez.shape[0])).copy()
        C = np.broadcast_to(self.Cz, (n, self.Cz.size)).copy()
        return ClosedLoop(A=A, B=B, C=C, D=np.zeros(n), Cu=-K, Du=np.zeros(n), dt=self.dt)

    def _objectives(self, loops: ClosedLoop) -> np.ndarray:
        return digital.step_objectives(loops.A, loops.B, loops.C, dt=self.dt,
                                       n_steps=self.n_steps)

    def responses(self, X: np.ndarray) -> StepResponse:
        """Sampled step responses of a batch of designs: ``t = k dt``, k = 0..n_steps.

        Returns a StepResponse whose ``y`` and ``u`` have shape (n, n_steps + 1).
        """
        loops = self.closed_loop(as_designs(X, self.n_var))
        y = digital.step_response(loops.A, loops.B, loops.C, self.n_steps)
        u = digital.step_response(loops.A, loops.B, loops.Cu, self.n_steps)
        return StepResponse(self.dt * np.arange(self.n_steps + 1), y, u)

    def response(self, x: np.ndarray) -> StepResponse:
        """Sampled step response of design x: ``t = k dt`` for k = 0..n_steps."""
        t, y, u = self.responses(as_designs(x, self.n_var)[:1])
        return StepResponse(t, y[0], u[0])


def pid_oscillator(omega_n: float = 5.0, zeta: float = 0.01, t_final: float = 20.0) -> PIDProblem:
    """The PID-gain MOP of Sect. 4.2: oscillator (23), law (24), box (25), grid 30 x 18 x 8."""
    return PIDProblem(
        name="PID gains, second order oscillator (Sect. 4.2)",
        variable_names=("k_p", "k_i", "k_d"),
        bounds=np.array([[10.0, 50.0], [1.0, 30.0], [1.0, 2.0]]),
        divisions=(30, 18, 8),
        refine=((7, 7, 7),),
        plant=oscillator(omega_n, zeta),
        t_final=t_final,
    )


def lqr_foptd(K: float = 1.0, T: float = 1.0, tau: float = 0.5, dt: float = 0.05,
              t_final: float = 5.0) -> LQRDelayProblem:
    """The LQR-weight MOP of Sect. 4.1: FOPTD plant (17)-(18), box (22), grid 20 x 30 x 10."""
    return LQRDelayProblem(
        name="LQR weights, first order plant with delay (Sect. 4.1)",
        variable_names=("Q_1", "Q_2", "R"),
        bounds=np.array([[1.0, 3.0], [200.0, 500.0], [0.011, 0.0134]]),
        divisions=(20, 30, 10),
        plant=foptd(K, T, tau),
        dt=dt,
        t_final=t_final,
    )


__all__ = ["OBJECTIVES", "LQRDelayProblem", "PIDProblem", "Problem", "StepResponse",
           "lqr_foptd", "pid_oscillator"]
