"""Independent references for the tests and the benchmarks (like :mod:`numpy.testing`).

Nothing here calls the code it is used to check: dominance and non-dominance straight from
the paper's Definitions 1 (b) and 2 by comparing every pair (O(n^2), in blocks) or, for two
objectives, by a sort and a running minimum; problems whose Pareto sets are known in closed
form; an analytic second order loop whose peak time and overshoot are exact; and the
comparison that the compiled kernels must pass against their numpy twins.

The module sits above every layer: it imports from the layers below and no layer imports
it (the tests in ``tests/`` and the scripts in ``bench/`` do).

Examples
--------
>>> from scmpaper.testing import brute_nondominated
>>> brute_nondominated([[1.0, 2.0], [2.0, 1.0], [2.0, 2.0], [np.inf, 0.0]])
array([ True,  True, False, False])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .evaluation.testproblems import AnchorProblem, triangle_problem
from .problems.base import StepResponse

__all__ = ["SecondOrder", "assert_same_objectives", "box_designs", "brute_nondominated",
           "brute_weakly_nondominated", "dominates_rows", "face_problem",
           "sweep_nondominated_2d", "zdt3", "zdt3_set"]

_BLOCK = 256  # rows compared at once: (block, n) boolean matrices stay small


# --------------------------------------------------------------------- dominance, by hand

def dominates_rows(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Row-wise Definition 1 (b): ``A[i] <= B[i]`` everywhere and ``<`` somewhere.

    Parameters
    ----------
    A, B : array_like, shape (..., k)
        Objective vectors, broadcast against each other.

    Returns
    -------
    ndarray of bool, shape (...)
        Whether each row of `A` dominates the matching row of `B`.

    Examples
    --------
    >>> dominates_rows([[1, 2], [1, 2]], [[1, 3], [1, 2]])
    array([ True, False])
    """
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    return np.all(A <= B, axis=-1) & np.any(A < B, axis=-1)


def _dominates(G: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(b, n): whether row j of `G` dominates row i of `B`."""
    le = np.ones((B.shape[0], G.shape[0]), dtype=bool)
    lt = np.zeros_like(le)
    for j in range(G.shape[1]):  # one objective at a time: 2-D comparisons are fast
        le &= G[None, :, j] <= B[:, None, j]
        lt |= G[None, :, j] < B[:, None, j]
    return le & lt


def _beats_strictly(G: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(b, n): whether row j of `G` is smaller than row i of `B` in every objective."""
    lt = np.ones((B.shape[0], G.shape[0]), dtype=bool)
    for j in range(G.shape[1]):
        lt &= G[None, :, j] < B[:, None, j]
    return lt


def _unbeaten(F: Sequence | np.ndarray, block: int, beats) -> np.ndarray:
    """Finite rows of `F` that no finite row beats, comparing `block` rows at a time."""
    F = np.asarray(F, dtype=float)
    finite = np.all(np.isfinite(F), axis=1)
    G = F[finite]
    keep = np.zeros(G.shape[0], dtype=bool)
    for lo in range(0, G.shape[0], block):
        keep[lo:lo + block] = ~np.any(beats(G, G[lo:lo + block]), axis=1)
    out = np.zeros(F.shape[0], dtype=bool)
    out[finite] = keep
    return out


def brute_nondominated(F: Sequence | np.ndarray, block: int = _BLOCK) -> np.ndarray:
    """Non-dominated mask by comparing every pair (Definitions 1 (b) and 2), in blocks.

    Rows holding NaN or inf are never non-dominated and dominate no other row.

    Parameters
    ----------
    F : array_like, shape (n, k)
        Objective vectors, one row per design.
    block : int
        Rows compared with all others at once.

    Returns
    -------
    ndarray of bool, shape (n,)
        True where no finite row dominates the (finite) row.

    Examples
    --------
    >>> brute_nondominated([[1, 1], [1, 1], [0, 2], [1, 2]])
    array([ True,  True,  True, False])
    """
    return _unbeaten(F, block, _dominates)


def brute_weakly_nondominated(F: Sequence | np.ndarray, block: int = _BLOCK) -> np.ndarray:
    """Rows that no other row beats strictly in every objective (O(n^2), in blocks).

    Rows holding NaN or inf are never weakly non-dominated and beat no other row.

    Parameters
    ----------
    F : array_like, shape (n, k)
        Objective vectors, one row per design.
    block : int
        Rows compared with all others at once.

    Returns
    -------
    ndarray of bool, shape (n,)
        True where no finite row is smaller in every objective.

    Examples
    --------
    >>> brute_weakly_nondominated([[0, 2], [1, 2], [1, 3]])
    array([ True,  True, False])
    """
    return _unbeaten(F, block, _beats_strictly)


def sweep_nondominated_2d(F: Sequence | np.ndarray) -> np.ndarray:
    """Exact non-dominated mask for two objectives by a sort and a running minimum.

    NaN counts as inf; rows that are not finite are never non-dominated. O(n log n), so it
    checks filters on sets too large for :func:`brute_nondominated`.

    Parameters
    ----------
    F : array_like, shape (n, 2)
        Objective vectors, one row per design.

    Returns
    -------
    ndarray of bool, shape (n,)
        The same mask as :func:`brute_nondominated`.

    Examples
    --------
    >>> sweep_nondominated_2d([[1, 1], [1, 1], [0, 2], [1, 2]])
    array([ True,  True,  True, False])
    """
    F = np.asarray(F, dtype=float)
    F = np.where(np.isnan(F), np.inf, F)
    finite = np.all(np.isfinite(F), axis=1)
    idx = np.flatnonzero(finite)
    order = idx[np.lexsort((F[idx, 1], F[idx, 0]))]
    f1, f2 = F[order, 0], F[order, 1]
    start = np.r_[True, f1[1:] != f1[:-1]]  # first of each run of equal f1 (smallest f2)
    run_start = np.maximum.accumulate(np.where(start, np.arange(f1.size), 0))
    cummin = np.minimum.accumulate(f2)
    before = np.where(run_start > 0, cummin[np.maximum(run_start - 1, 0)], np.inf)
    keep = (f2 < before) & (f2 == f2[run_start])
    out = np.zeros(F.shape[0], dtype=bool)
    out[order[keep]] = True
    return out


# ------------------------------------------------------------------ compiled against numpy

def assert_same_objectives(F_numpy: np.ndarray, F_compiled: np.ndarray,
                           names: Sequence[str] = ("t_p", "M_p", "e_IAE"),
                           rtol: float = 1e-9) -> None:
    """Assert that two implementations give the same objectives.

    The same rows are infinite and the same rows NaN; the finite values agree to `rtol`
    relative, the overshoot ``M_p`` relative to the peak ``1 + M_p`` (a zero overshoot
    has no relative error of its own).

    Parameters
    ----------
    F_numpy, F_compiled : ndarray, shape (n, k)
        The reference's objectives and those of the implementation under test.
    names : sequence of str
        The k objective names (``"M_p"`` gets the peak as its scale).
    rtol : float
        Largest relative difference allowed.

    Raises
    ------
    AssertionError
        Naming the worst relative difference of each objective.

    Examples
    --------
    >>> F = np.array([[0.2, 0.0, 1.5], [np.inf, np.inf, np.inf]])
    >>> assert_same_objectives(F, F * (1 + 1e-12))
    """
    for verdict in (np.isinf, np.isnan):
        np.testing.assert_array_equal(verdict(F_numpy).any(axis=1),
                                      verdict(F_compiled).any(axis=1))
    keep = np.all(np.isfinite(F_numpy), axis=1)
    a, b = F_numpy[keep], F_compiled[keep]
    scale = np.maximum(np.abs(a), np.abs(b))
    if "M_p" in names:
        j = list(names).index("M_p")
        scale[:, j] = 1.0 + np.maximum(np.abs(a[:, j]), np.abs(b[:, j]))
    worst = (np.abs(a - b) / np.maximum(scale, 1e-300)).max(axis=0, initial=0.0)
    assert np.all(worst <= rtol), dict(zip(names, worst, strict=True))


def box_designs(problem, n: int, seed: int) -> np.ndarray:
    """`n` designs drawn uniformly from a problem's box.

    Parameters
    ----------
    problem : object
        Anything with ``bounds`` (shape (q, 2)) and ``n_var``.
    n : int
        Number of designs.
    seed : int
        Seed of :func:`numpy.random.default_rng`.

    Returns
    -------
    ndarray, shape (n, q)
        The designs.

    Examples
    --------
    >>> from scmpaper.evaluation.testproblems import segment_problem
    >>> box_designs(segment_problem(), 4, seed=0).shape
    (4, 2)
    """
    lo, hi = problem.bounds.T
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, problem.n_var))


# ------------------------------------------------------------- problems with known answers

def face_problem() -> tuple[AnchorProblem, AnchorProblem]:
    """A problem whose Pareto set lies on a face of its box, and that set's own problem.

    The anchors of :func:`~scmpaper.evaluation.testproblems.triangle_problem` moved below
    the box (z = -3): every objective falls as z falls, so the Pareto set is the triangle
    of the anchors' (x, y) on the face z = -2.

    Returns
    -------
    problem, on_face : AnchorProblem
        The problem, and the anchor problem whose Pareto set (the triangle on the face)
        is the problem's (its ``pareto_distance`` measures the distance to it).

    Examples
    --------
    >>> problem, on_face = face_problem()
    >>> problem.anchors[:, 2], on_face.anchors[:, 2]
    (array([-3., -3., -3.]), array([-2., -2., -2.]))
    """
    triangle = triangle_problem()
    anchors = triangle.anchors.copy()
    anchors[:, 2] = -3.0
    on_face = anchors.copy()
    on_face[:, 2] = -2.0
    return AnchorProblem(anchors, triangle.bounds), AnchorProblem(on_face, triangle.bounds)


def zdt3(X: np.ndarray) -> np.ndarray:
    """ZDT3 in two variables with ``g = 1 + 9 (x2 - 1/2)^2``: a front in five pieces.

    Parameters
    ----------
    X : ndarray, shape (n, 2)
        Designs in the box [0, 1]^2.

    Returns
    -------
    ndarray, shape (n, 2)
        ``f1 = x1`` and ``f2 = g (1 - sqrt(f1 / g) - f1 / g sin(10 pi f1))``.

    Examples
    --------
    >>> zdt3(np.array([[0.0, 0.5]]))
    array([[0., 1.]])
    """
    g = 1 + 9 * (X[:, 1] - 0.5) ** 2
    f1 = X[:, 0]
    return np.column_stack([f1, g * (1 - np.sqrt(f1 / g) - f1 / g * np.sin(10 * np.pi * f1))])


def zdt3_set(n: int = 20001) -> np.ndarray:
    """The Pareto set of :func:`zdt3`, densely sampled.

    ``g > 1`` off the line ``x2 = 1/2`` raises f2 at equal f1, so the set is the
    non-dominated part of that line: `n` points of it, filtered by brute force.

    Parameters
    ----------
    n : int
        Points sampled on the line before filtering.

    Returns
    -------
    ndarray, shape (m, 2)
        The non-dominated points of the line, m <= n.

    Examples
    --------
    >>> S = zdt3_set(2001)
    >>> bool(np.all(S[:, 1] == 0.5)), S.shape[0] < 2001
    (True, True)
    """
    x = np.linspace(0.0, 1.0, n)
    X = np.column_stack([x, np.full(n, 0.5)])
    return X[brute_nondominated(zdt3(X))]


class SecondOrder:
    """An analytic loop: the unit step response of ``K w^2 / (s^2 + 2 zeta w s + w^2)``.

    The designs are ``(omega_n, zeta, K)`` with ``0 < zeta < 1``; the objectives are the
    peak time ``t_p = pi / w_d`` and the overshoot ``M_p = max(0, K (1 + e^{-pi zeta /
    sqrt(1 - zeta^2)}) - 1)``, both exact, and the IAE of the sampled response. The
    control shown is ``u = y' / w``. It stands in for a problem where a check must not
    depend on the package's numerics (the linked view's tests, the book's demo notebook).

    Examples
    --------
    >>> tp, mp = SecondOrder().peak(np.array([[2.0, 0.5, 1.0]]))
    >>> float(tp[0]), float(mp[0])  # doctest: +ELLIPSIS
    (1.81..., 0.16...)
    """

    variable_names = ("omega_n", "zeta", "K")
    objective_names = ("t_p", "M_p", "e_IAE")
    t_final = 10.0

    def response(self, x: Sequence[float], n_points: int = 4001) -> StepResponse:
        """Step response of one design on ``n_points`` samples of ``[0, t_final]``.

        Parameters
        ----------
        x : sequence of float
            ``(omega_n, zeta, K)``.
        n_points : int
            Number of time samples.

        Returns
        -------
        StepResponse
            Time, output and control.
        """
        w, z, k = np.asarray(x, dtype=float)
        t = np.linspace(0.0, self.t_final, n_points)
        wd, c = w * np.sqrt(1 - z**2), z / np.sqrt(1 - z**2)
        e = np.exp(-z * w * t)
        y = k * (1 - e * (np.cos(wd * t) + c * np.sin(wd * t)))
        u = k / np.sqrt(1 - z**2) * e * np.sin(wd * t)
        return StepResponse(t, y, u)

    def peak(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exact peak time and overshoot of a batch of designs.

        Parameters
        ----------
        X : array_like, shape (n, 3)
            Designs ``(omega_n, zeta, K)``.

        Returns
        -------
        t_p, M_p : ndarray, shape (n,)
            ``pi / (w sqrt(1 - zeta^2))`` and ``max(0, K (1 + e^{-pi zeta / sqrt(1 -
            zeta^2)}) - 1)``.
        """
        w, z, k = np.atleast_2d(np.asarray(X, dtype=float)).T
        tp = np.pi / (w * np.sqrt(1 - z**2))
        mp = np.maximum(0.0, k * (1 + np.exp(-np.pi * z / np.sqrt(1 - z**2))) - 1)
        return tp, mp

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Objectives of a batch: exact ``t_p`` and ``M_p``, and the trapezoid IAE.

        Parameters
        ----------
        X : array_like, shape (n, 3)
            Designs ``(omega_n, zeta, K)``.

        Returns
        -------
        ndarray, shape (n, 3)
            ``t_p``, ``M_p`` and the IAE of the response on 4001 samples.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        w, z, k = X.T
        t = np.linspace(0.0, self.t_final, 4001)
        wd, c = (w * np.sqrt(1 - z**2))[:, None], (z / np.sqrt(1 - z**2))[:, None]
        e = np.exp(-(z * w)[:, None] * t)
        y = k[:, None] * (1 - e * (np.cos(wd * t) + c * np.sin(wd * t)))
        return np.column_stack([*self.peak(X), np.trapezoid(np.abs(1 - y), t, axis=1)])
