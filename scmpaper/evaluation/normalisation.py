"""Normalising objectives by the ideal and nadir points of a front: one rule for all.

Quality indicators, the comparison with a ground truth and the decision helpers all compare
objectives of different units on one scale: ``f' = (f - ideal) / (nadir - ideal)``, so the
ideal point maps to 0 and the nadir to 1 on every axis. **A flat axis** (an objective with
``nadir == ideal``, constant on the front) is shifted but not scaled: its span is taken as 1,
so the front sits at 0 on it and other points keep their distance in that objective's units.
NaN and infinite entries pass through unchanged.
"""

from __future__ import annotations

import numpy as np

from .._checks import as_point


def ideal_nadir(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ideal (componentwise minimum) and nadir (maximum) of the finite rows of a front.

    Parameters
    ----------
    F : array_like, shape (m, k)
        Objective values; rows holding NaN or inf are left out.

    Returns
    -------
    ideal, nadir : ndarray, shape (k,)

    Raises
    ------
    ValueError
        If `F` is not (m, k) or has no finite row.
    """
    F = np.asarray(F, dtype=float)
    if F.ndim != 2 or F.shape[1] < 1:
        raise ValueError(f"front must have shape (m, k); got shape {F.shape}")
    F = F[np.all(np.isfinite(F), axis=1)]
    if F.shape[0] == 0:
        raise ValueError("front must hold at least one finite row")
    return F.min(axis=0), F.max(axis=0)


def normalise(F: np.ndarray, ideal: np.ndarray, nadir: np.ndarray) -> np.ndarray:
    """Scale objectives so that `ideal` maps to 0 and `nadir` to 1 (a flat axis: span 1).

    Parameters
    ----------
    F : array_like, shape (n, k)
        Objective values. NaN and inf entries pass through unchanged.
    ideal, nadir : array_like, shape (k,)
        Finite bounds with ``nadir >= ideal`` componentwise.

    Returns
    -------
    ndarray, shape (n, k)
        ``(F - ideal) / span`` with ``span = nadir - ideal``, or 1 where that is 0.

    Examples
    --------
    >>> normalise([[1.0, 5.0], [3.0, 5.0]], ideal=[1.0, 5.0], nadir=[3.0, 5.0])
    array([[0., 0.],
           [1., 0.]])
    """
    F = np.asarray(F, dtype=float)
    if F.ndim != 2:
        raise ValueError(f"F must have shape (n, k); got shape {F.shape}")
    lo = as_point(ideal, F.shape[1], "ideal")
    hi = as_point(nadir, F.shape[1], "nadir")
    if np.any(hi < lo):
        raise ValueError(f"nadir must be >= ideal componentwise; got ideal {lo.tolist()}, "
                         f"nadir {hi.tolist()}")
    span = np.where(hi > lo, hi - lo, 1.0)
    return (F - lo) / span


def normalised_front(F: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A front normalised by its own ideal and nadir points, with those points.

    Parameters
    ----------
    F : array_like, shape (m, k)
        Objective values, finite.

    Returns
    -------
    Fn : ndarray, shape (m, k)
        ``normalise(F, ideal, nadir)``.
    ideal, nadir : ndarray, shape (k,)
    """
    ideal, nadir = ideal_nadir(F)
    return normalise(F, ideal, nadir), ideal, nadir
