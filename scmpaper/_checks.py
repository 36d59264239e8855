"""Argument checks shared by the package.

Every public function validates its input before any long computation, and the
error names the argument and what was wrong with it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def as_bounds(bounds: Sequence[Sequence[float]] | np.ndarray, name: str = "bounds") -> np.ndarray:
    """Return `bounds` as a float array of shape (q, 2) with finite lo < hi."""
    arr = np.asarray(bounds, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"{name} must have shape (q, 2) as [[lo, hi], ...]; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; got {arr.tolist()}")
    bad = np.flatnonzero(arr[:, 0] >= arr[:, 1])
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{name}[{i}] must satisfy lo < hi; got lo={arr[i, 0]!r}, hi={arr[i, 1]!r}"
        )
    return arr


def as_designs(X: np.ndarray | Sequence, q: int, name: str = "X") -> np.ndarray:
    """Return `X` as a finite float array of shape (n, q); a single design (q,) becomes (1, q)."""
    arr = np.asarray(X, dtype=float)
    if arr.ndim == 1 and arr.shape[0] == q:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != q:
        raise ValueError(f"{name} must have shape (n, {q}); got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        rows = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
        raise ValueError(f"{name} must be finite; rows {rows[:5].tolist()} hold NaN or inf")
    return arr


def positive(value: float, name: str, *, allow_zero: bool = False) -> float:
    """Return `value` as a float, checking it is finite and > 0 (or >= 0)."""
    v = float(value)
    ok = np.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        rel = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {rel}; got {value!r}")
    return v


def whole_number(value: float, name: str, *, minimum: int = 1) -> int:
    """Return `value` as an int, checking it is a whole number >= `minimum`."""
    v = float(value)
    if not np.isfinite(v) or v != round(v) or v < minimum:
        raise ValueError(f"{name} must be a whole number >= {minimum}; got {value!r}")
    return int(round(v))
