"""Exact responses of input-delay systems by the method of steps, and models checked against them.

:func:`simulate_delayed_feedback` and :func:`simulate_delayed_input` are the references;
:func:`extended_step_response` is the step response of a CTA or Pade model and
:func:`sampled_model_error` the error of a discrete delay model at its samples.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from ..._checks import positive
from ._checks import _columns, _square

__all__ = ["extended_step_response", "held_input", "sampled_model_error",
           "simulate_delayed_feedback", "simulate_delayed_input"]


def simulate_delayed_feedback(A: ArrayLike, B: ArrayLike, E: ArrayLike, Kx: ArrayLike,
                              tau: float, t: ArrayLike, r: float = 1.0, *,
                              rtol: float = 1e-10, atol: float = 1e-12) -> np.ndarray:
    """Exact response of ``x' = A x + B u(t - tau) + E r``, ``u = -Kx x``, from rest (reference).

    Method of steps: on each interval ``[j tau, (j + 1) tau]`` the delayed input
    is known from the previous interval's dense solution, so the delay
    equation is an ODE there. ``u(t) = 0`` for ``t < 0``. A deliberately plain
    loop over delay intervals, used as the exact reference for CTA and Pade.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, 1) or (n,)
    E : array_like, shape (n,) or (n, 1)
        Reference input matrix.
    Kx : array_like, shape (1, n) or (n,)
    tau : float
        Delay, > 0.
    t : array_like, shape (n_t,)
        Increasing output times from 0.
    r : float
        Step height of the reference.
    rtol, atol : float
        Relative and absolute tolerances of the DOP853 integrator (``solve_ivp``).

    Returns
    -------
    ndarray, shape (n_t, n)
        The state at the times t.
    """
    A = _square(A, "A")
    n = A.shape[0]
    b = _columns(B, n, "B")[:, 0]
    e = _columns(E, n, "E")[:, 0]
    k = np.asarray(Kx, dtype=float).ravel()
    if k.size != n:
        raise ValueError(f"Kx must have {n} entries; got shape {np.shape(Kx)}")
    tau = positive(tau, "tau")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or t[0] < 0 or np.any(np.diff(t) < 0):
        raise ValueError("t must be a non-empty increasing 1-D array of times >= 0")
    out = np.empty((t.size, n))
    x0 = np.zeros(n)
    prev = None  # dense solution on the previous interval
    j = 0
    while j * tau <= t[-1]:
        t0, t1 = j * tau, (j + 1) * tau

        def rhs(s, x, prev=prev, t0=t0):
            ud = 0.0 if prev is None else -k @ prev(min(max(s - tau, t0 - tau), t0))
            return A @ x + b * ud + e * r

        sol = solve_ivp(rhs, (t0, t1), x0, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        sel = (t >= t0) & (t <= t1)
        out[sel] = sol.sol(t[sel]).T
        x0, prev = sol.y[:, -1], sol.sol
        j += 1
    return out


def simulate_delayed_input(A: ArrayLike, B: ArrayLike, E: ArrayLike, u: Callable[[float], float],
                           tau: float, t: ArrayLike, r: float = 1.0, *,
                           breaks: ArrayLike = (), rtol: float = 1e-11, atol: float = 1e-13
                           ) -> np.ndarray:
    """Exact response of ``x' = A x + B u(t - tau) + E r`` to a given input, from rest (reference).

    The delayed input is evaluated directly, ``u(t - tau)``, in continuous time
    (no hold, no extra states); the integration restarts at every jump of the
    delayed input so the adaptive integrator never steps across one. A plain
    loop over the pieces, meant as a reference for checks.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, 1) or (n,)
    E : array_like, shape (n,) or (n, 1)
    u : callable
        ``u(t)`` for scalar t; it should return 0 for t < 0 (rest).
    tau : float
        Delay, >= 0.
    t : array_like, shape (n_t,)
        Increasing output times from 0.
    r : float
        Constant reference.
    breaks : array_like
        Times where u jumps (for example the sample instants of a held input).
    rtol, atol : float
        Relative and absolute tolerances of the DOP853 integrator (``solve_ivp``).

    Returns
    -------
    ndarray, shape (n_t, n)
    """
    A = _square(A, "A")
    n = A.shape[0]
    b = _columns(B, n, "B")[:, 0]
    e = _columns(E, n, "E")[:, 0]
    tau = positive(tau, "tau", allow_zero=True)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or t[0] < 0 or np.any(np.diff(t) < 0):
        raise ValueError("t must be a non-empty increasing 1-D array of times >= 0")
    if not callable(u):
        raise ValueError(f"u must be a callable u(t); got {type(u).__name__}")
    cuts = np.asarray(breaks, dtype=float).ravel() + tau
    edges = np.unique(np.r_[0.0, cuts[(cuts > 0) & (cuts < t[-1])], t[-1]])
    out = np.empty((t.size, n))
    x0 = np.zeros(n)

    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        # evaluate u strictly inside the piece, never on the far side of a jump
        pad = 1e-9 * (hi - lo)

        def rhs(s, x, lo=lo, hi=hi, pad=pad):
            return A @ x + b * u(min(max(s, lo + pad), hi - pad) - tau) + e * r

        sol = solve_ivp(rhs, (lo, hi), x0, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        sel = (t >= lo) & (t <= hi)
        out[sel] = sol.sol(t[sel]).T
        x0 = sol.y[:, -1]
    if edges.size == 1:  # t is all zeros
        out[:] = 0.0
    return out


def held_input(u: ArrayLike, dt: float) -> Callable[[float], float]:
    """The zero-order-hold signal of the samples `u`: ``u[k]`` on ``[k dt, (k+1) dt)``.

    Parameters
    ----------
    u : array_like, shape (m,)
        Held values; the last one is held after ``(m - 1) dt``.
    dt : float
        Sample time, > 0.

    Returns
    -------
    callable
        ``u(t)`` for scalar t, 0 before t = 0 (rest).
    """
    samples = np.asarray(u, dtype=float).ravel()
    dt = positive(dt, "dt")

    def signal(s: float) -> float:
        if s < 0:
            return 0.0
        return float(samples[min(int(np.floor(s / dt + 1e-9)), samples.size - 1)])

    return signal


def sampled_model_error(Az: ArrayLike, Bz: ArrayLike, Ez: ArrayLike, A: ArrayLike,
                        B: ArrayLike, E: ArrayLike, u: ArrayLike, dt: float,
                        tau: float, r: float = 1.0) -> float:
    """Largest error at the samples of a discrete delay model driven by a held input.

    The discrete model ``z(k+1) = Az z(k) + Bz u(k) + Ez r`` (its first n states are the
    plant state, for example the shift register (19)-(20), or the CTA discretised with a
    zero-order hold) is compared at ``t = k dt`` with the exact response of the
    continuous delayed plant ``x' = A x + B u(t - tau) + E r`` to the same held input
    (:func:`simulate_delayed_input`, no extra states).

    Parameters
    ----------
    Az, Bz, Ez : array_like
        The discrete model, shapes (S, S), (S, 1), (S, 1), with S >= n.
    A, B, E : array_like
        The continuous plant, shapes (n, n), (n, 1), (n, 1).
    u : array_like, shape (m,)
        Held input samples u(0), ..., u(m - 1).
    dt : float
        Sample time.
    tau : float
        The plant's true delay (s).
    r : float
        Constant reference.

    Returns
    -------
    float
        ``max_k |x_model(k) - x_exact(k dt)|`` over the plant states.
    """
    import control

    A = _square(A, "A")
    n = A.shape[0]
    Az = _square(Az, "Az")
    u = np.asarray(u, dtype=float).ravel()
    t = dt * np.arange(u.size)
    C = np.eye(n, Az.shape[0])
    sysd = control.ss(Az, np.hstack([_columns(Bz, Az.shape[0], "Bz"),
                                     _columns(Ez, Az.shape[0], "Ez")]), C, 0, dt)
    xd = control.forced_response(sysd, t, np.vstack([u, np.full_like(u, r)])).outputs
    xc = simulate_delayed_input(A, B, E, held_input(u, dt), tau, t, r, breaks=t)
    return float(np.abs(np.atleast_2d(xd).T - xc).max())


def extended_step_response(Abar: ArrayLike, Bbar: ArrayLike, Ebar: ArrayLike,
                           Kx: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Unit step response of the first plant state of an extended (CTA or Pade) model.

    The model ``z' = Abar z + Bbar u + Ebar r`` is closed by ``u = -Kx x`` on the plant
    states (:func:`scmpaper.control.delay.cta.extended_feedback`) and driven from rest by
    ``r = 1``; python-control computes the response.

    Parameters
    ----------
    Abar, Bbar, Ebar : array_like
        The extended model, shapes (S, S), (S, 1), (S, 1).
    Kx : array_like, shape (1, n)
        Gains on the plant states.
    t : array_like, shape (m,)
        Times.

    Returns
    -------
    ndarray, shape (m,)
    """
    import control

    from .cta import extended_feedback

    Acl = extended_feedback(Abar, Bbar, Kx)
    sys = control.ss(Acl, Ebar, np.eye(1, Acl.shape[0]), 0)
    return np.asarray(control.step_response(sys, np.asarray(t, dtype=float)).outputs)
