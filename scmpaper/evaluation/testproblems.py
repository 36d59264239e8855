"""Analytic test problems for the cell mapping method, each carrying its known answer.

Like pymoo problems, each has ``bounds`` (q, 2) and a vectorised ``evaluate(X (n, q)) -> (n, k)``
(also available as ``problem(X)``), plus what is known about its Pareto set:

* :class:`AnchorProblem`: ``f_i(x) = |x - a_i|^2``. Its Pareto set is the convex hull of the
  anchors ``a_i`` (a point x is Pareto optimal iff some convex combination of the gradients
  ``2 (x - a_i)`` vanishes); :func:`segment_problem` (2 objectives in 2-D: the segment
  ``[a1, a2]``) and :func:`triangle_problem` (3 objectives in 3-D: the triangle ``a1 a2 a3``)
  are the instances used in the tests and the benchmark;
* :class:`FonsecaFleming`: two objectives, q variables in ``[-4, 4]``, a non-convex (concave)
  front; its Pareto set is the diagonal segment ``x_1 = ... = x_q`` in
  ``[-1/sqrt(q), 1/sqrt(q)]``.

These are picklable module-level classes, so they can be sent to worker processes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._checks import as_bounds, as_designs, whole_number


def _segment_distance(X: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((X - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(X - (a + t[:, None] * ab), axis=1)


def _triangle_distance(X: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance of points X (n, q) to the filled triangle abc (any q >= 2)."""
    e1, e2 = b - a, c - a
    G = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
    st = np.linalg.solve(G, np.stack([(X - a) @ e1, (X - a) @ e2]))  # plane coordinates
    s, t = st
    inside = (s >= 0) & (t >= 0) & (s + t <= 1)
    foot = a + s[:, None] * e1 + t[:, None] * e2
    d_plane = np.linalg.norm(X - foot, axis=1)
    d_edges = np.minimum.reduce([_segment_distance(X, a, b), _segment_distance(X, b, c),
                                 _segment_distance(X, c, a)])
    return np.where(inside, d_plane, d_edges)


class AnchorProblem:
    """``f_i(x) = |x - a_i|^2`` for anchors ``a_1 ... a_k`` in a box; Pareto set = their hull.

    Parameters
    ----------
    anchors : array_like, shape (k, q)
        The anchors; k = 2 (segment) or k = 3 (triangle) for :meth:`pareto_distance`.
    bounds : array_like, shape (q, 2)
        The design box.
    """

    def __init__(self, anchors: Sequence[Sequence[float]] | np.ndarray,
                 bounds: Sequence[Sequence[float]] | np.ndarray) -> None:
        self.bounds = as_bounds(bounds)
        self.anchors = as_designs(anchors, self.bounds.shape[0], "anchors")
        if self.anchors.shape[0] not in (2, 3):
            raise ValueError(f"anchors must hold 2 or 3 points; got {self.anchors.shape[0]}")

    @property
    def n_var(self) -> int:
        return self.bounds.shape[0]

    @property
    def n_obj(self) -> int:
        return self.anchors.shape[0]

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Objectives (n, k) of designs X (n, q).

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs, one per row.

        Returns
        -------
        ndarray, shape (n, k)
            ``|x - a_i|^2`` for each anchor ``a_i``.
        """
        X = np.asarray(X, dtype=float).reshape(-1, self.n_var)
        return np.sum((X[:, None, :] - self.anchors[None, :, :]) ** 2, axis=2)

    __call__ = evaluate

    def pareto_distance(self, X: np.ndarray) -> np.ndarray:
        """Euclidean distance (n,) of designs X (n, q) to the true Pareto set.

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs, one per row.

        Returns
        -------
        ndarray, shape (n,)
            Distance to the segment (k = 2) or the filled triangle (k = 3) of the anchors.
        """
        X = np.asarray(X, dtype=float).reshape(-1, self.n_var)
        if self.n_obj == 2:
            return _segment_distance(X, *self.anchors)
        return _triangle_distance(X, *self.anchors)

    def pareto_sample(self, n: int = 1000) -> np.ndarray:
        """About n points (m, q) spread over the true Pareto set (a regular sample).

        Parameters
        ----------
        n : int
            Number of points wanted: exactly n on a segment, at least n on a triangle
            (a triangular lattice).

        Returns
        -------
        ndarray, shape (m, q)
        """
        n = whole_number(n, "n")
        a = self.anchors
        if self.n_obj == 2:
            t = np.linspace(0.0, 1.0, n)[:, None]
            return a[0] + t * (a[1] - a[0])
        m = int(np.ceil(np.sqrt(2 * n)))
        s, t = np.meshgrid(np.linspace(0, 1, m), np.linspace(0, 1, m))
        keep = s + t <= 1 + 1e-12
        s, t = s[keep][:, None], t[keep][:, None]
        return a[0] + s * (a[1] - a[0]) + t * (a[2] - a[0])


def segment_problem() -> AnchorProblem:
    """Two objectives in 2-D on ``[-2, 2]^2``; Pareto set the segment (-1, -0.5)-(1, 0.7)."""
    return AnchorProblem([[-1.0, -0.5], [1.0, 0.7]], [[-2.0, 2.0], [-2.0, 2.0]])


def triangle_problem() -> AnchorProblem:
    """Three objectives in 3-D on ``[-2, 2]^3``; Pareto set a tilted triangle inside the box."""
    return AnchorProblem([[-1.0, -0.8, -0.5], [1.2, -0.3, 0.4], [-0.2, 1.1, 0.9]],
                         [[-2.0, 2.0]] * 3)


class FonsecaFleming:
    """Fonseca-Fleming problem: 2 objectives, q variables in ``[-4, 4]``, concave front.

    ``f_1 = 1 - exp(-sum (x_j - 1/sqrt(q))^2)``, ``f_2 = 1 - exp(-sum (x_j + 1/sqrt(q))^2)``.
    The Pareto set is the segment ``x_1 = ... = x_q = t``, ``|t| <= 1/sqrt(q)``.

    Parameters
    ----------
    n_var : int
        Number of design variables q, >= 1.
    """

    def __init__(self, n_var: int = 2) -> None:
        self.n_var = whole_number(n_var, "n_var", minimum=1)
        self.bounds = np.array([[-4.0, 4.0]] * self.n_var)
        c = 1.0 / np.sqrt(self.n_var)
        self.anchors = np.array([np.full(self.n_var, -c), np.full(self.n_var, c)])

    n_obj = 2

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Objectives (n, 2) of designs X (n, q).

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs, one per row.

        Returns
        -------
        ndarray, shape (n, 2)
            ``f_1`` and ``f_2``, in ``[0, 1)``.
        """
        X = np.asarray(X, dtype=float).reshape(-1, self.n_var)
        c = 1.0 / np.sqrt(self.n_var)
        return np.column_stack([1.0 - np.exp(-np.sum((X - c) ** 2, axis=1)),
                                1.0 - np.exp(-np.sum((X + c) ** 2, axis=1))])

    __call__ = evaluate

    def pareto_distance(self, X: np.ndarray) -> np.ndarray:
        """Euclidean distance (n,) of designs X (n, q) to the true Pareto set.

        Parameters
        ----------
        X : array_like, shape (n, q)
            Designs, one per row.

        Returns
        -------
        ndarray, shape (n,)
        """
        X = np.asarray(X, dtype=float).reshape(-1, self.n_var)
        return _segment_distance(X, *self.anchors)

    def pareto_sample(self, n: int = 1000) -> np.ndarray:
        """n points (n, q) evenly spread over the true Pareto set.

        Parameters
        ----------
        n : int
            Number of points, >= 1.

        Returns
        -------
        ndarray, shape (n, q)
            From ``t = -1/sqrt(q)`` to ``t = 1/sqrt(q)`` on the diagonal.
        """
        t = np.linspace(0.0, 1.0, whole_number(n, "n"))[:, None]
        return self.anchors[0] + t * (self.anchors[1] - self.anchors[0])
