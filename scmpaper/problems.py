"""Design problems: the join between the control half and the cell mapping method.

A :class:`Problem` is what :func:`scmpaper.scm.solve` needs (bounds, a default
grid and a vectorised ``evaluate``) plus what the views need (``response`` of
one design and the closed-loop ``poles``). Like a pymoo problem, ``evaluate``
takes a whole batch of designs, shape (n, q), and returns (n, k).

Two builders cover the paper and other plants:

* :class:`PIDProblem`: the gains of a PID-type controller (structures of
  :data:`scmpaper.controllers.STRUCTURES`) for any strictly proper continuous SISO
  plant, optionally with an input delay (CTA states for the time domain, the exact
  ``exp(-j omega tau)`` for the frequency domain); :func:`pid_problem` fills in the names;
* :class:`LQRDelayProblem`: LQR weights ``[Q1, Q2, R]`` of a plant with an input
  delay that is a whole number of samples, digital control, objectives from
  the sampled step response.

Both take their objectives by name from :mod:`scmpaper.objectives` (``objective_names``,
any two or more; default ``("t_p", "M_p", "e_IAE")`` as in MOP (15)).
:func:`pid_oscillator` and :func:`lqr_foptd` return the paper's two instances; with the
default objectives their values are exactly those of
:func:`scmpaper.continuous.step_objectives` and :func:`scmpaper.digital.step_objectives`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import control
import numpy as np

from . import continuous, digital, lqr
from . import objectives as obj
from ._checks import as_bounds, as_designs, positive, whole_number
from .controllers import (
    STRUCTURES,
    ClosedLoop,
    check_structure,
    controller_basis,
    controller_closed_loop,
    siso_matrices,
)
from .delay import cta_input_delay_matrices
from .plants import DelayedPlant, foptd, oscillator

OBJECTIVES = obj.DEFAULT


class _Matrices(NamedTuple):
    """A state-space system's matrices, the pickled form of a python-control system."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray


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
        self.objective_names = obj.check_objectives(self.objective_names,
                                                    name="objective_names")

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
        return self._objectives(self.closed_loop(X), X)

    def poles(self, X: np.ndarray) -> np.ndarray:
        """Closed-loop poles of a batch of designs, shape (n, s)."""
        X = as_designs(X, self.n_var)
        return self.closed_loop(X).poles()

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return self.evaluate(X)


@dataclass
class PIDProblem(Problem):
    """Gains of a PID-type controller for a continuous SISO plant, optionally delayed.

    The design variables are those of the controller structure
    (:data:`scmpaper.controllers.STRUCTURES`): ``[kp, ki, kd]`` for "pid" (law (24),
    the default), "pid_error" and "pidf", ``[kp, ki]`` for "pi", ``[kp, kd]`` for "pd".
    The objectives are any of :data:`scmpaper.objectives.REGISTRY` of the unit step
    response on ``[0, t_final]`` and of the loop ``L = C P e^{-s delay}``; t_p, M_p and
    e_IAE come from the closed-form response (exact peak and exact integral, see
    :func:`scmpaper.continuous.step_objectives`).

    Attributes
    ----------
    plant : control.StateSpace or control.TransferFunction
        Strictly proper continuous SISO plant (without the delay).
    t_final : float
        Horizon ``T_ss`` of the step response (s).
    controller : str
        Controller structure (default "pid", eq. (24)).
    delay : float
        Input delay tau >= 0 (s). The time-domain objectives and the poles use the CTA
        (4)-(5) of the delay with ``cta_order`` nodes of scheme ``cta_scheme``
        (:func:`scmpaper.delay.cta_input_delay_matrices`); the frequency-domain ones
        use ``exp(-j omega tau)`` exactly.
    filter_N : float
        Derivative filter cut-off N (rad/s) of "pidf".
    n_samples : int
        Samples of the dense response for the sampled objectives (ISE, ITAE, t_r, t_s,
        u_max), see :mod:`scmpaper.objectives`.
    frequencies : tuple (w_lo, w_hi, per_decade), optional
        Frequency grid of the margins; default from the plant's poles and zeros.
    """

    plant: control.StateSpace | control.TransferFunction | None = None
    t_final: float = 20.0
    controller: str = "pid"
    delay: float = 0.0
    filter_N: float = 10.0
    cta_order: int = 16
    cta_scheme: str = "chebyshev"
    n_samples: int = 2001
    frequencies: tuple[float, float, int] | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        check_structure(self.controller)
        names = STRUCTURES[self.controller][0]
        if self.n_var != len(names):
            raise ValueError(f"bounds must have {len(names)} rows {list(names)} for controller "
                             f"{self.controller!r}; got {self.n_var}")
        if self.plant is None:
            raise ValueError("plant must be given")
        self.t_final = positive(self.t_final, "t_final")
        self.delay = positive(self.delay, "delay", allow_zero=True)
        self.filter_N = positive(self.filter_N, "filter_N")
        self.n_samples = whole_number(self.n_samples, "n_samples", minimum=3)
        if "u_max" in self.objective_names and self.controller == "pid_error":
            raise ValueError("objective_names: u_max is infinite for controller 'pid_error' "
                             "(a step on an unfiltered derivative of the error is an "
                             "impulse); use 'pidf' or 'pid'")
        self._A, self._B, self._C, self._D = siso_matrices(self.plant)
        if self.delay > 0:
            whole_number(self.cta_order, "cta_order")
            Abar, Bbar, _ = cta_input_delay_matrices(
                self._A, self._B, self.delay, self.cta_order, scheme=self.cta_scheme)
            Cbar = np.zeros(Abar.shape[0])
            Cbar[:self._A.shape[0]] = self._C
            self._loop_plant = control.ss(Abar, Bbar, Cbar[None], self._D)
        else:
            self._loop_plant = self.plant
        self.omega = obj.log_grid(*self._frequency_range())
        # validates the plant against the structure now
        controller_closed_loop(self._loop_plant, np.zeros((0, self.n_var)), self.controller,
                               filter_N=self.filter_N)

    def __getstate__(self) -> dict:
        # python-control systems hold local lambdas and do not pickle; send their
        # matrices instead, so that a problem can go to a process pool or a Dask worker
        state = self.__dict__.copy()
        for key in ("plant", "_loop_plant"):
            sys = state[key]
            if isinstance(sys, control.TransferFunction):
                sys = control.tf2ss(sys)
            state[key] = _Matrices(*(np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D)))
        return state

    def __setstate__(self, state: dict) -> None:
        for key in ("plant", "_loop_plant"):
            state[key] = control.ss(*state[key])
        self.__dict__.update(state)

    def _frequency_range(self) -> tuple[float, float, int]:
        if self.frequencies is not None:
            lo, hi, per = self.frequencies
            return float(lo), float(hi), whole_number(per, "frequencies[2]")
        mags = np.abs(np.concatenate([np.linalg.eigvals(self._A),
                                      np.atleast_1d(control.zeros(control.ss(
                                          self._A, self._B[:, None], self._C[None],
                                          self._D)))]))
        mags = list(mags[mags > 1e-12]) + [1.0 / self.t_final]
        if self.controller == "pidf":
            mags.append(self.filter_N)
        if self.delay > 0:
            mags.append(1.0 / self.delay)
        return 1e-2 * min(mags), 1e3 * max(mags), 60

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        return controller_closed_loop(self._loop_plant, X, self.controller,
                                      filter_N=self.filter_N)

    def _objectives(self, loops: ClosedLoop, X: np.ndarray) -> np.ndarray:
        names = self.objective_names
        if names == OBJECTIVES:  # the paper's MOP (15): straight from the exact routine
            return continuous.step_objectives(loops.A, loops.B, loops.C, loops.D,
                                              t_final=self.t_final)
        parts = obj.continuous_time_objectives(loops, names, t_final=self.t_final,
                                               n_samples=self.n_samples)
        if any(obj.REGISTRY[nm].domain == "frequency" for nm in names):
            lam = np.linalg.eigvals(loops.A)
            stable = continuous.stable_poles(lam)
            parts.update(obj.frequency_objectives(
                lambda rows, w: self.loop_response(X[rows], w, pointwise=True),
                lambda w: self.loop_response(X, w), names, stable, self.omega,
                np.abs(lam.imag)))
        return obj._assemble(X.shape[0], names, parts)

    def plant_response(self, omega: np.ndarray) -> np.ndarray:
        """Frequency response ``P(j omega)`` of the plant with its delay, shape (m,)."""
        w = np.asarray(omega, dtype=float)
        s = 1j * w
        M = s[:, None, None] * np.eye(self._A.shape[0]) - self._A
        x = np.linalg.solve(M, np.broadcast_to(self._B.astype(complex), (w.size,) +
                                               self._B.shape)[:, :, None])[:, :, 0]
        return (x @ self._C + self._D) * np.exp(-s * self.delay)

    def loop_response(self, X: np.ndarray, omega: np.ndarray, *,
                      pointwise: bool = False) -> np.ndarray:
        """Loop transfer ``L(j omega) = C(j omega) P(j omega) e^{-j omega tau}``.

        With ``pointwise=False`` every design on every frequency, shape (n, m); with
        ``pointwise=True`` design ``X[i]`` at ``omega[i]``, shape (n,).
        """
        w = np.asarray(omega, dtype=float)
        basis = controller_basis(self.controller, 1j * w, self.filter_N)  # (q, m)
        P = self.plant_response(w)
        if pointwise:
            return np.einsum("nq,qn->n", X, basis) * P
        return (X @ basis) * P[None, :]

    def responses(self, X: np.ndarray, n_points: int = 2001) -> StepResponse:
        """Closed-form step responses of a batch of designs on ``[0, t_final]``.

        Returns a StepResponse whose ``y`` and ``u`` have shape (n, n_points).
        """
        loops = self.closed_loop(as_designs(X, self.n_var))
        t = np.linspace(0.0, self.t_final, n_points)
        y = continuous.step_response(loops.A, loops.B, loops.C, loops.D, t)
        u = continuous.step_response(loops.A, loops.B, loops.Cu, loops.Du, t)
        return StepResponse(t, y, u)

    def response(self, x: np.ndarray, n_points: int = 2001) -> StepResponse:
        """Closed-form step response of design x on ``[0, t_final]``."""
        t, y, u = self.responses(as_designs(x, self.n_var)[:1], n_points)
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
        # frequencies of the margins: up to just below the Nyquist frequency pi / dt
        self.omega = obj.log_grid(1e-2 / self.t_final, np.pi / self.dt * (1 - 1e-9), 60)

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

    def _objectives(self, loops: ClosedLoop, X: np.ndarray) -> np.ndarray:
        names = self.objective_names
        if names == OBJECTIVES:  # the paper's MOP (15): straight from the sampled routine
            return digital.step_objectives(loops.A, loops.B, loops.C, dt=self.dt,
                                           n_steps=self.n_steps)
        parts = obj.discrete_time_objectives(loops, names, dt=self.dt, n_steps=self.n_steps)
        if any(obj.REGISTRY[nm].domain == "frequency" for nm in names):
            K = -loops.Cu
            lam = np.linalg.eigvals(loops.A)
            stable = digital.stable_poles(lam)
            parts.update(obj.frequency_objectives(
                lambda rows, w: np.einsum("ps,ps->p", K[rows], self._loop_basis(w)),
                lambda w: K @ self._loop_basis(w).T, names, stable, self.omega,
                np.abs(np.angle(lam)) / self.dt))
        return obj._assemble(X.shape[0], names, parts)

    def _loop_basis(self, omega: np.ndarray) -> np.ndarray:
        """``(z I - Az)^{-1} Bz`` at ``z = exp(j omega dt)``, shape (m, S).

        The loop broken at the plant input is ``L(z) = K (z I - Az)^{-1} Bz``: the delay
        is the exact shift register (19)-(20), so the margins include it exactly.
        """
        z = np.exp(1j * np.asarray(omega, dtype=float) * self.dt)
        S = self.Az.shape[0]
        M = z[:, None, None] * np.eye(S) - self.Az
        rhs = np.broadcast_to(self.Bz[:, 0].astype(complex), (z.size, S))[:, :, None]
        return np.linalg.solve(M, rhs)[:, :, 0]

    def loop_response(self, X: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Loop transfer ``L(e^{j omega dt})`` of a batch of weights, shape (n, m)."""
        return self.gains(X) @ self._loop_basis(omega).T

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


def pid_problem(plant: control.StateSpace | control.TransferFunction,
                bounds: np.ndarray, divisions: tuple[int, ...], *,
                controller: str = "pid", objectives: tuple[str, ...] = OBJECTIVES,
                refine: tuple[tuple[int, ...], ...] = (), t_final: float = 20.0,
                delay: float = 0.0, name: str | None = None, **options) -> PIDProblem:
    """A :class:`PIDProblem` with the variable names of its controller structure.

    Parameters
    ----------
    plant : control.StateSpace or control.TransferFunction
        Strictly proper continuous SISO plant (without its delay).
    bounds : array_like, shape (q, 2)
        Box of the controller's variables (``STRUCTURES[controller][0]``).
    divisions : tuple of int
        Cells per variable of the first grid.
    controller : str
        A key of :data:`scmpaper.controllers.STRUCTURES`.
    objectives : tuple of str
        Two or more names of :data:`scmpaper.objectives.REGISTRY`.
    refine, t_final, delay
        See :class:`PIDProblem`.
    name : str, optional
        Title (default from the controller).
    **options
        Further fields of :class:`PIDProblem` (``filter_N``, ``cta_order``,
        ``cta_scheme``, ``n_samples``, ``frequencies``).
    """
    check_structure(controller)
    return PIDProblem(
        name=name or f"{controller} controller",
        variable_names=STRUCTURES[controller][0],
        bounds=np.asarray(bounds, dtype=float),
        divisions=tuple(divisions),
        refine=tuple(tuple(r) for r in refine),
        objective_names=tuple(objectives),
        plant=plant, t_final=t_final, controller=controller, delay=delay, **options)


def pid_oscillator(omega_n: float = 5.0, zeta: float = 0.01, t_final: float = 20.0, *,
                   objectives: tuple[str, ...] = OBJECTIVES) -> PIDProblem:
    """The PID-gain MOP of Sect. 4.2: oscillator (23), law (24), box (25), grid 30 x 18 x 8."""
    return pid_problem(
        oscillator(omega_n, zeta), np.array([[10.0, 50.0], [1.0, 30.0], [1.0, 2.0]]),
        (30, 18, 8), controller="pid", objectives=objectives, refine=((7, 7, 7),),
        t_final=t_final, name="PID gains, second order oscillator (Sect. 4.2)")


def lqr_foptd(K: float = 1.0, T: float = 1.0, tau: float = 0.5, dt: float = 0.05,
              t_final: float = 5.0, *,
              objectives: tuple[str, ...] = OBJECTIVES) -> LQRDelayProblem:
    """The LQR-weight MOP of Sect. 4.1: FOPTD plant (17)-(18), box (22), grid 20 x 30 x 10."""
    return LQRDelayProblem(
        name="LQR weights, first order plant with delay (Sect. 4.1)",
        variable_names=("Q_1", "Q_2", "R"),
        bounds=np.array([[1.0, 3.0], [200.0, 500.0], [0.011, 0.0134]]),
        divisions=(20, 30, 10),
        objective_names=tuple(objectives),
        plant=foptd(K, T, tau),
        dt=dt,
        t_final=t_final,
    )


__all__ = ["OBJECTIVES", "LQRDelayProblem", "PIDProblem", "Problem", "StepResponse",
           "lqr_foptd", "pid_oscillator", "pid_problem"]
