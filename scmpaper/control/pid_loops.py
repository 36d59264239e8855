"""The closed loops of one plant under one controller structure, and their objectives.

:class:`PIDLoops` is the control half of :class:`scmpaper.problems.PIDProblem`: a strictly
proper continuous SISO plant (optionally with an input delay, its CTA states in the time
domain and ``exp(-j omega tau)`` exactly in the frequency domain), a controller structure
of :data:`scmpaper.control.controllers.STRUCTURES`, the horizon of the step response and
the frequency grid of the margins. :meth:`PIDLoops.objectives` gives any objectives of
:data:`scmpaper.control.objectives.REGISTRY` of a batch of designs, with ``backend``:

``"numpy"``
    the reference: the batch of closed loops (:func:`.controllers.controller_closed_loop`),
    then each family batched (:func:`.continuous.step_objectives`,
    :func:`.continuous.sampled_step_objectives`, :func:`.frequency.frequency_objectives`);
``"compiled"``
    the kernel :mod:`.pid_kernel`, every objective of a design in one pass, when the loop
    has at most ``S_MAX`` states; the rows it hands back, and larger loops (a plant with
    its CTA states), go to the same families on their compiled paths (LAPACK's modes).

Both give the same numbers to rounding (the tests compare them); infeasible designs are
+inf in every objective, failed ones NaN.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import control
import numpy as np

from .._backend import check_backend, run_blocks, scratch
from . import continuous
from . import objectives as obj
from .controllers import (
    FILTERED,
    STRUCTURES,
    ClosedLoop,
    controller_basis,
    controller_closed_loop,
    controller_response,
    siso_matrices,
)
from .delay import cta_input_delay_matrices
from .frequency import FREQUENCY
from .overshoot import OVERSHOOTS
from .overshoot import check as check_overshoot
from .sampled import SAMPLED


def frequency_range(plant: control.StateSpace | control.TransferFunction, t_final: float, *,
                    controller: str = "pid", filter_N: float = 10.0, delay: float = 0.0,
                    T_f: tuple[float, float] | None = None) -> tuple[float, float, int]:
    """The default frequency grid of the margins: two decades below to three above.

    Below the slowest and above the fastest of the plant's poles and zeros, ``1 / t_final``,
    the derivative filter (``filter_N`` of "pidf"; the box of ``T_f``) and ``1 / delay``.

    Parameters
    ----------
    plant : control.StateSpace or control.TransferFunction
        The plant without its delay.
    t_final : float
        Horizon of the step response (s).
    controller : str
        Controller structure.
    filter_N : float
        Derivative filter cut-off of "pidf" (rad/s).
    delay : float
        Input delay (s).
    T_f : tuple of float, optional
        Box of the filter time constant of the structures of :data:`.controllers.FILTERED`.

    Returns
    -------
    tuple
        ``(w_lo, w_hi, 60)``: rad/s and points per decade, for :func:`.frequency.log_grid`.
    """
    A, B, C, D = siso_matrices(plant)
    zeros = np.atleast_1d(control.zeros(control.ss(A, B[:, None], C[None], D)))
    mags = np.abs(np.concatenate([np.linalg.eigvals(A), zeros]))
    mags = list(mags[mags > 1e-12]) + [1.0 / t_final]
    if controller == "pidf":
        mags.append(filter_N)
    if controller in FILTERED and T_f is not None:
        mags += [1.0 / T_f[0], 1.0 / T_f[1]]
    if delay > 0:
        mags.append(1.0 / delay)
    return 1e-2 * min(mags), 1e3 * max(mags), 60


def _transfer_function(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: float
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of ``C (s I - A)^{-1} B + D``, highest power first.

    Faddeev-LeVerrier: ``det(s I - A) = sum c_k s^k`` and ``adj(s I - A) = sum_k
    s^(n-1-k) N_k``, so the numerator is ``sum_k s^(n-1-k) C N_k B + D det(s I - A)``.
    """
    n = A.shape[0]
    N = np.eye(n)
    den = [1.0]
    num = [C @ N @ B]
    for k in range(1, n + 1):
        AN = A @ N
        ck = -np.trace(AN) / k
        den.append(ck)
        N = AN + ck * np.eye(n)
        if k < n:
            num.append(C @ N @ B)
    den = np.array(den)
    num = np.r_[0.0, num] + D * den
    return num, den


class PIDLoops:
    """The closed loops of a SISO plant under a controller structure, and their objectives.

    Parameters
    ----------
    plant : control.StateSpace or control.TransferFunction
        Strictly proper continuous SISO plant (without its delay).
    controller : str
        A key of :data:`scmpaper.control.controllers.STRUCTURES`.
    t_final : float
        Horizon of the step response (s).
    omega : ndarray
        Frequency grid of the margins (rad/s), see :func:`frequency_range`.
    delay : float
        Input delay tau >= 0 (s): CTA states in the time domain, exact in the frequency one.
    filter_N : float
        Derivative filter cut-off N (rad/s) of "pidf".
    cta_order, cta_scheme : int, str
        The CTA of the delay (:func:`scmpaper.control.delay.cta_input_delay_matrices`).
    n_samples : int
        Samples of the response for the sampled objectives.
    overshoot : {"clipped", "signed"}
        Convention of M_p.

    Attributes
    ----------
    n_states : int
        States of each closed loop (plant, CTA states, controller).
    """

    def __init__(self, plant: control.StateSpace | control.TransferFunction, controller: str,
                 t_final: float, omega: np.ndarray, *, delay: float = 0.0,
                 filter_N: float = 10.0, cta_order: int = 16, cta_scheme: str = "chebyshev",
                 n_samples: int = 2001, overshoot: str = "clipped") -> None:
        self.controller, self.t_final, self.delay = controller, float(t_final), float(delay)
        self.filter_N, self.n_samples = float(filter_N), int(n_samples)
        self.overshoot = check_overshoot(overshoot)
        self.omega = np.asarray(omega, dtype=float)
        self.plant = siso_matrices(plant)  # (A, B, C, D) without the delay
        A, B, C, D = self.plant
        if self.delay > 0:
            Abar, Bbar, _ = cta_input_delay_matrices(A, B, self.delay, cta_order,
                                                     scheme=cta_scheme)
            Cbar = np.zeros(Abar.shape[0])
            Cbar[:A.shape[0]] = C
            self.loop_plant = (Abar, Bbar[:, 0], Cbar, D)
        else:
            self.loop_plant = self.plant
        self._system = None
        self._kernel_data = None
        # validates the plant against the structure now
        q = len(STRUCTURES[controller][0])
        self.closed_loop(np.zeros((0, q)))
        self.n_states = self.closed_loop(np.ones((1, q))).A.shape[1]

    def __getstate__(self) -> dict:
        # python-control systems hold local lambdas and do not pickle: rebuilt on first use
        state = self.__dict__.copy()
        state["_system"] = state["_kernel_data"] = None
        return state

    # -- the loops ---------------------------------------------------------------------
    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        """Closed loops of the designs X (n, q): plant state, CTA states, controller states.

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Designs, in the order of the structure's variables.

        Returns
        -------
        ClosedLoop
        """
        if self._system is None:
            A, B, C, D = self.loop_plant
            self._system = control.ss(A, B[:, None], C[None], D)
        return controller_closed_loop(self._system, X, self.controller, filter_N=self.filter_N)

    def plant_response(self, omega: np.ndarray) -> np.ndarray:
        """``P(j omega) exp(-j omega tau)`` of the plant with its exact delay, shape (m,).

        Parameters
        ----------
        omega : array_like, shape (m,)
            Frequencies (rad/s).

        Returns
        -------
        ndarray of complex, shape (m,)
        """
        A, B, C, D = self.plant
        w = np.asarray(omega, dtype=float)
        s = 1j * w
        M = s[:, None, None] * np.eye(A.shape[0]) - A
        x = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (w.size,) +
                                               B.shape)[:, :, None])[:, :, 0]
        return (x @ C + D) * np.exp(-s * self.delay)

    def loop_response(self, X: np.ndarray, omega: np.ndarray, *,
                      pointwise: bool = False) -> np.ndarray:
        """``L(j omega) = C(j omega) P(j omega) e^{-j omega tau}``, (n, m) or (n,) pointwise.

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Designs.
        omega : array_like, shape (m,)
            Frequencies (rad/s); m = n with ``pointwise=True``.
        pointwise : bool
            Pair design ``X[i]`` with frequency ``omega[i]``.

        Returns
        -------
        ndarray of complex
        """
        w = np.asarray(omega, dtype=float)
        Cw = controller_response(self.controller, X, 1j * w, self.filter_N,
                                 pointwise=pointwise)
        P = self.plant_response(w)
        return Cw * (P if pointwise else P[None, :])

    # -- the objectives ----------------------------------------------------------------
    def objectives(self, X: np.ndarray, names: Sequence[str], *,
                   backend: str | None = None) -> np.ndarray:
        """Objectives `names` of the designs X, (n, len(names)); +inf infeasible, NaN failed.

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Designs, finite (checked by the caller).
        names : sequence of str
            Names of :data:`scmpaper.control.objectives.REGISTRY`.
        backend : {"compiled", "numpy"}, optional
            Implementation; None for :func:`scmpaper._backend.default_backend`.

        Returns
        -------
        ndarray, shape (n, len(names))
        """
        names = tuple(names)
        backend = check_backend(backend)
        if backend == "numpy" or self.n_states > _kernel_order():
            return self._families(X, names, backend)
        return self._compiled(X, names)

    def _families(self, X: np.ndarray, names: tuple[str, ...], backend: str) -> np.ndarray:
        """The closed loops of the batch, then each family of objectives on its own."""
        loops = self.closed_loop(X)
        built = loops.finite()
        if not built.all():
            F = np.full((X.shape[0], len(names)), np.nan)
            if built.any():
                F[built] = self._families(X[built], names, backend)
            return F
        parts = obj.continuous_time_objectives(loops, names, t_final=self.t_final,
                                               n_samples=self.n_samples,
                                               overshoot=self.overshoot, backend=backend)
        if any(nm in FREQUENCY for nm in names):
            parts.update(self._frequency(X, loops, names, backend))
        return obj.assemble(X.shape[0], names, parts)

    def _frequency(self, X: np.ndarray, loops: ClosedLoop, names: tuple[str, ...],
                   backend: str) -> dict[str, np.ndarray]:
        """The frequency family (stability and pole frequencies from LAPACK)."""
        lam = continuous.eigenvalues(loops.A)
        stable, cand = continuous.stable_poles(lam), np.abs(lam.imag)
        if backend == "numpy":
            return obj.frequency_objectives(
                lambda rows, w: self.loop_response(X[rows], w, pointwise=True),
                lambda w: self.loop_response(X, w), names, stable, self.omega, cand)
        from . import frequency_kernel as kf

        need = np.array([nm in names for nm in FREQUENCY], dtype=np.int8)
        out = self._frequency_kernel(X, cand, kf.N_FREQUENCY, need, stable)
        return {nm: out[:, FREQUENCY.index(nm)] for nm in names if nm in FREQUENCY}

    def _frequency_kernel(self, X: np.ndarray, cand: np.ndarray, width: int,
                          need: np.ndarray | None = None,
                          stable: np.ndarray | None = None) -> np.ndarray:
        """:func:`.frequency_kernel.frequency_kernel` (objectives `need` of the `stable`
        rows) or, without `need`, :func:`.frequency_kernel.margins_kernel`, on blocks."""
        from . import frequency_kernel as kf

        data = self._data()
        out = np.empty((X.shape[0], width))
        X = np.require(X, float, ["C", "W"])
        cand = np.ascontiguousarray(cand)
        grid = (data["lc"], self.omega, data["lw"], data["Gr"], data["Gi"])

        def run(b: slice) -> None:
            scratch = np.empty((2, self.omega.size))
            if need is None:
                kf.margins_kernel(kf.CONTINUOUS_PID, X[b], *grid, cand[b], out[b], scratch)
            else:
                kf.frequency_kernel(kf.CONTINUOUS_PID, X[b], *grid, need,
                                    np.ascontiguousarray(stable[b]), cand[b], out[b], scratch)

        run_blocks(run, X.shape[0])
        return out

    def margins(self, X: np.ndarray, *, backend: str | None = None) -> dict[str, np.ndarray]:
        """GM, PM, the crossover frequencies and the sensitivity peak of the designs' loops.

        The dictionary of :func:`scmpaper.control.frequency.margins` (GM and PM as
        python-control's ``stability_margins`` picks them; stability is not checked).

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Designs.
        backend : {"compiled", "numpy"}, optional
            Implementation.

        Returns
        -------
        dict of str to ndarray, shape (n,)
            ``GM``, ``PM`` (deg), ``w_pc``, ``w_gc``, ``M_s``, ``w_s``.
        """
        cand = np.abs(continuous.eigenvalues(self.closed_loop(X).A).imag)
        if check_backend(backend) == "numpy":
            return obj.margins(lambda rows, w: self.loop_response(X[rows], w, pointwise=True),
                               lambda w: self.loop_response(X, w), X.shape[0], self.omega,
                               cand)
        from . import frequency_kernel as kf

        out = self._frequency_kernel(X, cand, kf.N_MARGINS)
        return dict(zip(("GM", "PM", "w_pc", "w_gc", "M_s", "w_s"), out.T, strict=True))

    def _data(self) -> dict[str, np.ndarray]:
        """The kernels' constant arrays, built once (plant tables, weights, codes)."""
        if self._kernel_data is None:
            from .continuous import sampled_kernel as ks
            from .frequency_kernel import LC_POLY

            A, B, C, D = self.plant
            num, den = _transfer_function(A, B, C, D)
            lc = np.zeros(LC_POLY + num.size + den.size)
            lc[:LC_POLY] = [list(STRUCTURES).index(self.controller), self.filter_N,
                            self.delay, num.size, den.size]
            lc[LC_POLY:] = np.r_[num, den]
            G = self.plant_response(self.omega)[None]
            if self.controller not in FILTERED:  # L = sum_j x_j basis_j P: tabulate basis P
                G = controller_basis(self.controller, 1j * self.omega, self.filter_N) * G
            t = np.linspace(0.0, self.t_final, self.n_samples)
            w, v, k_tail = ks.weights(t)
            Ab, Bb, Cb, _ = self.loop_plant
            self._kernel_data = {
                "lc": lc, "lw": np.log(self.omega), "Gr": np.ascontiguousarray(G.real),
                "Gi": np.ascontiguousarray(G.imag), "w": w, "v": v,
                "ic": np.array([list(STRUCTURES).index(self.controller), self.n_samples,
                                k_tail, OVERSHOOTS.index(self.overshoot)], dtype=np.int64),
                "fc": np.array([self.t_final, self.filter_N])}
            d = self._kernel_data
            d["head"] = (*(np.ascontiguousarray(M, dtype=float) for M in (Ab, Bb, Cb, Cb @ Ab)),
                         d["ic"], d["fc"])  # the kernel's arguments before and after the codes
            d["tail"] = (d["w"], d["v"], d["lc"], self.omega, d["lw"], d["Gr"], d["Gi"])
        return self._kernel_data

    def _compiled(self, X: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
        """The kernel of :mod:`.pid_kernel` on blocks of designs; hand-overs by the families.

        Nothing here allocates more than the output: the constants are built once
        (:meth:`_data`), the buffers once per thread (:func:`.kernels.scratch`).
        """
        kernel = _pid_kernel()
        data = self._data()
        need, cols = obj.objective_codes(names)
        if not (X.flags.c_contiguous and X.flags.writeable):
            X = np.require(X, float, ["C", "W"])
        n = X.shape[0]
        out = np.empty((n, len(names)))
        status = np.zeros(n, dtype=np.int8)
        key = ("pid", self.n_states, self.n_samples, self.omega.size)

        def run(b: slice) -> None:
            kernel(X[b], *data["head"], need, cols, *data["tail"], out[b], status[b],
                   *scratch(key, self._scratch))

        if n == 1:  # one design: no blocks, no reductions
            kernel(X, *data["head"], need, cols, *data["tail"], out, status,
                   *scratch(key, self._scratch))
            if status[0]:
                out[:] = self._families(X, names, "compiled")
            return out
        run_blocks(run, n)
        if status.any():
            rest = np.flatnonzero(status)
            out[rest] = self._families(X[rest], names, "compiled")
        return out

    def _scratch(self) -> tuple[np.ndarray, ...]:
        """One thread's buffers for :func:`.pid_kernel.pid_objectives`."""
        from . import controllers_kernel, frequency_kernel, objectives_kernel
        from .continuous import exact_kernel, modal_kernel, sampled_kernel

        S = self.n_states
        return (np.zeros((S, S)), np.zeros((controllers_kernel.VEC_ROWS, S)),
                *modal_kernel.workspace(S), *exact_kernel.workspace(S),
                *sampled_kernel.workspace(S, self.n_samples),
                np.zeros((frequency_kernel.FL_ROWS, max(S, self.omega.size))),
                np.zeros(objectives_kernel.N_OBJECTIVES))


def _kernel_order() -> int:
    from .polyroots import S_MAX  # numba is imported on first use only

    return S_MAX


@functools.cache
def _pid_kernel():
    """:func:`.pid_kernel.pid_objectives`, imported (with numba) on first use only."""
    from .pid_kernel import pid_objectives

    return pid_objectives


def warm_up() -> None:
    """Compile (or load from the cache) every compiled path of :class:`PIDLoops`.

    The one-pass kernel, the families' kernels that take the rows it hands back (and
    loops above its order: LAPACK's modes, here a plant with the CTA of a delay) and the
    margins.
    """
    names = tuple(obj.REGISTRY)
    X = np.array([[1.0, 1.0, 0.1]] * 2)
    for delay in (0.0, 0.1):
        loops = PIDLoops(control.tf([1.0], [1.0, 2.0, 4.0]), "pidf", 5.0,
                         np.logspace(-2, 3, 64), n_samples=101, delay=delay, cta_order=6)
        loops.objectives(X, names, backend="compiled")
        loops._families(X, names, "compiled")
        loops.margins(X, backend="compiled")


__all__ = ["PIDLoops", "SAMPLED", "frequency_range"]
