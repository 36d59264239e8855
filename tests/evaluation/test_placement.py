"""Designs placed against a front: the additive epsilon against brute force, dominance."""

from types import SimpleNamespace

import numpy as np
import pytest

from scmpaper.cellmapping.pareto import nondominated
from scmpaper.evaluation.normalisation import ideal_nadir, normalise
from scmpaper.evaluation.placement import epsilon_to_front, place


def _random_front(rng, m, k):
    pts = rng.random((m, k))
    return pts[nondominated(pts)]


def _brute_epsilon(a, front):
    """max_p min_i (a_i - p_i) by two loops, in normalised objectives."""
    lo, hi = ideal_nadir(front)
    span = np.where(hi > lo, hi - lo, 1.0)
    best = -np.inf
    for p in front:
        best = max(best, min((a[i] - p[i]) / span[i] for i in range(a.size)))
    return best


def _brute_zitzler(front, a):
    """Zitzler et al.'s I_eps+(P, {a}): the smallest shift of P weakly dominating a."""
    lo, hi = ideal_nadir(front)
    span = np.where(hi > lo, hi - lo, 1.0)
    return min(max((p[i] - a[i]) / span[i] for i in range(a.size)) for p in front)


@pytest.mark.parametrize("seed", range(5))
def test_epsilon_equals_brute_force_on_random_fronts(seed):
    rng = np.random.default_rng(seed)
    k = 2 + seed % 3
    front = _random_front(rng, 200, k)
    A = rng.random((40, k)) * 1.4 - 0.2
    eps = epsilon_to_front(A, front)
    for a, e in zip(A, eps, strict=True):
        assert e == pytest.approx(_brute_epsilon(a, front), abs=1e-12)
        assert e == pytest.approx(-_brute_zitzler(front, a), abs=1e-12)


def test_epsilon_is_zero_on_the_front_and_positive_behind_it():
    rng = np.random.default_rng(7)
    front = _random_front(rng, 300, 3)
    assert np.all(epsilon_to_front(front, front) == 0.0)
    shifted = front + rng.uniform(0.01, 0.1, front.shape)  # every objective worse
    assert np.all(epsilon_to_front(shifted, front) > 0)
    lo, hi = ideal_nadir(front)
    ahead = lo - 0.05 * (hi - lo)  # better than the ideal point in every objective
    # ahead of the ideal by 0.05 in every normalised objective: a front design would have
    # to improve by at least that much everywhere to be as good
    assert epsilon_to_front(ahead[None], front)[0] <= -0.05


def test_non_finite_designs():
    front = np.array([[0.0, 1.0], [1.0, 0.0]])
    eps = epsilon_to_front([[np.inf, np.inf], [np.nan, np.nan]], front)
    assert np.isposinf(eps[0]) and np.isnan(eps[1])
    with pytest.raises(ValueError, match="shape"):
        epsilon_to_front([[0.0, 1.0, 2.0]], front)


class _Quadratic:
    """Two objectives |x - a|^2, |x - b|^2 in the plane (Pareto set: the segment a-b)."""

    n_var = 2

    def evaluate(self, X):
        X = np.atleast_2d(np.asarray(X, float))
        a, b = np.array([0.0, 0.0]), np.array([1.0, 0.0])
        return np.column_stack([((X - a) ** 2).sum(1), ((X - b) ** 2).sum(1)])


def test_place_dominators_and_margins_against_brute_force():
    problem = _Quadratic()
    t = np.linspace(0, 1, 41)
    S = np.column_stack([t, np.zeros_like(t)])
    result = SimpleNamespace(pareto_set=S, pareto_front=problem.evaluate(S))
    designs = {"on the front": S[10], "above the segment": [0.3, 0.4],
               "between centres": [0.3125, 0.0], "unstable": [np.nan, np.nan]}
    problem_nan = _Quadratic()
    pl = place(problem_nan, {k: v for k, v in designs.items() if k != "unstable"}, result)
    F = result.pareto_front
    lo, hi = ideal_nadir(F)
    for i in range(len(pl.labels)):
        a = pl.F[i]
        dom = [j for j in range(F.shape[0]) if np.all(F[j] <= a) and np.any(F[j] < a)]
        assert sorted(pl.dominators[i].tolist()) == dom
        margins = [float(np.min(normalise(a[None], lo, hi) - normalise(F[j][None], lo, hi)))
                   for j in pl.dominators[i]]
        assert margins == sorted(margins, reverse=True)
        assert pl.margins[i] == pytest.approx(margins)
        assert pl.dominated[i] == bool(dom)
    on, above, between = range(3)
    assert pl.epsilon[on] == 0 and not pl.dominated[on]
    assert pl.epsilon[above] > 0 and pl.dominated[above]
    assert pl.epsilon[between] < 0 and not pl.dominated[between]  # off the lattice
    b = pl.best(above)
    assert np.all(pl.gain(above) == pl.F[above] - F[b]) and np.all(pl.gain(above) > 0)
    assert pl.best(on) is None and np.all(np.isnan(pl.gain(on)))


def test_place_keeps_indices_of_the_result_when_rows_are_infinite():
    problem = _Quadratic()
    S = np.array([[0.2, 0.0], [9.0, 9.0], [0.8, 0.0]])
    F = problem.evaluate(S)
    F[1] = np.inf  # an unstable cell in the result
    pl = place(problem, [[0.5, 0.5]], SimpleNamespace(pareto_set=S, pareto_front=F))
    assert set(pl.dominators[0].tolist()) <= {0, 2}
    assert np.array_equal(pl.front, F)


def test_place_checks_its_input():
    problem = _Quadratic()
    S = np.array([[0.2, 0.0], [0.8, 0.0]])
    result = SimpleNamespace(pareto_set=S, pareto_front=problem.evaluate(S))
    with pytest.raises(ValueError, match="2 values each"):
        place(problem, [[0.1, 0.2, 0.3]], result)
    with pytest.raises(ValueError, match="one name per design"):
        place(problem, [[0.1, 0.2]], result, labels=["a", "b"])
    with pytest.raises(ValueError, match="do not match"):
        place(problem, [[0.1, 0.2]], SimpleNamespace(pareto_set=S[:1],
                                                     pareto_front=result.pareto_front))
