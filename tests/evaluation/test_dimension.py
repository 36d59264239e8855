"""Notebook 06's measures across q: the union front, the region of interest, the resolution."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scmpaper.evaluation.dimension import in_region, on_front, resolution, union_front
from scmpaper.testing import brute_nondominated


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10**6), k=st.integers(2, 4))
def test_the_union_is_the_nondominated_set_of_all_fronts(seed, k):
    rng = np.random.default_rng(seed)
    fronts = [rng.integers(0, 6, size=(rng.integers(1, 40), k)).astype(float) for _ in range(3)]
    fronts[0][0, 0] = np.inf  # a non-finite row is dropped, not kept
    every = np.concatenate(fronts)
    every = every[np.all(np.isfinite(every), axis=1)]
    expected = np.unique(every[brute_nondominated(every)], axis=0)
    union = union_front(fronts)
    np.testing.assert_array_equal(union, expected)
    # each front's share: its points that are union points (duplicates count in each front)
    for F in fronts:
        assert on_front(F, union) == sum(any(np.array_equal(f, u) for u in union) for f in F)


def test_region_and_resolution():
    F = np.array([[0.5, 2.0], [1.5, 0.5], [1.0, 1.0]])
    np.testing.assert_array_equal(in_region(F, [1.0, np.inf]), F[[0, 2]])
    assert resolution(10**6, 3) == pytest.approx(100.0)
    assert resolution(1e8, 8) == pytest.approx(10.0)


@pytest.mark.parametrize("call, match", [
    (lambda: union_front([np.zeros((0, 2))]), "at least one non-empty front"),
    (lambda: in_region(np.ones((2, 3)), [1.0, 1.0]), "upper must have 3 entries"),
    (lambda: on_front(np.ones((2, 2)), np.ones((2, 3))), "same k"),
    (lambda: resolution(1e8, 0), "q must be"),
    (lambda: resolution(-1.0, 3), "budget must be"),
])
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()
