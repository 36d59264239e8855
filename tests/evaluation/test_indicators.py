"""Indicators against pymoo / moocore, scipy and brute-force definitions."""

import moocore
import numpy as np
import pytest
from pymoo.indicators.gd import GD
from pymoo.indicators.hv import HV
from pymoo.indicators.igd import IGD
from pymoo.indicators.igd_plus import IGDPlus
from scipy.spatial.distance import cdist, directed_hausdorff

from scmpaper.evaluation.indicators import (
    averaged_hausdorff,
    gd,
    hausdorff,
    hypervolume,
    igd,
    igd_plus,
)
from scmpaper.evaluation.normalisation import ideal_nadir, normalise, normalised_front


def front_sets(seed, k, n=300, m=500):
    rng = np.random.default_rng(seed)
    X = np.abs(rng.normal(size=(m, k)))
    ref = X / np.linalg.norm(X, axis=1, keepdims=True)
    A = ref[rng.integers(0, m, n)] + rng.normal(scale=0.05, size=(n, k))
    return A, ref


def with_bad_rows(A):
    B = A.copy()
    B[::17, 0] = np.inf
    B[5::23, -1] = np.nan
    return B, np.all(np.isfinite(B), axis=1)


@pytest.mark.parametrize("k", [2, 3, 4])
def test_distances_match_pymoo_and_brute_force(k):
    A, ref = front_sets(k, k)
    B, ok = with_bad_rows(A)
    D = cdist(ref, A[ok])
    assert igd(B, ref) == pytest.approx(IGD(ref)(A[ok]), rel=1e-12)
    assert igd(B, ref) == pytest.approx(D.min(axis=1).mean(), rel=1e-12)
    assert gd(B, ref) == pytest.approx(GD(ref)(A[ok]), rel=1e-12)
    assert gd(B, ref) == pytest.approx(D.min(axis=0).mean(), rel=1e-12)
    plus = np.sqrt((np.maximum(A[ok][None] - ref[:, None], 0) ** 2).sum(axis=2)).min(axis=1)
    assert igd_plus(B, ref) == pytest.approx(IGDPlus(ref)(A[ok]), rel=1e-12)
    assert igd_plus(B, ref) == pytest.approx(plus.mean(), rel=1e-12)


def test_igd_plus_chunks_and_dominating_points():
    # many reference points force several chunks; points dominating the reference are at 0
    rng = np.random.default_rng(1)
    ref = rng.random((30_000, 3))
    A = rng.random((400, 3))
    assert igd_plus(A, ref) == pytest.approx(moocore.igd_plus(A, ref=ref), rel=1e-12)
    assert igd_plus(ref.min(axis=0, keepdims=True) - 1e-9, ref) == 0.0


def test_hausdorff_against_scipy():
    A, ref = front_sets(5, 3)
    B, ok = with_bad_rows(A)
    expected = max(directed_hausdorff(A[ok], ref)[0], directed_hausdorff(ref, A[ok])[0])
    assert hausdorff(B, ref) == pytest.approx(expected, rel=1e-12)
    assert hausdorff(ref, B) == pytest.approx(expected, rel=1e-12)
    assert hausdorff(np.zeros((0, 3)), ref) == np.inf
    assert hausdorff(np.zeros((0, 3)), np.zeros((0, 3))) == 0.0


@pytest.mark.parametrize("p", [1, 2])
def test_averaged_hausdorff_against_moocore(p):
    A, ref = front_sets(6, 3)
    assert averaged_hausdorff(A, ref, p=p) == pytest.approx(
        moocore.avg_hausdorff_dist(A, ref, p=p), rel=1e-12
    )


@pytest.mark.parametrize("k", [2, 3])
@pytest.mark.parametrize("integer", [False, True])
def test_hypervolume_against_pymoo(k, integer):
    rng = np.random.default_rng(10 * k + integer)
    for _ in range(5):
        F = rng.integers(0, 8, (400, k)).astype(float) if integer else rng.random((400, k))
        r = F.max(axis=0) + rng.random(k)
        B, ok = with_bad_rows(F)
        assert hypervolume(B, r) == pytest.approx(HV(ref_point=r)(F[ok]), rel=1e-12)


def test_hypervolume_front_with_many_points():
    X = np.abs(np.random.default_rng(2).normal(size=(3000, 3)))
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    r = np.full(3, 1.1)
    assert hypervolume(X, r) == pytest.approx(moocore.hypervolume(X, ref=r), rel=1e-12)


def test_hypervolume_analytic():
    r = np.array([4.0, 4.0, 4.0])
    # two boxes: inclusion-exclusion
    F = np.array([[1.0, 2.0, 3.0], [2.0, 1.0, 2.0]])
    expected = 3 * 2 * 1 + 2 * 3 * 2 - 2 * 2 * 1
    assert hypervolume(F, r) == pytest.approx(expected, rel=1e-15)
    # a point on or beyond the reference bounds nothing; 1-D is a length
    assert hypervolume(np.array([[1.0, 4.0, 1.0]]), r) == 0.0
    assert hypervolume(np.array([[3.0], [1.5]]), [2.0]) == 0.5
    assert hypervolume(np.array([[1.0, 3.0], [3.0, 1.0], [2.0, 2.0]]), [4.0, 4.0]) == 6.0
    assert hypervolume(np.zeros((0, 2)), [1.0, 1.0]) == 0.0


def test_normalise():
    F = np.array([[1.0, 10.0], [3.0, 30.0], [np.inf, 20.0]])
    N = normalise(F, [1.0, 10.0], [3.0, 30.0])
    np.testing.assert_allclose(N[:2], [[0.0, 0.0], [1.0, 1.0]])
    assert N[2, 0] == np.inf and N[2, 1] == 0.5


def test_flat_axis_is_shifted_not_scaled():
    # one rule for every caller: a constant objective sits at 0, others keep its units
    F = np.array([[1.0, 5.0], [3.0, 5.0]])
    Fn, ideal, nadir = normalised_front(F)
    np.testing.assert_array_equal(Fn, [[0.0, 0.0], [1.0, 0.0]])
    np.testing.assert_array_equal(normalise([[2.0, 7.5]], ideal, nadir), [[0.5, 2.5]])
    np.testing.assert_array_equal(ideal_nadir([[1.0, np.inf], [2.0, 3.0]])[1], [2.0, 3.0])
    with pytest.raises(ValueError, match="at least one finite row"):
        ideal_nadir(np.full((2, 2), np.nan))


def test_empty_and_bad_input():
    ref = np.eye(2)
    assert igd(np.zeros((0, 2)), ref) == np.inf
    assert igd_plus(np.full((3, 2), np.nan), ref) == np.inf
    assert gd(np.zeros((0, 2)), ref) == np.inf
    with pytest.raises(ValueError, match="ref must hold at least one finite row"):
        igd(ref, np.full((2, 2), np.inf))
    with pytest.raises(ValueError, match="A must have 2 objective columns"):
        igd(np.zeros((3, 3)), ref)
    with pytest.raises(ValueError, match="ref_point must have shape"):
        hypervolume(ref, [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="k <= 3"):
        hypervolume(np.zeros((2, 4)), np.ones(4))
    with pytest.raises(ValueError, match="nadir must be >= ideal"):
        normalise(ref, [0.0, 1.0], [1.0, 0.5])
    with pytest.raises(ValueError, match="p must be"):
        averaged_hausdorff(ref, ref, p=0.5)
