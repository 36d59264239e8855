"""The continuous descent phase: it only improves, stays in the box, and reaches known sets."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import brute_nondominated, dominates_rows
from hypothesis import given, settings
from hypothesis import strategies as st

from scmpaper.cellmapping.hybrid import scm_descent
from scmpaper.cellmapping.polish import STOPS, polish
from scmpaper.cellmapping.scm import solve
from scmpaper.evaluation.testproblems import segment_problem, triangle_problem
from scmpaper.paper import pid_oscillator


class Counting:
    """An objective function that counts the rows it is asked for."""

    def __init__(self, fun):
        self.fun, self.n_rows = fun, 0

    def __call__(self, X):
        self.n_rows += len(X)
        return self.fun(X)


def test_reaches_the_triangle_from_scm_cells():
    p = triangle_problem()
    r = solve(p, p.bounds, (10, 10, 10), progress=False)
    out = polish(p, r.pareto_set, r.pareto_front, p.bounds, budget=60)
    assert p.pareto_distance(r.pareto_set).max() > 0.1  # the cells are off the set ...
    assert p.pareto_distance(out.X).max() <= 1e-6  # ... the descent puts them on it


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), budget=st.integers(0, 40))
def test_never_worse_never_outside_and_counted(seed, budget):
    p = pid_oscillator()
    rng = np.random.default_rng(seed)
    X0 = p.bounds[:, 0] + (p.bounds[:, 1] - p.bounds[:, 0]) * rng.random((30, 3))
    X0[:10, 0] = p.bounds[0, 1]  # on a face of the box
    fun = Counting(p.evaluate)
    out = polish(fun, X0, None, p.bounds, budget=budget)
    assert out.n_evaluations == fun.n_rows  # every evaluation is counted, the starts too
    assert np.all(out.evaluations <= budget)
    assert np.all(out.X >= p.bounds[:, 0]) and np.all(out.X <= p.bounds[:, 1])
    assert not np.any(dominates_rows(out.F0, out.F))  # the start never dominates the end
    moved = np.any(out.X != out.X0, axis=1)
    assert np.all(dominates_rows(out.F[moved], out.F0[moved]))  # a move improves
    np.testing.assert_array_equal(out.F[moved], p.evaluate(out.X[moved]))  # true values
    assert set(out.stop) <= set(STOPS)


def test_given_values_are_not_evaluated_again():
    p = segment_problem()
    X0 = np.array([[0.1, 0.9], [0.5, 0.1]])
    fun = Counting(p)
    out = polish(fun, X0, p(X0), p.bounds, budget=0)
    assert fun.n_rows == 0 and out.n_evaluations == 0
    np.testing.assert_array_equal(out.X, X0)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"budget": -1}, "budget"), ({"sigma": 1.5}, "sigma"), ({"beta": 0.0}, "beta"),
    ({"X": [[3.0, 0.0]]}, "in the box"), ({"h": 0.0}, "h"),
])
def test_bad_input(kwargs, match):
    p = segment_problem()
    args = {"X": [[0.5, 0.5]], "F": None, "bounds": p.bounds} | kwargs
    with pytest.raises(ValueError, match=match):
        polish(p, **args)


def test_history_and_archive_hold_every_evaluation():
    p = pid_oscillator()
    rng = np.random.default_rng(1)
    X0 = p.bounds[:, 0] + (p.bounds[:, 1] - p.bounds[:, 0]) * rng.random((20, 3))
    seen = []

    def fun(X):
        seen.append(np.array(X))
        return p.evaluate(X)

    out = polish(fun, X0, None, p.bounds, budget=20, h=1e-3, history=True)
    X_all = np.vstack(seen)
    F_all = p.evaluate(X_all)
    keep = brute_nondominated(F_all)
    np.testing.assert_array_equal(np.unique(out.archive_F, axis=0),
                                  np.unique(F_all[keep], axis=0))  # against brute force
    n = [c for c, _ in out.history]
    assert n[0] == 20 and n[-1] == out.n_evaluations == X_all.shape[0]
    assert np.all(np.diff(n) > 0)
    np.testing.assert_array_equal(out.history[-1][1], out.archive_F)


def test_scm_descent_counts_both_phases():
    p = triangle_problem()
    fun = Counting(p.evaluate)

    class Counted:
        bounds, divisions, refine = p.bounds, (6, 6, 6), ((3, 3, 3),)
        evaluate = staticmethod(fun)

    run = scm_descent(Counted(), budget=12)
    assert run.n_evaluations == fun.n_rows == run.scm.n_evaluations + run.polished.n_evaluations
    assert run.history[0][0] == run.scm.n_evaluations
    assert run.history[-1][0] == run.n_evaluations
    assert np.all(brute_nondominated(run.F))  # the archive is non-dominated


def test_a_plateau_does_not_stop_the_others():
    # f1 = 0 on the half x < 0.5 (a clipped overshoot's M_p = 0), f2 = |x - (0.2, 0.8)|^2:
    # from (0.3, 0.3) the descent must reach (0.2, 0.8) and keep f1 = 0 on the way.
    def f(X):
        X = np.asarray(X)
        return np.column_stack([np.maximum(X[:, 0] - 0.5, 0.0),
                                ((X - [0.2, 0.8]) ** 2).sum(1)])

    out = polish(f, [[0.3, 0.3]], None, [[0, 1], [0, 1]], budget=200)
    assert out.F[0, 0] == 0.0
    np.testing.assert_allclose(out.X[0], [0.2, 0.8], atol=1e-6)
