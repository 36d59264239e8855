"""Non-dominance filter against brute force, moocore and pymoo."""

import moocore
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from scmpaper.cellmapping.pareto import dominates, nondominated, pareto_front
from scmpaper.testing import brute_nondominated, brute_weakly_nondominated


@st.composite
def objective_sets(draw, max_rows=40):
    k = draw(st.integers(1, 4))
    n = draw(st.integers(0, max_rows))
    integer = draw(st.booleans())
    if integer:  # few distinct values: ties and duplicates are frequent
        F = draw(arrays(np.int64, (n, k), elements=st.integers(0, 3))).astype(float)
    else:
        F = draw(arrays(np.float64, (n, k), elements=st.floats(-1e3, 1e3, allow_nan=False)))
    if n:
        bad = draw(st.lists(st.integers(0, n - 1), max_size=3))
        col = draw(st.integers(0, k - 1))
        value = draw(st.sampled_from([np.inf, np.nan, -np.inf]))
        F[bad, col] = value
        dup = draw(st.lists(st.integers(0, n - 1), max_size=5))
        F = np.vstack([F, F[dup]])
    return F


@settings(max_examples=300, deadline=None)
@given(objective_sets())
def test_matches_brute_force(F):
    assert np.array_equal(nondominated(F), brute_nondominated(F))


@settings(max_examples=50, deadline=None)
@given(objective_sets(max_rows=400))
def test_larger_sets_match_brute_force(F):
    assert np.array_equal(nondominated(F), brute_nondominated(F))


def test_prefilter_path_with_ties():
    # > 4 * 64 rows switches on the pre-filter for k >= 3; integer values make ties frequent
    rng = np.random.default_rng(3)
    for k in (3, 4):
        F = rng.integers(0, 6, size=(2000, k)).astype(float)
        F[rng.integers(0, 2000, 50), 0] = np.nan
        assert np.array_equal(nondominated(F), brute_nondominated(F))


def test_duplicates_kept_and_order_free():
    F = np.array([[1.0, 2.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0], [np.inf, 0.0]])
    assert nondominated(F).tolist() == [True, True, False, True, False]
    assert pareto_front(F).tolist() == [0, 1, 3]


def test_non_finite_rows_do_not_dominate():
    F = np.array([[np.inf, 0.0, 0.0], [np.nan, 0.0, 0.0], [1.0, 1.0, 1.0], [-np.inf, 0, 0]])
    assert nondominated(F).tolist() == [False, False, True, False]
    assert not nondominated(np.full((3, 2), np.nan)).any()


def test_one_objective():
    F = np.array([[3.0], [1.0], [1.0], [2.0]])
    assert nondominated(F).tolist() == [False, True, True, False]


def test_empty_and_bad_input():
    assert nondominated(np.zeros((0, 3))).shape == (0,)
    with pytest.raises(ValueError, match="F must have shape"):
        nondominated(np.zeros(5))
    with pytest.raises(ValueError, match="a and b"):
        dominates([1.0, 2.0], [1.0])


def test_dominates():
    assert dominates([1.0, 2.0], [1.0, 3.0])
    assert not dominates([1.0, 2.0], [1.0, 2.0])
    assert not dominates([1.0, 4.0], [2.0, 3.0])


@pytest.mark.parametrize(("n", "k"), [(200_000, 2), (1_000_000, 3), (200_000, 4)])
def test_random_clouds_against_moocore(n, k):
    F = np.random.default_rng(k).random((n, k))
    # keep_weakly=True keeps duplicates, as Definition 1 (b) does
    assert np.array_equal(nondominated(F), moocore.is_nondominated(F, keep_weakly=True))


def sphere_octant(n, k, seed):
    X = np.abs(np.random.default_rng(seed).normal(size=(n, k)))
    return X / np.linalg.norm(X, axis=1, keepdims=True)


def test_many_nondominated_points_against_moocore():
    # every point of a sphere octant is Pareto optimal: the worst case for a front-based filter
    X = sphere_octant(200_000, 3, 0)
    F = np.vstack([X, X[:1000] + 1e-3, X[:500]])  # some dominated rows and duplicates
    mask = nondominated(F)
    assert np.array_equal(mask, moocore.is_nondominated(F, keep_weakly=True))
    assert mask[:200_000].all()


@pytest.mark.slow
def test_million_sphere_points_against_moocore():
    F = sphere_octant(1_000_000, 3, 1)
    F[::7] *= 1.0001  # a seventh of the points is now dominated
    assert np.array_equal(nondominated(F), moocore.is_nondominated(F, keep_weakly=True))


def test_against_pymoo_sorting():
    rng = np.random.default_rng(7)
    for k in (2, 3, 4):
        F = np.vstack([rng.random((20_000, k)), sphere_octant(2_000, k, k)])
        front = NonDominatedSorting().do(F, only_non_dominated_front=True)
        assert np.array_equal(pareto_front(F), np.sort(front))


@settings(max_examples=300, deadline=None)
@given(objective_sets())
def test_weak_filter_matches_its_definition(F):
    weak = nondominated(F, kind="weak")
    assert np.array_equal(weak, brute_weakly_nondominated(F))
    assert np.all(weak[nondominated(F)])  # every Pareto point is weakly non-dominated


@pytest.mark.parametrize(("n", "k", "levels"), [(3000, 3, 4), (3000, 2, 0), (2000, 4, 3)])
def test_weak_filter_on_larger_sets_with_ties(n, k, levels):
    rng = np.random.default_rng(n + k)
    F = rng.integers(0, levels, (n, k)).astype(float) if levels else rng.random((n, k))
    assert np.array_equal(nondominated(F, kind="weak"), brute_weakly_nondominated(F))


def test_weak_filter_on_a_million_points_agrees_with_moocore():
    # a point is weakly dominated iff some Pareto point beats it strictly everywhere
    F = np.round(np.random.default_rng(7).random((1_000_000, 3)), 3)  # ties on a lattice
    P = F[moocore.is_nondominated(F, keep_weakly=True)]
    beaten = np.zeros(F.shape[0], dtype=bool)
    for p in P:
        beaten |= np.all(F > p, axis=1)
    assert np.array_equal(nondominated(F, kind="weak"), ~beaten)


def test_unknown_kind():
    with pytest.raises(ValueError, match="kind must be one of"):
        nondominated(np.zeros((2, 2)), kind="strict")
