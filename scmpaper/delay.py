"""Time delays as extra states: continuous time approximation (CTA) and exact references.

Section 2.1 of Hernández et al. (2013) removes the input delay of
``x' = A x + B u(t - tau)`` (3) by the extended state (4)

    z(t) = [x(t), u(t - tau_N), u(t - tau_{N-1}), ..., u(t - tau_1)]

on a mesh ``0 = tau_0 < tau_1 < ... < tau_N = tau``, and an interpolation of
``u(t - theta)`` over the mesh gives the delay-free system (5)
``z' = Abar z + Bbar u``, ``y = Cbar z`` [42, 43].

The interpolation is a semi-discretisation of the transport equation that any
delayed signal obeys: ``v(t, theta) = u(t - theta)`` satisfies
``v_t = -v_theta`` on ``0 <= theta <= tau`` with the inflow value
``v(t, 0) = u(t)``; the delayed input is the outflow ``v(t, tau)``. Replacing
``v_theta`` at the mesh nodes by a differentiation matrix gives the CTA.
Three schemes are provided (argument ``scheme``):

``"upwind1"``
    First order upwind differences on a uniform mesh,
    ``s_i' = (N / tau) (s_{i-1} - s_i)``: a chain of N first order lags whose
    transfer function is ``(1 + s tau / N)^{-N}``. The error of the
    characteristic roots falls like ``1/N``.
``"upwind2"``
    Second order upwind (backward) differences on a uniform mesh,
    ``s_i' = -(3 s_i - 4 s_{i-1} + s_{i-2}) / (2 h)``, with the (unique
    second order) central difference at the first node. Errors fall like
    ``1/N^2``.
``"chebyshev"``
    Chebyshev spectral collocation: the nodes are the Chebyshev points mapped
    to ``[0, tau]`` and ``v_theta`` is the derivative of the polynomial that
    interpolates all N + 1 node values. The eigenfunctions of a delay system
    are exponentials in ``theta``, which are entire functions, so the error of
    the rightmost roots falls faster than any power of N (spectral, here
    geometric) until rounding (about 1e-13) takes over at N of 15 to 20. This
    is the pseudospectral discretisation of Breda, Maset and Vermiglio.

All three differentiate constants exactly, so every CTA has DC gain 1 from u
to the delayed input, and all three give stable transport blocks.

The exact references are the Lambert W roots of the scalar delay equation
``x' = a x + b x(t - tau)``, Newton refinement on an exact characteristic
function, and the D-subdivision boundary of the stability region of the
first order plant (17)-(18) under PI control. A method-of-steps integrator
gives exact delayed responses to check step responses against.

References
----------
.. [42] Sun JQ (2008) A method of continuous time approximation of delayed
   dynamical systems. Commun Nonlinear Sci Numer Simul 14(4):998-1007.
.. [43] Song B, Sun JQ (2011) Lowpass filter-based continuous-time
   approximation of delayed dynamical systems. J Vib Control 17(8):1173-1183.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import control
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import lambertw

from ._checks import positive, whole_number

__all__ = [
    "SCHEMES",
    "cta_nodes",
    "transport_matrices",
    "cta_input_delay_matrices",
    "cta_input_delay",
    "cta_state_delay",
    "pade_delay",
    "pade_input_delay_matrices",
    "pade_state_delay",
    "extended_feedback",
    "rightmost",
    "match_roots",
    "lambert_roots",
    "unique_roots",
    "refine_roots",
    "input_delay_charfn",
    "pi_foptd_quasipolynomial",
    "pi_foptd_exact_roots",
    "pi_foptd_d_curve",
    "pi_foptd_omega1",
    "pi_foptd_boundary",
    "pi_foptd_is_stable",
    "simulate_delayed_feedback",
    "simulate_delayed_input",
]

SCHEMES = ("upwind1", "upwind2", "chebyshev")

CharFn = Callable[[np.ndarray], np.ndarray]


# --------------------------------------------------------------------------- checks


def _check_scheme(scheme: str) -> str:
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}; got {scheme!r}")
    return scheme


def _check_tau_N(tau: float, N: int) -> tuple[float, int]:
    tau = positive(tau, "tau", allow_zero=True)
    if tau == 0:
        raise ValueError("tau must be > 0 for a CTA mesh over [0, tau]; got 0 "
                         "(without a delay use the plant itself)")
    return tau, whole_number(N, "N", minimum=1)


def _square(A, name: str) -> np.ndarray:
    arr = np.asarray(A, dtype=float)
    if arr.ndim < 2 or arr.shape[-1] != arr.shape[-2] or arr.shape[-1] < 1:
        raise ValueError(f"{name} must be a square matrix (n, n) or a batch (b, n, n); "
                         f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _columns(B, n: int, name: str) -> np.ndarray:
    """`B` as (..., n, m); a vector of length n becomes one column."""
    arr = np.asarray(B, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim < 2 or arr.shape[-2] != n:
        raise ValueError(f"{name} must have {n} rows (shape (n, m) or (n,)); got shape "
                         f"{np.shape(B)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


# --------------------------------------------------------------------------- CTA


def _cheb(N: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev points ``x_j = cos(j pi / N)`` and differentiation matrix (Trefethen's cheb)."""
    j = np.arange(N + 1)
    x = np.cos(np.pi * j / N)
    c = np.where((j == 0) | (j == N), 2.0, 1.0) * (-1.0) ** j
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(N + 1))
    # negative sum trick: rows of D annihilate constants exactly
    D -= np.diag(D.sum(axis=1))
    return x, D


def cta_nodes(tau: float, N: int, scheme: str = "upwind1") -> np.ndarray:
    """Mesh nodes ``tau_1 < ... < tau_N = tau`` of the CTA (``tau_0 = 0`` is the input).

    Parameters
    ----------
    tau : float
        Delay, > 0.
    N : int
        Number of mesh intervals, >= 1.
    scheme : {"upwind1", "upwind2", "chebyshev"}
        Uniform nodes ``i tau / N`` for the upwind schemes; Chebyshev points
        ``tau (1 - cos(i pi / N)) / 2`` for ``"chebyshev"``.

    Returns
    -------
    ndarray, shape (N,)
    """
    tau, N = _check_tau_N(tau, N)
    _check_scheme(scheme)
    i = np.arange(1, N + 1)
    if scheme == "chebyshev":
        return tau * (1.0 - np.cos(np.pi * i / N)) / 2.0
    return tau * i / N


def transport_matrices(tau: float, N: int, scheme: str = "upwind1"
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Semi-discrete transport equation ``s' = D s + d0 u`` on the CTA mesh.

    ``s = [v(t, tau_1), ..., v(t, tau_N)]`` (increasing delay) samples
    ``v(t, theta) = u(t - theta)``, which obeys ``v_t = -v_theta`` with
    ``v(t, 0) = u(t)``; ``s_N = u(t - tau)`` approximates the delayed signal.

    Parameters
    ----------
    tau : float
        Delay, > 0.
    N : int
        Number of mesh intervals, >= 1.
    scheme : {"upwind1", "upwind2", "chebyshev"}
        Differentiation scheme, see the module docstring.

    Returns
    -------
    D : ndarray, shape (N, N)
    d0 : ndarray, shape (N,)
        Coefficients of the inflow value ``u(t)``.
    """
    tau, N = _check_tau_N(tau, N)
    _check_scheme(scheme)
    h = tau / N
    # M acts on the node values [s_0 = u, s_1, ..., s_N] and approximates -v_theta
    M = np.zeros((N, N + 1))
    rows = np.arange(N)
    if scheme == "upwind1":
        M[rows, rows + 1] = -1.0 / h
        M[rows, rows] = 1.0 / h
    elif scheme == "upwind2":
        # backward 3-point differences from node 2 on; at node 1 only s_0, s_1, s_2
        # are available and the central difference is the second order stencil there
        if N == 1:
            M[0, :] = [1.0 / h, -1.0 / h]
        else:
            M[0, 0], M[0, 2] = 0.5 / h, -0.5 / h
            r = rows[1:]
            M[r, r + 1] = -1.5 / h
            M[r, r] = 2.0 / h
            M[r, r - 1] = -0.5 / h
    else:
        x, Dx = _cheb(N)
        # theta = tau (1 - x) / 2, so d/dtheta = -(2 / tau) d/dx and -v_theta = (2/tau) v_x
        M = (2.0 / tau) * Dx[1:, :]
    return M[:, 1:].copy(), M[:, 0].copy()


def cta_input_delay_matrices(A, B, tau: float, N: int, *, scheme: str = "upwind1", E=None
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Extended matrices (5) of the CTA of an input delay, eqs. (3)-(5); batches allowed.

    ``x' = A x + B u(t - tau) + E r`` becomes ``z' = Abar z + Bbar u + Ebar r`` with
    ``z = [x, u(t - tau_N), u(t - tau_{N-1}), ..., u(t - tau_1)]`` as in eq. (4).

    Parameters
    ----------
    A : array_like, shape (n, n) or (b, n, n)
        State matrix (a batch of b plants is allowed).
    B : array_like, shape (n, m) or (n,), or a batch (b, n, m)
        Delayed-input matrix.
    tau : float
        Input delay, > 0.
    N : int
        Number of mesh intervals over [0, tau], >= 1.
    scheme : {"upwind1", "upwind2", "chebyshev"}
        Interpolation over the mesh, see the module docstring.
    E : array_like, shape (n, p) or (n,), optional
        Undelayed (reference) input matrix.

    Returns
    -------
    Abar : ndarray, shape (..., n + m N, n + m N)
    Bbar : ndarray, shape (..., n + m N, m)
    Ebar : ndarray, shape (..., n + m N, p) or None

    References
    ----------
    Hernández et al. (2013), eqs. (3)-(5); Sun (2008) [42].
    """
    A = _square(A, "A")
    n = A.shape[-1]
    B = _columns(B, n, "B")
    D, d0 = transport_matrices(tau, N, scheme)
    N = D.shape[0]
    m = B.shape[-1]
    # eq. (4) stores the most delayed sample first: reverse the transport ordering
    P = np.eye(N)[::-1]
    Dz, dz = P @ D @ P, P @ d0
    Im = np.eye(m)
    batch = np.broadcast_shapes(A.shape[:-2], B.shape[:-2])
    s = n + m * N
    Abar = np.zeros(batch + (s, s))
    Abar[..., :n, :n] = A
    Abar[..., :n, n:n + m] = B  # u(t - tau) = first delayed block
    Abar[..., n:, n:] = np.kron(Dz, Im)
    Bbar = np.zeros(batch + (s, m))
    Bbar[..., n:, :] = np.kron(dz[:, None], Im)
    Ebar = None
    if E is not None:
        E = _columns(E, n, "E")
        Ebar = np.zeros(np.broadcast_shapes(batch, E.shape[:-2]) + (s, E.shape[-1]))
        Ebar[..., :n, :] = E
    return Abar, Bbar, Ebar


def cta_input_delay(A, B, tau: float, N: int, *, scheme: str = "upwind1", C=None, E=None
                    ) -> control.StateSpace:
    """CTA (4)-(5) of ``x' = A x + B u(t - tau) + E r``, ``y = C x`` as a python-control system.

    Parameters
    ----------
    A, B, tau, N, scheme, E
        As in :func:`cta_input_delay_matrices` (no batch).
    C : array_like, shape (p, n), optional
        Output matrix; default the identity (outputs x).

    Returns
    -------
    control.StateSpace
        States ``z`` of eq. (4), inputs ``[u, r]`` (``r`` only when E is given),
        outputs ``y = Cbar z`` with ``Cbar = [C, 0]``.

    References
    ----------
    Hernández et al. (2013), eqs. (3)-(5).
    """
    Abar, Bbar, Ebar = cta_input_delay_matrices(A, B, tau, N, scheme=scheme, E=E)
    if Abar.ndim != 2:
        raise ValueError("cta_input_delay takes one plant; use cta_input_delay_matrices "
                         "for a batch")
    n = np.asarray(A).shape[-1]
    C = np.eye(n) if C is None else np.atleast_2d(np.asarray(C, dtype=float))
    if C.shape[-1] != n:
        raise ValueError(f"C must have {n} columns; got shape {C.shape}")
    Cbar = np.hstack([C, np.zeros((C.shape[0], Abar.shape[0] - n))])
    Bin = Bbar if Ebar is None else np.hstack([Bbar, Ebar])
    m = Bbar.shape[1]
    inputs = [f"u[{i}]" for i in range(m)] if m > 1 else ["u"]
    if Ebar is not None:
        p = Ebar.shape[1]
        inputs += [f"r[{i}]" for i in range(p)] if p > 1 else ["r"]
    return control.ss(Abar, Bin, Cbar, np.zeros((Cbar.shape[0], Bin.shape[1])), inputs=inputs)


def cta_state_delay(A, Ad, tau: float, N: int, *, scheme: str = "upwind1") -> np.ndarray:
    """Extended state matrix of the CTA of a state delay ``x' = A x + Ad x(t - tau)``.

    The extended state is ``[x(t), x(t - tau_N), ..., x(t - tau_1)]`` as in eq.
    (4); the history samples obey the transport equation with inflow ``x(t)``.

    Parameters
    ----------
    A, Ad : array_like, shape (n, n) or batches (b, n, n); scalars allowed
        Undelayed and delayed state matrices.
    tau : float
        State delay, > 0.
    N : int
        Number of mesh intervals, >= 1.
    scheme : {"upwind1", "upwind2", "chebyshev"}

    Returns
    -------
    ndarray, shape (..., n (N + 1), n (N + 1))
        Its eigenvalues approximate the rightmost characteristic roots of
        ``det(s I - A - Ad e^{-s tau}) = 0``.

    References
    ----------
    Hernández et al. (2013), Sect. 2.1 (retarded element); Sun (2008) [42].
    """
    A = np.asarray(A, dtype=float)
    Ad = np.asarray(Ad, dtype=float)
    A = _square(A.reshape(1, 1) if A.ndim == 0 else A, "A")
    Ad = _square(Ad.reshape(1, 1) if Ad.ndim == 0 else Ad, "Ad")
    n = A.shape[-1]
    if Ad.shape[-1] != n:
        raise ValueError(f"Ad must be ({n}, {n}) like A; got shape {Ad.shape}")
    D, d0 = transport_matrices(tau, N, scheme)
    N = D.shape[0]
    P = np.eye(N)[::-1]
    In = np.eye(n)
    batch = np.broadcast_shapes(A.shape[:-2], Ad.shape[:-2])
    s = n * (N + 1)
    Z = np.zeros(batch + (s, s))
    Z[..., :n, :n] = A
    Z[..., :n, n:2 * n] = Ad
    Z[..., n:, :n] = np.kron((P @ d0)[:, None], In)
    Z[..., n:, n:] = np.kron(P @ D @ P, In)
    return Z


def extended_feedback(Abar, Bbar, Kx) -> np.ndarray:
    """Closed loop ``Abar - Bbar [Kx, 0]`` of an extended system under ``u = -Kx x``.

    Parameters
    ----------
    Abar : array_like, shape (s, s)
        Extended state matrix whose first n states are x (CTA or Pade).
    Bbar : array_like, shape (s, m)
    Kx : array_like, shape (b, m, n), (b, n) for m = 1, or (m, n)
        A batch of gains on the original state only.

    Returns
    -------
    ndarray, shape (b, s, s) (or (s, s) for a single (m, n) gain)
    """
    Abar = _square(Abar, "Abar")
    s = Abar.shape[-1]
    Bbar = _columns(Bbar, s, "Bbar")
    m = Bbar.shape[-1]
    Kx = np.asarray(Kx, dtype=float)
    if Kx.ndim == 2 and m == 1 and Kx.shape[0] != 1:
        Kx = Kx[:, None, :]  # (b, n) rows of single-input gains
    if Kx.ndim not in (2, 3) or Kx.shape[-2] != m or Kx.shape[-1] > s:
        raise ValueError(f"Kx must have shape (b, {m}, n) or (b, n); got {np.shape(Kx)}")
    n = Kx.shape[-1]
    return Abar - Bbar @ Kx @ np.eye(n, s)


# --------------------------------------------------------------------------- Pade


def pade_delay(tau: float, order: int) -> control.TransferFunction:
    """Pade approximant of ``e^{-s tau}`` of the given order (numerator = denominator degree).

    Parameters
    ----------
    tau : float
        Delay, >= 0.
    order : int
        Degree, >= 1. python-control's construction loses accuracy beyond about 10.

    Returns
    -------
    control.TransferFunction
    """
    tau = positive(tau, "tau", allow_zero=True)
    order = whole_number(order, "order", minimum=1)
    num, den = control.pade(tau, order)
    return control.tf(num, den)


def pade_input_delay_matrices(A, B, tau: float, order: int, *, E=None
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Extended matrices of ``x' = A x + B u(t - tau) + E r`` with a Pade delay (one input).

    The extended state is ``[x, w]`` with w the states of the Pade filter.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, 1) or (n,)
    tau : float
        Delay, > 0.
    order : int
        Pade degree, >= 1.
    E : array_like, shape (n, p) or (n,), optional

    Returns
    -------
    Abar, Bbar, Ebar
        As for :func:`cta_input_delay_matrices` with ``order`` extra states.
    """
    A = _square(A, "A")
    n = A.shape[-1]
    B = _columns(B, n, "B")
    if A.ndim != 2 or B.ndim != 2 or B.shape[1] != 1:
        raise ValueError(f"A must be (n, n) and B (n, 1) (one input, no batch); got "
                         f"{A.shape} and {B.shape}")
    tau = positive(tau, "tau")
    sys = control.tf2ss(pade_delay(tau, order))
    Ap, Bp, Cp, Dp = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    q = Ap.shape[0]
    Abar = np.zeros((n + q, n + q))
    Abar[:n, :n] = A
    Abar[:n, n:] = B @ Cp
    Abar[n:, n:] = Ap
    Bbar = np.vstack([B @ Dp, Bp])
    Ebar = None
    if E is not None:
        E = _columns(E, n, "E")
        Ebar = np.vstack([E, np.zeros((q, E.shape[1]))])
    return Abar, Bbar, Ebar


def pade_state_delay(A, Ad, tau: float, order: int) -> np.ndarray:
    """Extended state matrix of ``x' = A x + Ad x(t - tau)`` with each delayed state Pade filtered.

    Parameters
    ----------
    A, Ad : array_like, shape (n, n) (scalars allowed)
    tau : float
        Delay, > 0.
    order : int
        Pade degree, >= 1.

    Returns
    -------
    ndarray, shape (n (order + 1), n (order + 1))
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    Ad = np.atleast_2d(np.asarray(Ad, dtype=float))
    A, Ad = _square(A, "A"), _square(Ad, "Ad")
    if A.ndim != 2 or Ad.shape != A.shape:
        raise ValueError(f"A and Ad must both be (n, n); got {A.shape} and {Ad.shape}")
    tau = positive(tau, "tau")
    sys = control.tf2ss(pade_delay(tau, order))
    Ap, Bp, Cp, Dp = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    n, q = A.shape[0], Ap.shape[0]
    In = np.eye(n)
    # x(t - tau) ~ (Cp (x) I) w + Dp x, with w' = (Ap (x) I) w + (Bp (x) I) x
    Z = np.zeros((n * (q + 1), n * (q + 1)))
    Z[:n, :n] = A + Dp[0, 0] * Ad
    Z[:n, n:] = Ad @ np.kron(Cp, In)
    Z[n:, :n] = np.kron(Bp, In)
    Z[n:, n:] = np.kron(Ap, In)
    return Z


# --------------------------------------------------------------------------- roots


def rightmost(values, k: int | None = None) -> np.ndarray:
    """Sort complex values by real part descending (ties: imaginary part descending).

    Parameters
    ----------
    values : array_like, shape (..., r)
        Roots; a batch sorts along the last axis.
    k : int, optional
        Keep the first k.

    Returns
    -------
    ndarray, shape (..., k or r)
    """
    v = np.asarray(values, dtype=complex)
    order = np.lexsort((-v.imag, -v.real), axis=-1)
    out = np.take_along_axis(v, order, axis=-1)
    return out if k is None else out[..., :k]


def match_roots(reference, approx) -> np.ndarray:
    """Distance from each reference root to the nearest approximate root.

    Parameters
    ----------
    reference : array_like, shape (r,)
    approx : array_like, shape (..., q)
        A batch of root sets along the last axis.

    Returns
    -------
    ndarray, shape (..., r)
    """
    ref = np.asarray(reference, dtype=complex)
    app = np.asarray(approx, dtype=complex)
    return np.abs(app[..., None, :] - ref[:, None]).min(axis=-1)


def lambert_roots(a: float, b: float, tau: float,
                  branches: Iterable[int] = range(-10, 11)) -> np.ndarray:
    """Characteristic roots of the scalar delay equation ``x' = a x + b x(t - tau)``.

    The characteristic equation ``s - a - b e^{-s tau} = 0`` has the roots
    ``s_k = W_k(b tau e^{-a tau}) / tau + a`` with ``W_k`` the branches of
    Lambert's W function. For real a and b the principal branch ``k = 0``
    gives the rightmost root.

    Parameters
    ----------
    a, b : float
        Coefficients (complex values are accepted too).
    tau : float
        Delay, >= 0; ``tau = 0`` gives the single root ``a + b``.
    branches : iterable of int
        Branches of W to evaluate.

    Returns
    -------
    ndarray of complex
        Distinct roots sorted by real part descending.
    """
    tau = positive(tau, "tau", allow_zero=True)
    if tau == 0:
        return np.array([complex(a) + complex(b)])
    k = np.unique(np.asarray(list(branches), dtype=int))
    if k.size == 0:
        raise ValueError("branches must hold at least one branch number")
    z = complex(b) * tau * np.exp(-complex(a) * tau)
    roots = np.array([lambertw(z, int(kk)) for kk in k]) / tau + complex(a)
    return unique_roots(roots, tol=1e-10)


def unique_roots(roots, tol: float = 1e-7) -> np.ndarray:
    """Distinct roots (within ``tol * max(1, |r|)``), sorted by real part descending.

    Parameters
    ----------
    roots : array_like of complex, shape (r,)
    tol : float
        Relative distance below which two roots count as one.

    Returns
    -------
    ndarray of complex
    """
    r = rightmost(np.asarray(roots, dtype=complex).ravel())
    if r.size == 0:
        return r
    # pairwise distances of a short list; keep each root unless an earlier one is close
    close = np.abs(r[:, None] - r[None, :]) <= tol * np.maximum(1.0, np.abs(r))[:, None]
    dup = np.tril(close, -1).any(axis=1)
    return r[~dup]


def refine_roots(char_fn: CharFn, dchar_fn: CharFn, guesses, *, tol: float = 1e-12,
                 maxiter: int = 100, residual_tol: float = 1e-10, unique: bool = True
                 ) -> np.ndarray:
    """Newton refinement of roots of an exact characteristic function, all guesses at once.

    Parameters
    ----------
    char_fn, dchar_fn : callable
        ``f(s)`` and ``f'(s)`` evaluated elementwise on a complex array.
    guesses : array_like of complex
        Starting points (for example CTA eigenvalues, or a grid).
    tol : float
        Stop when the Newton steps are below ``tol * max(1, |s|)``.
    maxiter : int
        Newton iterations.
    residual_tol : float
        Keep a root only if ``|f(s)| <= residual_tol * max(1, |f'(s)|)``: the
        next Newton step (or the residual itself) is that small.
    unique : bool
        Return the distinct converged roots sorted by real part descending;
        otherwise an array like ``guesses`` with NaN where Newton failed.

    Returns
    -------
    ndarray of complex
    """
    s = np.array(guesses, dtype=complex).ravel()
    if s.size == 0:
        return s
    tol = positive(tol, "tol")
    maxiter = whole_number(maxiter, "maxiter", minimum=1)
    active = np.isfinite(s)
    with np.errstate(all="ignore"):
        for _ in range(maxiter):
            if not active.any():
                break
            sa = s[active]
            step = char_fn(sa) / dchar_fn(sa)
            s[active] = sa - step
            small = np.abs(step) <= tol * np.maximum(1.0, np.abs(sa))
            idx = np.flatnonzero(active)
            active[idx[small | ~np.isfinite(step)]] = False
        # a start still wandering after maxiter steps has not converged
        s[active] = np.nan
        f, df = char_fn(s), dchar_fn(s)
        ok = np.isfinite(s) & (np.abs(f) <= residual_tol * np.maximum(1.0, np.abs(df)))
    s[~ok] = np.nan
    # roots of real functions that Newton reaches from off the axis keep an imaginary
    # part at rounding level; put them on the axis so conjugate pairs deduplicate
    on_axis = np.abs(s.imag) <= 1e-12 * np.maximum(1.0, np.abs(s))
    s[on_axis] = s[on_axis].real
    if not unique:
        return s.reshape(np.shape(guesses))
    return unique_roots(s[ok])


def input_delay_charfn(A, B, Kx, tau: float) -> tuple[CharFn, CharFn]:
    """Exact characteristic function of ``x' = A x - B Kx x(t - tau)`` and its derivative.

    ``f(s) = det(s I - A + B Kx e^{-s tau})``; ``f'(s) = f(s) tr(M^{-1} M')``
    (Jacobi's formula) with ``M' = I - tau B Kx e^{-s tau}``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m) or (n,)
    Kx : array_like, shape (m, n) or (n,)
        Feedback ``u = -Kx x``, applied through the delay.
    tau : float
        Delay, >= 0.

    Returns
    -------
    f, df : callable
        Elementwise on complex arrays of any shape.
    """
    A = _square(A, "A")
    n = A.shape[0]
    B = _columns(B, n, "B")
    Kx = np.atleast_2d(np.asarray(Kx, dtype=float))
    if A.ndim != 2 or Kx.shape != (B.shape[1], n):
        raise ValueError(f"Kx must have shape ({B.shape[1]}, {n}); got {Kx.shape}")
    tau = positive(tau, "tau", allow_zero=True)
    BK = B @ Kx
    eye = np.eye(n)

    def _M(s):
        s = np.asarray(s, dtype=complex)
        e = np.exp(-s * tau)[..., None, None]
        return s[..., None, None] * eye - A + BK * e, eye - tau * BK * e

    def f(s):
        return np.linalg.det(_M(s)[0])

    def df(s):
        M, dM = _M(s)
        return np.linalg.det(M) * np.trace(np.linalg.solve(M, dM), axis1=-2, axis2=-1)

    return f, df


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
                         guesses=None, N_seed: int = 24) -> np.ndarray:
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


def pi_foptd_d_curve(K: float, T: float, tau: float, omega) -> tuple[np.ndarray, np.ndarray]:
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


def pi_foptd_is_stable(K: float, T: float, tau: float, kp, ki) -> np.ndarray:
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


# --------------------------------------------------------------------------- exact response


def simulate_delayed_feedback(A, B, E, Kx, tau: float, t, r: float = 1.0, *,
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


def simulate_delayed_input(A, B, E, u: Callable[[float], float], tau: float, t, r: float = 1.0,
                           *, breaks=(), rtol: float = 1e-11, atol: float = 1e-13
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
