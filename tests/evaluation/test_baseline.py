"""pymoo baseline: quality on analytic fronts, the penalty for non-finite objectives, budgets."""

import moocore
import numpy as np
import pytest

from scmpaper.cellmapping.pareto import nondominated
from scmpaper.evaluation import baseline, indicators
from scmpaper.evaluation.testproblems import segment_problem, triangle_problem


def analytic_segment_front(n=2001):
    """Front of f_i = |x - a_i|^2 on the segment [a_1, a_2]: (t^2 L^2, (1 - t)^2 L^2)."""
    p = segment_problem()
    L2 = float(np.sum((p.anchors[1] - p.anchors[0]) ** 2))
    t = np.linspace(0.0, 1.0, n)
    return np.column_stack([t**2 * L2, (1 - t) ** 2 * L2])


class Counting:
    """A problem that counts the designs it evaluates and is +inf where x_0 > 0.5."""

    def __init__(self, inner, cut=0.5, value=np.inf):
        self.inner, self.cut, self.value = inner, cut, value
        self.bounds = inner.bounds
        self.n_obj = inner.n_obj
        self.rows = 0

    def evaluate(self, X):
        X = np.asarray(X, dtype=float)
        self.rows += X.shape[0]
        F = self.inner.evaluate(X)
        F[X[:, 0] > self.cut] = self.value
        return F


def test_nsga2_reaches_the_analytic_front():
    p = segment_problem()
    X, F, history = baseline.run_moea(p, "nsga2", 3000, seed=1, pop_size=40)
    ref = analytic_segment_front()
    assert indicators.igd(F, ref) < 0.02  # front spans ~5.4 in each objective
    # The designs found lie near the analytic Pareto set, the segment [a_1, a_2] (the archive
    # keeps every design no evaluated one dominates, a few slightly off the set).
    assert np.median(p.pareto_distance(X)) < 0.05
    # Quality improves with evaluations (archive: never gets worse in IGD+).
    igds = [indicators.igd_plus(Fh, ref) for _, Fh in history]
    assert igds[-1] < igds[0]
    assert all(b <= a + 1e-12 for a, b in zip(igds, igds[1:], strict=False))


def test_archive_is_nondominated_and_consistent():
    p = triangle_problem()
    X, F, history = baseline.run_moea(p, "nsga3", 1500, seed=3, pop_size=60)
    assert np.allclose(p.evaluate(X), F)
    assert np.all(nondominated(F))
    assert history[-1][0] == 1500
    np.testing.assert_array_equal(history[-1][1], F)


@pytest.mark.parametrize("algorithm", baseline.ALGORITHMS)
def test_budget_is_exact(algorithm):
    # 517 is not a multiple of any population size: the last generation is cut.
    prob = Counting(triangle_problem(), cut=10.0)
    X, F, history = baseline.run_moea(prob, algorithm, 517, seed=0, pop_size=24)
    assert prob.rows == 517
    counts = [n for n, _ in history]
    assert counts[-1] == 517
    assert counts == sorted(set(counts))
    assert X.shape[0] == F.shape[0] > 0


def test_same_seed_same_result():
    p = segment_problem()
    a = baseline.run_moea(p, "nsga2", 400, seed=7, pop_size=20)
    b = baseline.run_moea(p, "nsga2", 400, seed=7, pop_size=20)
    c = baseline.run_moea(p, "nsga2", 400, seed=8, pop_size=20)
    np.testing.assert_array_equal(a[1], b[1])
    assert a[1].shape != c[1].shape or not np.array_equal(a[1], c[1])


@pytest.mark.parametrize("value", [np.inf, np.nan])
def test_wrapper_penalises_non_finite_rows(value):
    prob = Counting(segment_problem(), cut=0.0, value=value)
    wrapper = baseline.PymooProblem(prob, penalty=1e6)
    X = np.array([[-1.0, 0.0], [1.0, 0.0], [0.5, -1.0]])
    out = wrapper.evaluate(X, return_as_dictionary=True)
    assert np.all(np.isfinite(out["F"]))
    np.testing.assert_array_equal(out["F"][1:], 1e6)
    np.testing.assert_allclose(out["F"][0], segment_problem().evaluate(X[:1])[0])
    np.testing.assert_array_equal(out["G"][:, 0], [0.0, 1.0, 1.0])
    assert wrapper.n_evaluations == 3 and wrapper.n_penalised == 2


@pytest.mark.parametrize("algorithm", ["nsga2", "moead"])
def test_infinite_region_is_avoided(algorithm):
    # Half the box is infeasible (+inf); the true front there is lost, the rest survives.
    prob = Counting(segment_problem(), cut=0.0)
    X, F, _ = baseline.run_moea(prob, algorithm, 2000, seed=2, pop_size=30)
    assert np.all(np.isfinite(F)) and np.all(X[:, 0] <= 0.0)
    # The feasible part of the analytic front: x_0 <= 0 on the segment means t <= 1/2.
    ref = analytic_segment_front()
    ref = ref[: ref.shape[0] // 2 + 1]
    assert indicators.igd_plus(F, ref) < 0.05


def test_population_front_option():
    p = segment_problem()
    X, F, history = baseline.run_moea(p, "nsga2", 800, seed=1, pop_size=20, archive=False)
    assert F.shape[0] <= 20 and np.all(nondominated(F))
    assert np.allclose(p.evaluate(X), F)


def test_moocore_hypervolume_matches_ours():
    # The notebook uses moocore's fast HV; check it agrees with the exact sweep of indicators.
    rng = np.random.default_rng(0)
    F = rng.random((300, 3))
    r = np.full(3, 1.1)
    assert moocore.hypervolume(F, ref=r) == pytest.approx(indicators.hypervolume(F, r), rel=1e-12)
    assert moocore.igd_plus(F[:50], ref=F[50:]) == pytest.approx(
        indicators.igd_plus(F[:50], F[50:]), rel=1e-12)


def test_bad_input():
    p = segment_problem()
    with pytest.raises(ValueError, match="algorithm"):
        baseline.run_moea(p, "nsga9", 100, seed=0)
    with pytest.raises(ValueError, match="seed"):
        baseline.run_moea(p, "nsga2", 100, seed=None)
    with pytest.raises(ValueError, match="n_evaluations"):
        baseline.run_moea(p, "nsga2", 10, seed=0, pop_size=20)
    with pytest.raises(ValueError, match="penalty"):
        baseline.PymooProblem(p, penalty=np.inf)
