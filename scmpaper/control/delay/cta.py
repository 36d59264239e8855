"""Continuous time approximation (CTA) of a delay, eqs. (3)-(5) of Hernández et al. (2013).

The delayed signal is a transport process sampled on a mesh over ``[0, tau]``;
a differentiation scheme over the mesh (``SCHEMES``, see :mod:`scmpaper.control.delay`)
turns the delay into extra states.
"""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike

from ..._checks import one_of
from ._checks import _check_tau_N, _columns, _square

__all__ = [
    "SCHEMES",
    "cta_nodes",
    "transport_matrices",
    "cta_input_delay_matrices",
    "cta_input_delay",
    "cta_state_delay",
    "extended_feedback",
    "cta_spectral_abscissa",
]

SCHEMES = ("upwind1", "upwind2", "chebyshev")


def _check_scheme(scheme: str) -> str:
    return one_of(scheme, SCHEMES, "scheme")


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


def cta_input_delay_matrices(A: ArrayLike, B: ArrayLike, tau: float, N: int, *,
                             scheme: str = "upwind1", E: ArrayLike | None = None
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


def cta_input_delay(A: ArrayLike, B: ArrayLike, tau: float, N: int, *, scheme: str = "upwind1",
                    C: ArrayLike | None = None, E: ArrayLike | None = None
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


def cta_state_delay(A: ArrayLike, Ad: ArrayLike, tau: float, N: int, *,
                    scheme: str = "upwind1") -> np.ndarray:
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


def extended_feedback(Abar: ArrayLike, Bbar: ArrayLike, Kx: ArrayLike) -> np.ndarray:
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



def cta_spectral_abscissa(A: ArrayLike, B: ArrayLike, tau: float, N: int, Kx: ArrayLike, *,
                          scheme: str = "upwind1") -> np.ndarray:
    """Spectral abscissa of the CTA closed loop ``x' = A x - B Kx x(t - tau)`` for a batch of gains.

    The CTA (4)-(5) of the plant is closed with each gain by
    :func:`extended_feedback`; the largest real part of its eigenvalues is < 0
    exactly when the CTA predicts a stable loop.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m) or (n,)
    tau : float
        Input delay, > 0.
    N : int
        Number of mesh intervals, >= 1.
    Kx : array_like, shape (b, m, n), or (b, n) for m = 1
        A batch of gains ``u = -Kx x``.
    scheme : {"upwind1", "upwind2", "chebyshev"}

    Returns
    -------
    ndarray, shape (b,)
        ``max Re eig(Abar - Bbar [Kx, 0])`` per gain.

    References
    ----------
    Hernández et al. (2013), eqs. (3)-(5).
    """
    Abar, Bbar, _ = cta_input_delay_matrices(A, B, tau, N, scheme=scheme)
    if Abar.ndim != 2:
        raise ValueError("cta_spectral_abscissa takes one plant (A of shape (n, n))")
    m = Bbar.shape[-1]
    K = np.asarray(Kx, dtype=float)
    if K.ndim == 2 and m == 1:
        K = K[:, None, :]  # (b, n) rows of single-input gains, also for b = 0 or 1
    if K.ndim != 3:
        raise ValueError(f"Kx must be a batch of gains, shape (b, {m}, n) or (b, n); got shape "
                         f"{np.shape(Kx)}")
    Acl = extended_feedback(Abar, Bbar, K)
    return np.linalg.eigvals(Acl).real.max(axis=-1)
