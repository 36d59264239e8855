"""Quality indicators of approximation sets of a Pareto front.

Used to compare the cell mapping solution with a ground truth and with the
NSGA-II baseline. All objectives are minimised. Every function takes whole
sets (arrays of shape (n, k)) and is vectorised: distances go through
:class:`scipy.spatial.cKDTree`, IGD+ through chunked broadcasting, and the
hypervolume through an exact sweep over a compressed grid.

Rows holding NaN or +-inf (failed evaluations, unstable designs) are
**ignored** by every indicator: they are dropped before the computation, as
if they were not in the set. Objectives are normalised by
:mod:`scmpaper.evaluation.normalisation`.

References
----------
.. [1] C. A. Coello Coello, M. Reyes Sierra, "A study of the parallelization of
   a coevolutionary multi-objective evolutionary algorithm", MICAI 2004 (IGD).
.. [2] H. Ishibuchi, H. Masuda, Y. Tanigaki, Y. Nojima, "Modified distance
   calculation in generational distance and inverted generational distance",
   EMO 2015 (IGD+).
.. [3] O. Schütze, X. Esquivel, A. Lara, C. A. Coello Coello, "Using the
   averaged Hausdorff distance as a performance measure in evolutionary
   multiobjective optimization", IEEE TEVC 16 (2012) 504-522.
.. [4] E. Zitzler, L. Thiele, "Multiobjective evolutionary algorithms: a
   comparative case study and the strength Pareto approach", IEEE TEVC 3
   (1999) 257-271 (hypervolume).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .._checks import as_point
from ..cellmapping.pareto import nondominated

__all__ = [
    "averaged_hausdorff",
    "gd",
    "hausdorff",
    "hypervolume",
    "igd",
    "igd_plus",
]

# Bound on the elements of one broadcast temporary (IGD+) or grid strip (HV).
_CHUNK_ELEMENTS = 4_000_000


def _as_set(A: np.ndarray, name: str, k: int | None = None) -> np.ndarray:
    """`A` as a float (n, k) array with its non-finite rows dropped."""
    arr = np.asarray(A, dtype=float)
    if arr.ndim != 2 or arr.shape[1] < 1:
        raise ValueError(f"{name} must have shape (n, k) with k >= 1; got shape {arr.shape}")
    if k is not None and arr.shape[1] != k:
        raise ValueError(f"{name} must have {k} objective columns; got shape {arr.shape}")
    return arr[np.all(np.isfinite(arr), axis=1)]


def _pair(A: np.ndarray, ref: np.ndarray, names: tuple[str, str]) -> tuple[np.ndarray, np.ndarray]:
    """Validate a set and a reference set of equal width; the reference must keep a row."""
    R = _as_set(ref, names[1])
    A = _as_set(A, names[0], R.shape[1])
    if R.shape[0] == 0:
        raise ValueError(f"{names[1]} must hold at least one finite row")
    return A, R


def _nearest(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Euclidean distance from each row of X to its nearest row of Y (Y non-empty)."""
    return cKDTree(Y).query(X, k=1)[0]


def gd(A: np.ndarray, ref: np.ndarray) -> float:
    """Generational distance: mean distance from each point of `A` to the nearest of `ref`.

    Parameters
    ----------
    A : array_like, shape (n, k)
        Approximation set; non-finite rows are ignored.
    ref : array_like, shape (m, k)
        Reference front; non-finite rows are ignored, one finite row is needed.

    Returns
    -------
    float
        ``mean_a min_z |a - z|``; ``inf`` if `A` has no finite row.
    """
    A, R = _pair(A, ref, ("A", "ref"))
    return float(np.mean(_nearest(A, R))) if A.shape[0] else np.inf


def igd(A: np.ndarray, ref: np.ndarray) -> float:
    """Inverted generational distance: mean distance from `ref` to the nearest point of `A`.

    Parameters
    ----------
    A : array_like, shape (n, k)
        Approximation set; non-finite rows are ignored.
    ref : array_like, shape (m, k)
        Reference front; non-finite rows are ignored, one finite row is needed.

    Returns
    -------
    float
        ``mean_z min_a |a - z|`` (pymoo's ``IGD``); ``inf`` if `A` has no finite row.
    """
    A, R = _pair(A, ref, ("A", "ref"))
    return float(np.mean(_nearest(R, A))) if A.shape[0] else np.inf


def igd_plus(A: np.ndarray, ref: np.ndarray) -> float:
    """IGD+: IGD with the dominance-compliant distance ``|max(a - z, 0)|``.

    Parameters
    ----------
    A : array_like, shape (n, k)
        Approximation set; non-finite rows are ignored.
    ref : array_like, shape (m, k)
        Reference front; non-finite rows are ignored, one finite row is needed.

    Returns
    -------
    float
        ``mean_z min_a sqrt(sum_i max(a_i - z_i, 0)^2)`` (pymoo's ``IGDPlus``);
        ``inf`` if `A` has no finite row. Only the part of ``a`` that is worse
        than ``z`` counts, so a point dominating ``z`` is at distance 0.
    """
    A, R = _pair(A, ref, ("A", "ref"))
    n, k = A.shape
    if n == 0:
        return np.inf
    best = np.empty(R.shape[0])
    cols = [np.ascontiguousarray(A[:, j]) for j in range(k)]
    chunk = max(1, _CHUNK_ELEMENTS // n)
    for lo in range(0, R.shape[0], chunk):
        Z = R[lo : lo + chunk]
        # one objective at a time keeps every temporary a contiguous (chunk, n) array
        acc = np.zeros((Z.shape[0], n))
        for j in range(k):
            worse = np.subtract(cols[j][None, :], Z[:, j : j + 1])
            np.maximum(worse, 0.0, out=worse)
            acc += worse * worse
        best[lo : lo + chunk] = acc.min(axis=1)
    return float(np.mean(np.sqrt(best)))


def hausdorff(A: np.ndarray, B: np.ndarray) -> float:
    """Hausdorff distance between two finite point sets.

    Parameters
    ----------
    A, B : array_like, shapes (n, k) and (m, k)
        Point sets; non-finite rows are ignored.

    Returns
    -------
    float
        ``max(max_a min_b |a - b|, max_b min_a |a - b|)``; ``inf`` if exactly
        one set is empty, 0 if both are.
    """
    B = _as_set(B, "B")
    A = _as_set(A, "A", B.shape[1])
    if A.shape[0] == 0 or B.shape[0] == 0:
        return 0.0 if A.shape[0] == B.shape[0] else np.inf
    return float(max(_nearest(A, B).max(), _nearest(B, A).max()))


def averaged_hausdorff(A: np.ndarray, ref: np.ndarray, p: float = 1.0) -> float:
    """Averaged Hausdorff distance Delta_p of Schütze et al. [3]_.

    Parameters
    ----------
    A : array_like, shape (n, k)
        Approximation set; non-finite rows are ignored.
    ref : array_like, shape (m, k)
        Reference front; non-finite rows are ignored, one finite row is needed.
    p : float, optional
        Power mean exponent, >= 1.

    Returns
    -------
    float
        ``max(GD_p, IGD_p)`` with ``GD_p = (mean_a d(a, ref)^p)^(1/p)`` and
        ``IGD_p`` likewise from `ref` to `A`; ``inf`` if `A` is empty.
    """
    if not (np.isfinite(p) and p >= 1):
        raise ValueError(f"p must be finite and >= 1; got {p!r}")
    A, R = _pair(A, ref, ("A", "ref"))
    if A.shape[0] == 0:
        return np.inf
    gd_p = np.mean(_nearest(A, R) ** p) ** (1 / p)
    igd_p = np.mean(_nearest(R, A) ** p) ** (1 / p)
    return float(max(gd_p, igd_p))


def _hv2(P: np.ndarray, r: np.ndarray) -> float:
    """Exact 2-D hypervolume of points strictly below `r`: a sweep in f1."""
    P = P[np.argsort(P[:, 0], kind="stable")]
    y = np.minimum.accumulate(P[:, 1])
    dx = np.diff(np.append(P[:, 0], r[0]))
    return float(np.sum(dx * (r[1] - y)))


def _hv3(P: np.ndarray, r: np.ndarray) -> float:
    """Exact 3-D hypervolume of points strictly below `r` on the compressed (f1, f2) grid.

    Cell (i, j) of the grid spanned by the distinct f1 and f2 values (and the
    reference point) is covered from ``z_ij`` up to ``r[2]``, where ``z_ij`` is
    the smallest f3 among points with ``f1 <= x_i`` and ``f2 <= y_j``: a 2-D
    running minimum. Strips of rows bound the memory.
    """
    xs, ix = np.unique(P[:, 0], return_inverse=True)
    ys, iy = np.unique(P[:, 1], return_inverse=True)
    dx = np.diff(np.append(xs, r[0]))
    dy = np.diff(np.append(ys, r[1]))
    order = np.argsort(ix, kind="stable")
    ix, iy, z = ix[order], iy[order], P[order, 2]
    my = ys.size
    strip = max(1, _CHUNK_ELEMENTS // my)
    carry = np.full(my, r[2])
    volume = 0.0
    for lo in range(0, xs.size, strip):
        hi = min(lo + strip, xs.size)
        a, b = np.searchsorted(ix, [lo, hi])
        Z = np.full((hi - lo, my), r[2])
        np.minimum.at(Z, (ix[a:b] - lo, iy[a:b]), z[a:b])
        Z = np.minimum.accumulate(Z, axis=1)
        Z = np.minimum.accumulate(np.vstack([carry, Z]), axis=0)[1:]
        carry = Z[-1]
        volume += float(dx[lo:hi] @ ((r[2] - Z) @ dy))
    return volume


def hypervolume(F: np.ndarray, ref_point: np.ndarray) -> float:
    """Exact hypervolume dominated by a set and bounded by a reference point, k <= 3.

    Parameters
    ----------
    F : array_like, shape (n, k), k in {1, 2, 3}
        Objective values; non-finite rows are ignored, and so are rows not
        strictly better than `ref_point` in every objective (they bound no
        volume).
    ref_point : array_like, shape (k,)
        Finite reference point.

    Returns
    -------
    float
        Lebesgue measure of ``{y : F[i] <= y <= ref_point for some i}``;
        0 for an empty set.

    Notes
    -----
    k = 2: a sweep in f1, O(n log n). k = 3: a running minimum of f3 over the
    grid of distinct (f1, f2) values of the non-dominated points, O(m^2) for
    m of them, vectorised in strips; exact up to summation rounding.
    """
    F = _as_set(F, "F")
    k = F.shape[1]
    if k > 3:
        raise ValueError(f"F must have k <= 3 objectives for the exact hypervolume; got k = {k}")
    r = as_point(ref_point, k, "ref_point")
    P = F[np.all(F < r, axis=1)]
    if P.shape[0] == 0:
        return 0.0
    P = P[nondominated(P)]
    if k == 1:
        return float(r[0] - P[:, 0].min())
    return _hv2(P, r) if k == 2 else _hv3(P, r)
