"""The digital LQR loop of a plant with an input delay of whole samples (Sect. 4.1).

:class:`LQRDelayLoops` is the control half of :class:`scmpaper.problems.LQRDelayProblem`:
the plant is discretised with a zero-order hold at ``dt``; the delay ``tau = N dt``
becomes a shift register of the N past controls (19)-(20), and the discrete LQR (21) with
``Q = diag(Q_1, ..., Q_s, 0, ..., 0)`` and R gives the gain ``K = [k_x, k_1, ..., k_N]``.
:meth:`LQRDelayLoops.objectives` gives any objectives of the registry from the sampled step
response (``t = k dt``, k = 0..n_steps) and from the loop broken at the plant input, with
``backend``:

``"numpy"``
    the reference: the gains of the batch (:func:`scmpaper.control.lqr.dlqr`), the closed
    loops, then each family batched (:func:`scmpaper.control.digital.step_objectives`,
    :func:`scmpaper.control.objectives.discrete_time_objectives`,
    :func:`scmpaper.control.frequency.frequency_objectives`);
``"compiled"``
    the kernel :mod:`.lqr_delay_kernel`, gain, loop and every objective of a design in one
    pass, for plants of order <= 2 with one input; the designs it hands back (a doubling
    iteration that did not converge) and other plants go to the numpy path.

Both give the same numbers to rounding (the tests compare them).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from .._backend import check_backend, run_blocks, scratch
from . import continuous, digital, lqr
from . import objectives as obj
from .controllers import ClosedLoop
from .frequency import FREQUENCY, log_grid
from .overshoot import OVERSHOOTS
from .overshoot import check as check_overshoot
from .plants import DelayedPlant


class LQRDelayLoops:
    """LQR loops of a plant with an input delay under digital control, and their objectives.

    Parameters
    ----------
    plant : DelayedPlant
        The continuous plant and its input delay tau, a whole number of samples.
    dt : float
        Sample time (s).
    t_final : float
        Horizon of the step response (s), a whole number of samples (checked by the caller).
    overshoot : {"clipped", "signed"}
        Convention of M_p.

    Attributes
    ----------
    n_delay : int
        The delay in samples, N.
    n_steps : int
        Samples of the step response, ``t_final / dt``.
    Az, Bz, Ez, Cz : ndarray
        The discrete plant with its shift register (19)-(20), shapes (S, S), (S, 1),
        (S, 1), (S,) with S = s + N.
    omega : ndarray
        Frequencies of the margins (rad/s), up to just below the Nyquist frequency.
    """

    def __init__(self, plant: DelayedPlant, dt: float, t_final: float, *,
                 overshoot: str = "clipped") -> None:
        self.plant, self.dt = plant, float(dt)
        self.n_steps = int(round(t_final / self.dt))
        self.overshoot = check_overshoot(overshoot)
        self.n_delay = digital.delay_samples(plant.tau, self.dt)
        Phi, Gam = digital.zoh(plant.A, np.hstack([plant.B, plant.E]), self.dt)
        self.Az, self.Bz, self.Ez = digital.input_delay_extension(
            Phi, Gam[:, :1], Gam[:, 1:], self.n_delay)
        s = plant.A.shape[0]
        self.Cz = np.zeros(self.Az.shape[0])
        self.Cz[:s] = plant.C[0]
        self.omega = log_grid(1e-2 / t_final, np.pi / self.dt * (1 - 1e-9), 60)
        self._kernel_data = None

    # -- gains and loops ---------------------------------------------------------------
    def gains(self, X: np.ndarray) -> np.ndarray:
        """LQR gains ``K = [k_x, k_1, ..., k_N]`` of checked weights X (n, s + 1), (n, S).

        Parameters
        ----------
        X : ndarray, shape (n, s + 1)
            Weights ``[Q_1, ..., Q_s, R]``, ``Q_i >= 0`` and ``R > 0``.

        Returns
        -------
        ndarray, shape (n, S)
            NaN rows where the Riccati iteration did not converge.
        """
        nz, s = self.Az.shape[0], self.plant.A.shape[0]
        Q = np.zeros((X.shape[0], nz, nz))
        Q[:, np.arange(s), np.arange(s)] = X[:, :s]
        R = X[:, s:][:, :, None]
        return lqr.dlqr(self.Az, self.Bz, Q, R, on_fail="nan")[:, 0, :]

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        """Discrete closed loops ``z(k+1) = (Az - Bz K) z(k) + Ez r``, ``u = -K z``.

        Parameters
        ----------
        X : ndarray, shape (n, s + 1)
            Checked weights.

        Returns
        -------
        ClosedLoop
            Discrete-time with ``dt`` set.
        """
        K = self.gains(X)
        n = K.shape[0]
        A = self.Az[None] - self.Bz[None, :, :1] * K[:, None, :]
        B = np.broadcast_to(self.Ez[:, 0], (n, self.Ez.shape[0])).copy()
        C = np.broadcast_to(self.Cz, (n, self.Cz.size)).copy()
        return ClosedLoop(A=A, B=B, C=C, D=np.zeros(n), Cu=-K, Du=np.zeros(n), dt=self.dt)

    def loop_basis(self, omega: np.ndarray) -> np.ndarray:
        """``(z I - Az)^{-1} Bz`` at ``z = exp(j omega dt)``, shape (m, S).

        The loop broken at the plant input is ``L(z) = K (z I - Az)^{-1} Bz``: the delay
        is the exact shift register (19)-(20), so the margins include it exactly.

        Parameters
        ----------
        omega : array_like, shape (m,)
            Frequencies (rad/s).

        Returns
        -------
        ndarray of complex, shape (m, S)
        """
        z = np.exp(1j * np.asarray(omega, dtype=float) * self.dt)
        S = self.Az.shape[0]
        M = z[:, None, None] * np.eye(S) - self.Az
        rhs = np.broadcast_to(self.Bz[:, 0].astype(complex), (z.size, S))[:, :, None]
        return np.linalg.solve(M, rhs)[:, :, 0]

    def predictor(self) -> np.ndarray:
        """``M`` with ``K = K0 M`` (the map of :func:`scmpaper.control.lqr.dlqr`'s predictor).

        Returns
        -------
        ndarray, shape (s, S)
        """
        s, S = self.plant.A.shape[0], self.Az.shape[0]
        Phi = self.Az[:s, :s]
        if S == s:
            return np.eye(s)
        M = np.empty((s, S))
        blk = self.Az[:s, s:s + 1]
        for i in range(S - s - 1, -1, -1):  # the slot of u(k-N+i) gets Phi^(N-1-i) Gamma
            M[:, s + i:s + i + 1] = blk
            blk = Phi @ blk
        M[:, :s] = np.linalg.matrix_power(Phi, S - s)
        return M

    # -- the objectives ----------------------------------------------------------------
    def objectives(self, X: np.ndarray, names: Sequence[str], *,
                   backend: str | None = None) -> np.ndarray:
        """Objectives `names` of checked weights X, (n, len(names)); NaN: a failed Riccati.

        Parameters
        ----------
        X : ndarray, shape (n, s + 1)
            Weights ``[Q_1, ..., Q_s, R]``.
        names : sequence of str
            Names of :data:`scmpaper.control.objectives.REGISTRY`.
        backend : {"compiled", "numpy"}, optional
            Implementation; None for :func:`scmpaper._backend.default_backend`.

        Returns
        -------
        ndarray, shape (n, len(names))
        """
        names = tuple(names)
        from_kernel = (self.plant.A.shape[0] <= 2 and self.Bz.shape[1] == 1)
        if check_backend(backend) == "numpy" or not from_kernel:
            return self._families(X, names)
        F, _, done = self.compiled(X, names)
        if not (done[0] if done.size == 1 else done.all()):  # the numpy path for the rest
            rest = np.flatnonzero(~done)
            F[rest] = self._families(X[rest], names)
        return F

    def _families(self, X: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
        """The numpy path: gains, closed loops, then each family on its own."""
        loops = self.closed_loop(X)
        built = loops.finite()  # a Riccati iteration that failed gives NaN gains
        F = np.full((X.shape[0], len(names)), np.nan)
        if not built.any():
            return F
        loops, Xb = loops.select(built), X[built]
        parts = obj.discrete_time_objectives(loops, names, dt=self.dt, n_steps=self.n_steps,
                                             overshoot=self.overshoot)
        if any(nm in FREQUENCY for nm in names):
            K = -loops.Cu
            lam = continuous.eigenvalues(loops.A)
            parts.update(obj.frequency_objectives(
                lambda rows, w: np.einsum("ps,ps->p", K[rows], self.loop_basis(w)),
                lambda w: K @ self.loop_basis(w).T, names, digital.stable_poles(lam),
                self.omega, np.abs(np.angle(lam)) / self.dt))
        F[built] = obj.assemble(Xb.shape[0], names, parts)
        return F

    def _data(self) -> dict:
        """The kernel's constant arrays, built once."""
        if self._kernel_data is None:
            from .continuous.sampled_kernel import weights
            from .frequency_kernel import LC_PHI

            s, S = self.plant.A.shape[0], self.Az.shape[0]
            Phi = np.array(self.Az[:s, :s])  # writeable C copies: one compiled version
            Gam = np.array(self.Az[:s, s] if S > s else self.Bz[:s, 0])
            t = self.dt * np.arange(self.n_steps + 1)
            w, v, _ = weights(t)
            basis = self.loop_basis(self.omega).T  # (S, m)
            lc = np.r_[[self.dt, s, S - s], np.zeros(LC_PHI - 3), Phi.ravel(), Gam]
            tail = max(1, int(np.ceil(digital.SETTLE_FRACTION * self.n_steps)))
            self._kernel_data = {
                "plant": (Phi, Gam, np.array(self.Ez[:s, 0]), np.array(self.Cz[:s]),
                          self.predictor()),
                "ic": np.array([self.n_steps, lqr.MAX_ITER,
                                OVERSHOOTS.index(self.overshoot), tail], dtype=np.int64),
                "fc": np.array([self.dt, lqr.RTOL, digital.SETTLE_TOL, digital.STABILITY_TOL,
                                digital.PEAK_TOL]),
                "w": w, "v": v, "lc": lc, "lw": np.log(self.omega),
                "Gr": np.ascontiguousarray(basis.real), "Gi": np.ascontiguousarray(basis.imag)}
        return self._kernel_data

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_kernel_data"] = None
        return state

    def compiled(self, X: np.ndarray, names: tuple[str, ...]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The kernel alone: objectives, gains (n, S) and a mask of the rows it did.

        Parameters
        ----------
        X : ndarray, shape (n, s + 1)
            Checked weights.
        names : tuple of str
            Objectives.

        Returns
        -------
        F : ndarray, shape (n, len(names))
        K : ndarray, shape (n, S)
        done : ndarray of bool, shape (n,)
        """
        kernel = _lqr_kernel()
        data = self._data()
        need, cols = obj.objective_codes(names)
        if not (X.flags.c_contiguous and X.flags.writeable):
            X = np.require(X, float, ["C", "W"])
        n, S = X.shape[0], self.Az.shape[0]
        F = np.empty((n, len(names)))
        K = np.empty((n, S))
        status = np.zeros(n, dtype=np.int8)
        s = self.plant.A.shape[0]
        key = ("lqr", s, self.n_steps, S, self.omega.size)

        def buffers() -> tuple:
            from .lqr_delay_kernel import workspace

            return workspace(s, self.n_steps, S, self.omega.size)

        def run(b: slice) -> None:
            kernel(*data["plant"], X[b], data["ic"], data["fc"], need, cols, data["w"],
                   data["v"], data["lc"], self.omega, data["lw"], data["Gr"], data["Gi"], F[b],
                   K[b], status[b], *scratch(key, buffers))

        run_blocks(run, n)
        return F, K, status == 0


@functools.cache
def _lqr_kernel():
    """:func:`.lqr_delay_kernel.lqr_delay_objectives`, imported (with numba) on first use."""
    from .lqr_delay_kernel import lqr_delay_objectives

    return lqr_delay_objectives


def warm_up() -> None:
    """Compile (or load from the cache) the kernel of :class:`LQRDelayLoops`."""
    from .plants import foptd

    loops = LQRDelayLoops(foptd(), 0.05, 1.0)
    loops.objectives(np.array([[1.0, 10.0, 0.1]] * 2), tuple(obj.REGISTRY),
                     backend="compiled")


__all__ = ["LQRDelayLoops"]
