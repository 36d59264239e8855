"""PID-type gains of a continuous SISO plant: the Sect. 4.2 problem and its generalisation.

:class:`PIDProblem` designs the gains of a controller structure of
:data:`scmpaper.control.controllers.STRUCTURES` for any strictly proper continuous SISO
plant, optionally with an input delay (CTA states in the time domain, the exact
``exp(-j omega tau)`` in the frequency domain).
:func:`scmpaper.problems.builders.pid_problem` fills in the variable names;
:func:`scmpaper.paper.instances.pid_oscillator` is the paper's instance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import control
import numpy as np

from .._checks import MAX_COUNT, as_designs, positive, whole_number
from ..cellmapping.memory import EvaluationMemory, check_memory, evaluation_budget
from ..control import continuous
from ..control import objectives as obj
from ..control.controllers import FILTERED, STRUCTURES, ClosedLoop, check_structure, siso_matrices
from ..control.overshoot import check as check_overshoot
from ..control.pid_loops import PIDLoops, frequency_range
from .base import Problem, StepResponse

#: The longest horizon accepted, in units of the slowest time scale ``1 / |lambda|`` of the
#: plant's modes, its delay and the controller's filter: the exact objectives resolve times
#: to 1e-12 t_final (:mod:`scmpaper.control.continuous.exact`). On the DC motor of
#: ``examples/dc_motor.toml`` (slowest pole 2.2 / s) the numpy and compiled e_IAE of 200
#: designs agree to 3e-9 at 10^4 s and 3e-7 at 10^6 s, to 3e-5 only at 10^8 s and to 0.3 at
#: 10^12 s, where the exact value is off by 5e-5 (issue 23).
MAX_SPAN = 1e6


class _Matrices(NamedTuple):
    """A state-space system's matrices, the pickled form of a python-control system."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray


@dataclass
class PIDProblem(Problem):
    """Gains of a PID-type controller for a continuous SISO plant, optionally delayed.

    The design variables are those of the controller structure
    (:data:`scmpaper.control.controllers.STRUCTURES`): ``[kp, ki, kd]`` for "pid" (law (24),
    the default), "pid_error" and "pidf", ``[kp, ki]`` for "pi", ``[kp, kd]`` for "pd", and
    with the filter time constant and set-point weights as variables ``[kp, ki, kd, T_f]``
    ("pidf_t"), ``[kp, ki, kd, T_f, b]`` ("pidf_tb") and ``[kp, ki, kd, T_f, b, c]``
    ("pidf_tbc").
    The objectives are any of :data:`scmpaper.control.objectives.REGISTRY` of the unit step
    response on ``[0, t_final]`` and of the loop ``L = C P e^{-s delay}``; t_p, M_p and
    e_IAE come from the closed-form response (exact peak and exact integral, see
    :func:`scmpaper.control.continuous.step_objectives`).

    Attributes
    ----------
    name, variable_names, bounds, divisions, refine, objective_names, backend, region, max_memory
        See :class:`Problem`; ``variable_names`` are those of the controller structure.
    plant : control.StateSpace or control.TransferFunction
        Strictly proper continuous SISO plant (without the delay).
    t_final : float
        Horizon ``T_ss`` of the step response (s), at most :data:`MAX_SPAN` times the
        slowest time scale of the plant, its delay and the controller's filter.
    controller : str
        Controller structure (default "pid", eq. (24)).
    delay : float
        Input delay tau >= 0 (s). The time-domain objectives and the poles use the CTA
        (4)-(5) of the delay with ``cta_order`` nodes of scheme ``cta_scheme``
        (:func:`scmpaper.control.delay.cta_input_delay_matrices`); the frequency-domain ones
        use ``exp(-j omega tau)`` exactly.
    filter_N : float
        Derivative filter cut-off N (rad/s) of "pidf".
    cta_order : int
        Number N of mesh intervals of the CTA of the delay (N extra states); used only
        when ``delay > 0``.
    cta_scheme : {"chebyshev", "upwind1", "upwind2"}
        Interpolation scheme of the CTA, see :mod:`scmpaper.control.delay.cta`.
    n_samples : int
        Samples of the dense response for the sampled objectives (ISE, ITAE, t_r, t_s,
        u_max), see :mod:`scmpaper.control.objectives`. Its upper limit, like that of
        ``cta_order``, is the memory of one design (:meth:`evaluation_memory`) within
        ``max_memory``, checked when the problem is built.
    frequencies : tuple (w_lo, w_hi, per_decade), optional
        Frequency grid of the margins; default from the plant's poles and zeros.
    overshoot : {"clipped", "signed"}
        Convention of M_p (:mod:`scmpaper.control.overshoot`).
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
    overshoot: str = "clipped"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_structure(self.controller)
        check_overshoot(self.overshoot)
        names = STRUCTURES[self.controller][0]
        if self.n_var != len(names):
            raise ValueError(f"bounds must have {len(names)} rows {list(names)} for controller "
                             f"{self.controller!r}; got {self.n_var}")
        if self.plant is None:
            raise ValueError("plant must be given")
        if self.controller in FILTERED and not self.bounds[3, 0] > 0:
            raise ValueError(f"bounds[3] (T_f, the derivative filter's time constant) must be "
                             f"> 0; got [{self.bounds[3, 0]:g}, {self.bounds[3, 1]:g}]")
        self.t_final = positive(self.t_final, "t_final")
        self.delay = positive(self.delay, "delay", allow_zero=True)
        self.filter_N = positive(self.filter_N, "filter_N")
        self.n_samples = whole_number(self.n_samples, "n_samples", minimum=3)
        if "u_max" in self.objective_names and self.controller == "pid_error":
            raise ValueError("objective_names: u_max is infinite for controller 'pid_error' "
                             "(a step on an unfiltered derivative of the error is an "
                             "impulse); use 'pidf' or 'pid'")
        self._A = siso_matrices(self.plant)[0]  # a plant that is not one says so
        if self.delay > 0:
            n_cta = whole_number(self.cta_order, "cta_order")
            s = self._A.shape[0] + n_cta + 2  # plant, CTA and controller states, at least
            # before the matrices exist: one design holds its 64 grid points of s x s at least
            check_memory(4 * 64 * 8 * s * s, evaluation_budget(self.max_memory),
                         f"cta_order: evaluating one design ({s:,} states with cta_order = "
                         f"{n_cta:,})", "use a smaller cta_order or a larger max_memory")
        self.omega = obj.log_grid(*self._frequency_range())
        span = self.t_final * self._slowest_rate()
        if span > MAX_SPAN:
            raise ValueError(f"t_final: {self.t_final:g} s is {span:.3g} times the slowest time "
                             f"scale of the plant and controller; the objectives resolve "
                             f"times to 1e-12 t_final, so at most {MAX_SPAN:g} of them "
                             f"({self.t_final * MAX_SPAN / span:.3g} s) are accepted")
        sampled = [nm for nm in self.objective_names if nm in obj.SAMPLED]
        if sampled and self.n_samples < self.min_samples():
            raise ValueError(f"n_samples must be at least {self.min_samples():,} for {sampled} "
                             f"on [0, {self.t_final:g}] s (4 samples per fastest time "
                             f"constant of the plant, filter and delay); got "
                             f"{self.n_samples:,}")
        # the control half's loops; the structure checked against the plant here
        self.loops = PIDLoops(self.plant, self.controller, self.t_final, self.omega,
                              delay=self.delay, filter_N=self.filter_N,
                              cta_order=self.cta_order, cta_scheme=self.cta_scheme,
                              n_samples=self.n_samples, overshoot=self.overshoot)
        self._n_states = self.loops.n_states
        self._grid_points = self._exact_grid_points()
        self.chunk_rows()  # one design must fit in max_memory: refused now, not in a solve

    def _exact_grid_points(self) -> int:
        """Points of the exact objectives' time grid per design, estimated from above.

        The grid's step follows the fastest mode (a quarter of its half period, one time
        constant; :mod:`scmpaper.control.continuous.exact`). The fastest modes of a loop
        are those of the plant with its CTA states and of the controller's filter, which
        feedback moves little (measured within 1.5 times on the CTA loops); twice that
        is allowed.
        """
        lam = list(np.linalg.eigvals(self.loops.loop_plant[0]))
        if self.controller == "pidf":
            lam.append(-self.filter_N)
        if self.controller in FILTERED:
            lam.append(-1.0 / self.bounds[3, 0])
        lam = np.asarray(lam, dtype=complex)
        rate = np.max(np.maximum(4.0 * np.abs(lam.imag) / np.pi, np.abs(lam.real)),
                      initial=1.0 / self.t_final)
        return int(min(2**20, max(64.0, 2.0 * np.ceil(self.t_final * rate)))) + \
            self._n_states + 2

    def evaluation_memory(self) -> EvaluationMemory:
        """Working set of :meth:`evaluate` per design: responses, time grids, matrices.

        Measured peaks per design (``bench/bench_evaluation_memory.py``: the DC motor of
        ``examples/dc_motor.toml`` and its delayed variants) are at most 56 bytes per
        sample of the sampled objectives (y, u and their temporaries), 42 bytes per
        frequency of the margins, 3 KiB for the exact step objectives of a loop without
        delay and, on a delayed loop (whose CTA modes are nearly defective, so the exact
        objectives and the sampled response come from matrix exponentials), 1.6 to 2
        matrices of ``(s + 2)^2`` floats per point of the time grid or per sample. The
        estimate allows 72 bytes a sample, 64 a frequency, 2 complex numbers per state
        and grid point of a modal loop and 4 such matrices a point of a delayed one; a
        call holds besides the exponentials of one design's modes at every sample (16
        bytes a state and sample, twice) and 1 MiB of buffers. It was 1.3 to 100 times
        the measured peak in every case of the benchmark.

        Returns
        -------
        EvaluationMemory
        """
        s, names = self._n_states, self.objective_names
        exponential = 4 * 8 * (s + 2) ** 2 if self.delay > 0 else 0
        parts = {"states": 8 * (8 * s * s + 32 * s) + 2048}
        if set(names) & set(obj.EXACT):
            point = exponential or 2 * 16 * s  # modal: complex terms per state
            parts["cta_order" if self.delay > 0 else "grid"] = self._grid_points * point
        if set(names) & set(obj.SAMPLED):
            parts["n_samples"] = self.n_samples * (72 + exponential)
        if any(obj.REGISTRY[nm].domain == "frequency" for nm in names):
            parts["omega"] = 64 * self.omega.size
        dominant = max(parts, key=parts.get)
        what = (f"{s} states" + (f" with cta_order = {self.cta_order}" if self.delay else "")
                + (f", {self.n_samples:,} samples" if "n_samples" in parts else "")
                + (f", {self._grid_points:,} grid points" if dominant in ("grid", "cta_order")
                   else ""))
        # a call's own: buffers, and the exponentials of one design's modes at every sample
        fixed = 2**20 + (2 * 16 * s * self.n_samples if "n_samples" in parts else 0)
        return EvaluationMemory(fixed, sum(parts.values()), what,
                                dominant if dominant in ("cta_order", "n_samples") else "")

    def _rates(self, fastest: bool) -> list[float]:
        """Rates (1/s) of the plant's modes, its filter and its delay: those of the box's
        fastest filter and a tenth of the delay, or of its slowest filter and the delay."""
        lam = np.abs(np.linalg.eigvals(self._A))
        rates = [float(r) for r in lam[lam > 1e-12]]
        if self.controller == "pidf":
            rates.append(self.filter_N)
        if self.controller in FILTERED:
            rates.append(1.0 / self.bounds[3, 0 if fastest else 1])
        if self.delay > 0:
            rates.append((10.0 if fastest else 1.0) / self.delay)
        return rates

    def _slowest_rate(self) -> float:
        """The slowest rate of :meth:`_rates`; 0 for integrators alone (no time scale)."""
        return min(self._rates(fastest=False), default=0.0)

    def min_samples(self) -> int:
        """Fewest samples the sampled objectives need on ``[0, t_final]``.

        At least 101, and 4 samples per fastest time constant: of the plant's poles, of the
        derivative filter (``1 / filter_N``, structure "pidf"; the smallest ``T_f`` of the box
        for the structures with ``T_f`` as a variable) and of the delay
        (``delay / 10``); the closed loop of a high-gain design can be faster still, so this
        is a floor, not a guarantee of accuracy.

        Returns
        -------
        int
        """
        need = 4.0 * self.t_final * max(self._rates(fastest=True), default=0.0) + 1.0
        return int(min(max(101.0, np.ceil(need)), MAX_COUNT))

    def __getstate__(self) -> dict:
        # python-control systems hold local lambdas and do not pickle; send the plant's
        # matrices instead, so that a problem can go to a process pool or a Dask worker
        state = self.__dict__.copy()
        sys = state["plant"]
        if isinstance(sys, control.TransferFunction):
            sys = control.tf2ss(sys)
        state["plant"] = _Matrices(*(np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D)))
        return state

    def __setstate__(self, state: dict) -> None:
        state["plant"] = control.ss(*state["plant"])
        self.__dict__.update(state)

    def _frequency_range(self) -> tuple[float, float, int]:
        if self.frequencies is not None:
            lo, hi, per = self.frequencies
            return float(lo), float(hi), whole_number(per, "frequencies[2]")
        T_f = tuple(self.bounds[3]) if self.controller in FILTERED else None
        return frequency_range(self.plant, self.t_final, controller=self.controller,
                               filter_N=self.filter_N, delay=self.delay, T_f=T_f)

    def closed_loop(self, X: np.ndarray) -> ClosedLoop:
        """Closed loops of the gains X (n, q) with the plant (and its CTA delay states).

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Gains, in the order of ``variable_names``.

        Returns
        -------
        ClosedLoop
            Continuous-time; the state is the plant's, then the CTA states of the delay,
            then the controller's (see
            :func:`scmpaper.control.controllers.controller_closed_loop`).
        """
        return self.loops.closed_loop(X)

    def _evaluate_batch(self, X: np.ndarray) -> np.ndarray:
        return self.loops.objectives(X, self.objective_names, backend=self.backend)

    def plant_response(self, omega: np.ndarray) -> np.ndarray:
        """Frequency response ``P(j omega)`` of the plant with its delay, shape (m,).

        Parameters
        ----------
        omega : array_like, shape (m,)
            Frequencies (rad/s).

        Returns
        -------
        ndarray of complex, shape (m,)
            ``P(j omega) exp(-j omega tau)``, the delay exact (not its CTA).
        """
        return self.loops.plant_response(omega)

    def loop_response(self, X: np.ndarray, omega: np.ndarray, *,
                      pointwise: bool = False) -> np.ndarray:
        """Loop transfer ``L(j omega) = C(j omega) P(j omega) e^{-j omega tau}``.

        With ``pointwise=False`` every design on every frequency, shape (n, m); with
        ``pointwise=True`` design ``X[i]`` at ``omega[i]``, shape (n,).

        Parameters
        ----------
        X : ndarray, shape (n, q)
            Gains, in the order of ``variable_names``.
        omega : array_like, shape (m,)
            Frequencies (rad/s); m = n with ``pointwise=True``.
        pointwise : bool
            Pair design ``X[i]`` with frequency ``omega[i]`` instead of taking every pair.

        Returns
        -------
        ndarray of complex, shape (n, m) or (n,)
        """
        return self.loops.loop_response(X, omega, pointwise=pointwise)

    def responses(self, X: np.ndarray, *, n_points: int | None = None) -> StepResponse:
        """Closed-form step responses of a batch of designs on ``[0, t_final]``.

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs.
        n_points : int, optional
            Points of the uniform time grid (default 2001).

        Returns
        -------
        StepResponse
            ``t`` (m,), ``y`` and ``u`` of shape (n, m).
        """
        n_points = 2001 if n_points is None else whole_number(n_points, "n_points", minimum=2)
        loops = self.closed_loop(as_designs(X, self.n_var))
        t = np.linspace(0.0, self.t_final, n_points)
        y = continuous.step_response(loops.A, loops.B, loops.C, loops.D, t)
        u = continuous.step_response(loops.A, loops.B, loops.Cu, loops.Du, t)
        return StepResponse(t, y, u)


__all__ = ["PIDProblem"]
