"""Exact references for the PI loop of the delayed first order plant (17)-(18).

The quasi-polynomial of the closed loop, its roots by Newton refinement, and
the D-subdivision boundary of the stable set in the (kp, ki) plane.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from ..._checks import positive, whole_number
from .cta import cta_input_delay_matrices, extended_feedback
from .roots import CharFn, refine_roots

__all__ = [
    "pi_foptd_quasipolynomial",
    "pi_foptd_exact_roots",
    "pi_foptd_d_curve",
    "pi_foptd_omega1",
    "pi_foptd_boundary",
    "pi_foptd_is_stable",
]


def pi_foptd_quasipolynomial(K: float, T: float, tau: float, kp: float, ki: float
                             ) -> tuple[CharFn, CharFn]:
    """Quasi-polynomial of the plant (17)-(18) under PI control ``u = -kp x1 - ki x2``.

    With ``x1' = -x1 / T + (K / T) u(t - tau)`` and ``x2' = x1 - r`` the closed
    loop has the characteristic function
    ``p(s) = s (T s + 1) + K e^{-s tau} (kp s + ki)``
    (T times ``det(s I - A + B [kp, ki] e^{-s tau})``).

    Parameters
    ----------
    K, T, tau : float
        Plant gain, time constant (> 0) and delay (>= 0).
    kp, ki : float
        PI gains on x1 and on the integral state x2.

    Returns
    -------
    p, dp : callable
        ``p(s)`` and ``p'(s)`` elementwise on complex arrays.

    References
    ----------
    Hernández et al. (2013), eqs. (17)-(18).
    """
    T = positive(T, "T")
    tau = positive(tau, "tau", allow_zero=True)
    K, kp, ki = float(K), float(kp), float(ki)

    def p(s):
        s = np.asarray(s, dtype=complex)
        return s * (T * s + 1.0) + K * np.exp(-s * tau) * (kp * s + ki)

    def dp(s):
        s = np.asarray(s, dtype=complex)
        e = np.exp(-s * tau)
        return 2.0 * T * s + 1.0 + K * e * (kp - tau * (kp * s + ki))

    return p, dp


def pi_foptd_exact_roots(K: float, T: float, tau: float, kp: float, ki: float, *,
                         guesses: ArrayLike | None = None, N_seed: int = 24) -> np.ndarray:
    """Exact rightmost roots of the PI loop of (17)-(18), by Newton on the quasi-polynomial.

    Parameters
    ----------
    K, T, tau, kp, ki : float
        See :func:`pi_foptd_quasipolynomial`; tau > 0.
    guesses : array_like of complex, optional
        Starting points. Default: the eigenvalues of the Chebyshev CTA with
        ``N_seed`` intervals (accurate to many digits for the rightmost roots,
        so Newton only polishes them).
    N_seed : int
        Mesh of the default seeds.

    Returns
    -------
    ndarray of complex
        Distinct roots (including the conjugates), real part descending.
    """
    p, dp = pi_foptd_quasipolynomial(K, T, tau, kp, ki)
    if guesses is None:
        Abar, Bbar, _ = cta_input_delay_matrices(
            [[-1.0 / T, 0.0], [1.0, 0.0]], [K / T, 0.0], tau, N_seed, scheme="chebyshev")
        guesses = np.linalg.eigvals(extended_feedback(Abar, Bbar, [[kp, ki]]))
    return refine_roots(p, dp, guesses)


def pi_foptd_d_curve(K: float, T: float, tau: float, omega: ArrayLike
                     ) -> tuple[np.ndarray, np.ndarray]:
    """D-subdivision curve of the PI loop of (17)-(18): the gains with a root at ``i omega``.

    Solving ``p(i omega) = 0`` (real and imaginary parts) for the gains gives
    ``kp = (T omega sin(omega tau) - cos(omega tau)) / K`` and
    ``ki = omega (sin(omega tau) + T omega cos(omega tau)) / K``. The real-root
    boundary (a root at ``s = 0``) is ``ki = 0``.

    Parameters
    ----------
    K, T, tau : float
        Plant gain (non-zero), time constant (> 0), delay (>= 0).
    omega : array_like
        Frequencies, rad/s.

    Returns
    -------
    kp, ki : ndarray
        Same shape as omega.
    """
    K = float(K)
    if not np.isfinite(K) or K == 0:
        raise ValueError(f"K must be finite and non-zero; got {K!r}")
    T = positive(T, "T")
    tau = positive(tau, "tau", allow_zero=True)
    w = np.asarray(omega, dtype=float)
    c, s = np.cos(w * tau), np.sin(w * tau)
    return (T * w * s - c) / K, w * (s + T * w * c) / K


def pi_foptd_omega1(T: float, tau: float) -> float:
    """End of the first D-subdivision arc: the first positive root of ``tan(w tau) = -T w``.

    Parameters
    ----------
    T, tau : float
        Time constant and delay, both > 0.

    Returns
    -------
    float
        omega_1 in rad/s, in ``(pi / (2 tau), pi / tau)``.
    """
    T = positive(T, "T")
    tau = positive(tau, "tau")
    # tan(w tau) = -T w has exactly one root with w tau in (pi/2, pi)
    f = lambda w: np.sin(w * tau) + T * w * np.cos(w * tau)  # noqa: E731
    return brentq(f, 0.5 * np.pi / tau * (1 + 1e-12), np.pi / tau, xtol=1e-15)


def pi_foptd_boundary(K: float, T: float, tau: float, n_points: int = 400
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Exact stability boundary of the PI loop of (17)-(18) in the (kp, ki) plane.

    The stable set is bounded by the real-root line ``ki = 0`` and the first
    arc of the D-subdivision curve, ``0 <= omega <= omega_1`` where omega_1 is
    the first positive root of ``sin(omega tau) + T omega cos(omega tau) = 0``
    (the arc meets ``ki = 0`` again). The arc starts at ``(-1/K, 0)``.

    Parameters
    ----------
    K, T, tau : float
        Plant gain (non-zero), time constant (> 0), delay (> 0).
    n_points : int
        Points on the arc.

    Returns
    -------
    kp, ki : ndarray, shape (n_points + 1,)
        A closed polygon: the arc from omega = 0 to omega_1, then back along ki = 0.
    """
    tau = positive(tau, "tau")
    T = positive(T, "T")
    n_points = whole_number(n_points, "n_points", minimum=2)
    w = np.linspace(0.0, pi_foptd_omega1(T, tau), n_points)
    kp, ki = pi_foptd_d_curve(K, T, tau, w)
    ki[-1] = 0.0  # exactly on the real-root line
    return np.r_[kp, kp[0]], np.r_[ki, 0.0]


def pi_foptd_is_stable(K: float, T: float, tau: float, kp: ArrayLike, ki: ArrayLike
                       ) -> np.ndarray:
    """Exact stability of the PI loop of (17)-(18) for a batch of gains (D-subdivision).

    Stable iff ``K ki > 0``, ``-1 < K kp < K kp(omega_1)`` and ``K ki`` lies below
    the first arc at that kp. On the arc ``K kp(omega)`` increases monotonically
    (for T > 0), so the arc frequency of a given kp is found by a vectorised
    bisection.

    Parameters
    ----------
    K, T, tau : float
        Plant gain (non-zero), time constant (> 0), delay (> 0).
    kp, ki : array_like
        Gains (broadcast together).

    Returns
    -------
    ndarray of bool
    """
    tau = positive(tau, "tau")
    T = positive(T, "T")
    K = float(K)
    if not np.isfinite(K) or K == 0:
        raise ValueError(f"K must be finite and non-zero; got {K!r}")
    gp, gi = np.broadcast_arrays(K * np.asarray(kp, dtype=float), K * np.asarray(ki, dtype=float))
    w1 = pi_foptd_omega1(T, tau)
    gp_max = pi_foptd_d_curve(1.0, T, tau, w1)[0]
    inside = (gi > 0) & (gp > -1.0) & (gp < gp_max)
    lo, hi = np.zeros(gp.shape), np.full(gp.shape, w1)
    for _ in range(60):  # bisection on omega, all gains at once
        mid = 0.5 * (lo + hi)
        below = pi_foptd_d_curve(1.0, T, tau, mid)[0] < gp
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    gi_arc = pi_foptd_d_curve(1.0, T, tau, 0.5 * (lo + hi))[1]
    return inside & (gi < gi_arc)
