"""Characteristic roots of delay equations: sorting, matching, Lambert W and Newton refinement."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import lambertw

from ..._checks import positive, whole_number
from ._checks import _columns, _square
from .cta import extended_feedback

__all__ = [
    "CharFn",
    "rightmost",
    "match_roots",
    "lambert_roots",
    "unique_roots",
    "refine_roots",
    "input_delay_charfn",
    "root_error_curve",
    "feedback_root_error_curve",
]

CharFn = Callable[[np.ndarray], np.ndarray]


def rightmost(values: ArrayLike, k: int | None = None) -> np.ndarray:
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


def match_roots(reference: ArrayLike, approx: ArrayLike) -> np.ndarray:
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


def unique_roots(roots: ArrayLike, tol: float = 1e-7) -> np.ndarray:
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


def refine_roots(char_fn: CharFn, dchar_fn: CharFn, guesses: ArrayLike, *, tol: float = 1e-12,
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


def input_delay_charfn(A: ArrayLike, B: ArrayLike, Kx: ArrayLike, tau: float
                       ) -> tuple[CharFn, CharFn]:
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


def _mesh_sizes(ns: ArrayLike) -> np.ndarray:
    arr = np.asarray(ns)
    if arr.ndim != 1:
        raise ValueError(f"ns must be a 1-D sequence of mesh sizes; got shape {arr.shape}")
    return arr


def root_error_curve(build: Callable[[int], ArrayLike], ns: ArrayLike, targets: ArrayLike
                     ) -> np.ndarray:
    """Largest distance from exact roots to the eigenvalues of a family of approximations.

    For each ``n`` in ``ns`` the eigenvalues of the square matrix ``build(n)``
    (for example :func:`scmpaper.control.delay.cta_state_delay` with ``n`` intervals, or
    :func:`scmpaper.control.delay.pade_state_delay` of degree ``n``) are matched to the
    ``targets`` with :func:`match_roots`. The matrix size changes with ``n``,
    so this is a plain loop over the (few) mesh sizes.

    Parameters
    ----------
    build : callable
        ``build(n)`` returns a square matrix, shape (s, s).
    ns : array_like of int, shape (k,)
        Mesh sizes or degrees.
    targets : array_like of complex, shape (r,)
        Exact roots, for example from :func:`lambert_roots` or :func:`refine_roots`.

    Returns
    -------
    ndarray, shape (k,)
        ``max_j min_i |targets_j - eig_i(build(n))|`` for each n.
    """
    ns = _mesh_sizes(ns)
    targets = np.atleast_1d(np.asarray(targets, dtype=complex))
    if targets.ndim != 1 or targets.size == 0:
        raise ValueError(f"targets must be a non-empty 1-D array of roots; got shape "
                         f"{targets.shape}")
    return np.array([match_roots(targets, np.linalg.eigvals(build(n))).max() for n in ns],
                    dtype=float)


def feedback_root_error_curve(build: Callable[[int], tuple], ns: ArrayLike, Kx: ArrayLike,
                              targets: ArrayLike) -> np.ndarray:
    """:func:`root_error_curve` of extended closed loops ``Abar - Bbar [Kx, 0]``.

    Parameters
    ----------
    build : callable
        ``build(n)`` returns ``(Abar, Bbar, ...)`` as
        :func:`scmpaper.control.delay.cta_input_delay_matrices` or
        :func:`scmpaper.control.delay.pade_input_delay_matrices` do.
    ns : array_like of int, shape (k,)
        Mesh sizes or Pade degrees.
    Kx : array_like, shape (m, n)
        One gain on the original state, applied by :func:`scmpaper.control.delay.extended_feedback`.
    targets : array_like of complex, shape (r,)
        Exact closed-loop roots, for example from
        :func:`scmpaper.control.delay.pi_foptd_exact_roots`.

    Returns
    -------
    ndarray, shape (k,)
    """

    def closed_loop(n: int) -> np.ndarray:
        Abar, Bbar = build(n)[:2]
        return extended_feedback(Abar, Bbar, Kx)

    return root_error_curve(closed_loop, ns, targets)
