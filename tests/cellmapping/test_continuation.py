"""Continuation along the front (cellmapping.continuation.trace) on the triangle problem,
whose Pareto set (the triangle of the anchors) and front are known in closed form."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from scmpaper.cellmapping.continuation import trace
from scmpaper.evaluation.testproblems import triangle_problem
from scmpaper.testing import dominates_rows, face_problem

TRIANGLE = triangle_problem()
STEP = 0.05


class Counted:
    """The triangle's objectives, counting rows and checking each point is in the box."""

    def __init__(self, problem=TRIANGLE):
        self.problem, self.n, self.outside = problem, 0, 0

    def __call__(self, X):
        self.n += X.shape[0]
        lo, hi = self.problem.bounds[:, 0], self.problem.bounds[:, 1]
        self.outside += int(np.sum(np.any((X < lo) | (X > hi), axis=1)))
        return self.problem.evaluate(X)


def _true_front():
    S = TRIANGLE.pareto_sample(20_000)
    F = TRIANGLE(S)
    return S, F, F.min(axis=0), np.ptp(F, axis=0)


@pytest.fixture(scope="module")
def walk():
    fun = Counted()
    x0 = TRIANGLE.anchors.mean(axis=0, keepdims=True)
    S, F, ideal, span = _true_front()
    out = trace(fun, x0, fun(x0), TRIANGLE.bounds, step=STEP, ideal=ideal, span=span,
                budget=5_000, halve=False)
    return out, fun, S, F, ideal, span


def test_points_are_spaced_within_a_factor_of_two_of_the_step(walk):
    out, _, S, F, ideal, span = walk
    G = (out.F - ideal) / span
    assert G.shape[0] > 100
    nearest = cKDTree(G).query(G, k=2)[0][:, 1]
    assert nearest.min() >= STEP / 2  # no clumping
    # no gap: every front point away from the front's edges (all barycentric weights of
    # its design >= 0.15) has a walked point within twice the step
    a = TRIANGLE.anchors
    w = np.linalg.lstsq((a[1:] - a[0]).T, (S - a[0]).T, rcond=None)[0]  # (2, n)
    bary = np.vstack([1 - w.sum(axis=0), w])
    inner = np.all(bary >= 0.15, axis=0)
    gaps = cKDTree(G).query((F[inner] - ideal) / span)[0]
    assert gaps.max() <= 2 * STEP


def test_the_walk_stays_in_the_box_and_on_the_set(walk):
    out, fun, *_ = walk
    assert fun.outside == 0
    lo, hi = TRIANGLE.bounds[:, 0], TRIANGLE.bounds[:, 1]
    for X in (out.X, out.starts):
        assert np.all((X >= lo) & (X <= hi))
    assert np.median(TRIANGLE.pareto_distance(out.X)) < 0.01


def test_no_step_goes_back_behind_its_predecessor(walk):
    out, *_ = walk
    assert out.parents.size == out.X.shape[0]
    assert not dominates_rows(out.parent_F, out.F).any()  # or it was discarded
    assert out.stops["dominated"] >= 0


def test_every_evaluation_is_counted_differences_included(walk):
    out, fun, *_ = walk
    assert fun.n == out.n_evaluations + 1 <= 5_001  # the seed's own value, by the test
    assert sum(out.costs.values()) == out.n_evaluations
    assert out.costs["differences (seeds)"] == 3  # q differences of the one seed


def test_a_small_budget_is_never_exceeded():
    for budget in (0, 1, 7, 60):
        fun = Counted()
        x0 = TRIANGLE.anchors.mean(axis=0, keepdims=True)
        _, _, ideal, span = _true_front()
        out = trace(fun, x0, TRIANGLE(x0), TRIANGLE.bounds, step=STEP, ideal=ideal,
                    span=span, budget=budget)
        assert fun.n == out.n_evaluations <= budget


def test_on_a_face_the_active_set_holds_the_variable_at_its_bound():
    problem, on_face = face_problem()
    fun = Counted(problem)
    x0 = on_face.anchors.mean(axis=0, keepdims=True)  # on z = -2
    S = on_face.pareto_sample(5_000)
    F = problem(S)
    out = trace(fun, x0, problem(x0), problem.bounds, step=STEP, ideal=F.min(axis=0),
                span=np.ptp(F, axis=0), budget=3_000, halve=False)
    assert out.X.shape[0] > 50 and fun.outside == 0
    assert np.all(out.X[:, 2] == -2.0)  # exactly on the face, never off it


def test_bad_arguments_are_named_before_any_evaluation():
    fun = Counted()
    x0 = TRIANGLE.anchors[:1]
    for kwargs, name in (({"step": -1.0}, "step"), ({"budget": -5}, "budget"),
                         ({"span": [1.0, 0.0, 1.0]}, "span")):
        args = {"step": STEP, "ideal": [0, 0, 0], "span": [1, 1, 1], "budget": 10, **kwargs}
        with pytest.raises(ValueError, match=name):
            trace(fun, x0, TRIANGLE(x0), TRIANGLE.bounds, **args)
    assert fun.n == 0
