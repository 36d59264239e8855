"""LQR weights of a plant with an input delay under digital control: the Sect. 4.1 problem.

:class:`LQRDelayProblem` takes the weights ``[Q1, Q2, R]`` of the discrete LQR (21) of a
plant whose input delay is a whole number of samples, so that the shift register of past
controls (19)-(20) is exact; the objectives come from the sampled step response, computed
in the control half (:class:`scmpaper.control.lqr_delay.LQRDelayLoops`, numpy and compiled).
The paper's instance is :func:`scmpaper.paper.instances.lqr_foptd`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_designs, positive
from ..control import digital
from ..control.controllers import ClosedLoop
from ..control.lqr_delay import LQRDelayLoops
from ..control.overshoot import check as check_overshoot
from ..control.plants import DelayedPlant
from .base import Problem, StepResponse


@dataclass
class LQRDelayProblem(Problem):
    """LQR weights ``[Q1, Q2, R]`` for a plant with input delay, digital control.

    The plant is discretised with a zero-order hold at ``dt``; the delay
    ``tau = N dt`` becomes a shift register of the N past controls (19)-(20),
    and the discrete LQR (21) with ``Q = diag(Q1, Q2, 0, ..., 0)`` gives the
    gain ``K = [k_x, k_1, ..., k_N]``. Objectives are those of the sampled unit
    step response over ``n_steps = t_final / dt`` samples.

    Attributes
    ----------
    name, variable_names, bounds, divisions, refine, objective_names, backend, region,
    max_memory
        See :class:`Problem`; the design variables are the weights ``[Q_1, ..., Q_s, R]``,
        one Q weight per plant state and R, so ``bounds`` has s + 1 rows.
    plant : DelayedPlant
        The continuous plant with its input delay tau
        (:class:`scmpaper.control.plants.DelayedPlant`).
    dt : float
        Sample time (s); tau must be a whole number of samples.
    t_final : float
        Horizon of the sampled step response (s), a whole number of samples.
    overshoot : {"clipped", "signed"}
        Convention of M_p (:mod:`scmpaper.control.overshoot`).
    n_delay : int
        The delay in samples, N = tau / dt.
    n_steps : int
        Samples of the step response, ``t_final / dt``.
    Az, Bz, Ez, Cz : ndarray
        The discrete plant with its shift register (19)-(20): shapes (S, S), (S, 1),
        (S, 1) and (S,), with S = s + N.
    """

    plant: DelayedPlant | None = None
    dt: float = 0.05
    t_final: float = 5.0
    overshoot: str = "clipped"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.plant is None:
            raise ValueError("plant must be given")
        s = self.plant.A.shape[0]
        if self.n_var != s + 1:
            raise ValueError(f"bounds must have {s + 1} rows (one Q weight per plant state "
                             f"and R); got {self.n_var}")
        self.dt = positive(self.dt, "dt")
        check_overshoot(self.overshoot)
        self.t_final = positive(self.t_final, "t_final")
        self.n_delay = digital.delay_samples(self.plant.tau, self.dt)
        ratio = self.t_final / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise ValueError(f"t_final must be a whole number of samples dt; got "
                             f"t_final={self.t_final!r}, dt={self.dt!r}")
        self.n_steps = int(round(ratio))
        self.loops = LQRDelayLoops(self.plant, self.dt, self.t_final, overshoot=self.overshoot)
        self.Az, self.Bz, self.Ez, self.Cz = (self.loops.Az, self.loops.Bz, self.loops.Ez,
                                              self.loops.Cz)
        self.omega = self.loops.omega

    def _evaluate_batch(self, X: np.ndarray) -> np.ndarray:
        return self.loops.objectives(self._weights(X, checked=True), self.objective_names,
                                     backend=self.backend)

    def _weights(self, X: np.ndarray, *, checked: bool = False) -> np.ndarray:
        X = X if checked else as_designs(X, self.n_var)
        if X.shape[0] == 1:  # one design: no numpy reductions
            bad = X[0, -1] <= 0 or min(X[0, :-1].tolist(), default=0.0) < 0
        else:
            bad = np.any(X[:, -1] <= 0) or np.any(X[:, :-1] < 0)
        if bad:
            raise ValueError("X must hold weights Q_i >= 0 and R > 0")
        return X

    def gains(self, X: np.ndarray) -> np.ndarray:
        """LQR gains ``K = [k_x, k_1, ..., k_N]`` of a batch of weights, shape (n, s + N).

        Parameters
        ----------
        X : array_like, shape (n, s + 1)
            Weights ``[Q_1, ..., Q_s, R]``, with ``Q_i >= 0`` and ``R > 0``.

        Returns
        -------
        ndarray, shape (n, s + N)
            The gains of ``u(k) = -K z(k)`` from :func:`scmpaper.control.lqr.dlqr`; NaN rows
            where the Riccati iteration did not converge (such designs evaluate to NaN).

        Raises
        ------
        ValueError
            For a negative Q weight or an R that is not > 0.
        """
        return self.loops.gains(self._weights(X))

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        """Discrete closed loops ``z(k+1) = (Az - Bz K) z(k) + Ez r`` (poles in the z-plane).

        Parameters
        ----------
        X : array_like, shape (n, s + 1)
            Weights ``[Q_1, ..., Q_s, R]``.

        Returns
        -------
        ClosedLoop
            Discrete-time with ``dt`` set; ``u = -K z``.
        """
        return self.loops.closed_loop(self._weights(X))

    def loop_response(self, X: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Loop transfer ``L(e^{j omega dt})`` of a batch of weights, shape (n, m).

        Parameters
        ----------
        X : array_like, shape (n, s + 1)
            Weights ``[Q_1, ..., Q_s, R]``.
        omega : array_like, shape (m,)
            Frequencies (rad/s), below the Nyquist frequency ``pi / dt``.

        Returns
        -------
        ndarray of complex, shape (n, m)
            ``K (z I - Az)^{-1} Bz`` at ``z = exp(j omega dt)``, the loop broken at the
            plant input.
        """
        return self.gains(X) @ self.loops.loop_basis(omega).T

    def responses(self, X: np.ndarray, *, n_points: int | None = None) -> StepResponse:
        """Sampled step responses of a batch of designs: ``t = k dt``, k = 0..n_steps.

        Parameters
        ----------
        X : array_like, shape (n, 3)
            Weights ``[Q1, Q2, R]``.
        n_points : int, optional
            A digital loop's response exists at its samples only: None (or
            ``n_steps + 1``) gives every sample; anything else is an error.

        Returns
        -------
        StepResponse
            ``t`` (n_steps + 1,), ``y`` and ``u`` of shape (n, n_steps + 1).
        """
        if n_points is not None and n_points != self.n_steps + 1:
            raise ValueError(f"n_points must be None or {self.n_steps + 1} (the samples of "
                             f"the digital loop); got {n_points!r}")
        loops = self.closed_loop(as_designs(X, self.n_var))
        y = digital.step_response(loops.A, loops.B, loops.C, self.n_steps)
        u = digital.step_response(loops.A, loops.B, loops.Cu, self.n_steps)
        return StepResponse(self.dt * np.arange(self.n_steps + 1), y, u)


__all__ = ["LQRDelayProblem"]
