"""Argument checks shared by the modules of :mod:`scmpaper.control.delay`."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..._checks import positive, whole_number


def _check_tau_N(tau: float, N: int) -> tuple[float, int]:
    tau = positive(tau, "tau", allow_zero=True)
    if tau == 0:
        raise ValueError("tau must be > 0 for a CTA mesh over [0, tau]; got 0 "
                         "(without a delay use the plant itself)")
    return tau, whole_number(N, "N", minimum=1)


def _square(A: ArrayLike, name: str) -> np.ndarray:
    arr = np.asarray(A, dtype=float)
    if arr.ndim < 2 or arr.shape[-1] != arr.shape[-2] or arr.shape[-1] < 1:
        raise ValueError(f"{name} must be a square matrix (n, n) or a batch (b, n, n); "
                         f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _columns(B: ArrayLike, n: int, name: str) -> np.ndarray:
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
