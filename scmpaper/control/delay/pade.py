"""Pade approximants of a delay as extra states (the classical alternative to the CTA)."""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike

from ..._checks import positive, whole_number
from ._checks import _columns, _square

__all__ = ["pade_delay", "pade_input_delay_matrices", "pade_state_delay"]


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


def pade_input_delay_matrices(A: ArrayLike, B: ArrayLike, tau: float, order: int, *,
                              E: ArrayLike | None = None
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


def pade_state_delay(A: ArrayLike, Ad: ArrayLike, tau: float, order: int) -> np.ndarray:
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
