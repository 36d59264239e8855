"""Hsu's unravelling: hand-built maps with known structure; vectorised == sequential."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scmpaper.cellmapping.unravel import cycle_mask, unravel, unravel_reference

BOTH = [unravel_reference, unravel]


@pytest.mark.parametrize("algo", BOTH)
def test_period_three_group_with_tail(algo):
    # 0 -> 1 -> 2 -> 0 is a 3-cycle; 3 -> 4 -> 0 and 5 -> 4 lead into it.
    image = [1, 2, 0, 4, 0, 4]
    r = algo(image)
    assert r.n_groups == 1
    np.testing.assert_array_equal(r.group, 1)
    np.testing.assert_array_equal(r.period, 3)
    np.testing.assert_array_equal(r.step, [0, 0, 0, 2, 1, 2])
    np.testing.assert_array_equal(r.periodic, [True, True, True, False, False, False])


@pytest.mark.parametrize("algo", BOTH)
def test_two_attractors_and_a_path_into_the_sink(algo):
    # Cell 0 is the sink. Attractor A: fixed point 3 (with 2 -> 3, 1 -> 2).
    # Attractor B: 2-cycle 5 <-> 6 (with 7 -> 5). Cells 8 -> 4 -> 0 run into the sink.
    image = [0, 2, 3, 3, 0, 6, 5, 5, 4]
    r = algo(image, sink=0)
    assert r.n_groups == 3
    np.testing.assert_array_equal(r.group, [1, 2, 2, 2, 1, 3, 3, 3, 1])
    np.testing.assert_array_equal(r.period, [1, 1, 1, 1, 1, 2, 2, 2, 1])
    np.testing.assert_array_equal(r.step, [0, 2, 1, 0, 1, 0, 0, 1, 2])


@pytest.mark.parametrize("algo", BOTH)
def test_sink_at_the_end_is_group_one(algo):
    image = [1, 1, 3, 3]  # two fixed points 1 and 3; 3 is the sink
    r = algo(image, sink=3)
    np.testing.assert_array_equal(r.group, [2, 2, 1, 1])
    r = algo(image)
    np.testing.assert_array_equal(r.group, [1, 1, 2, 2])


@pytest.mark.parametrize("algo", BOTH)
def test_empty_and_identity(algo):
    assert algo(np.zeros(0, dtype=int)).n_groups == 0
    r = algo(np.arange(5))
    np.testing.assert_array_equal(r.group, np.arange(1, 6))
    np.testing.assert_array_equal(r.step, 0)


@pytest.mark.parametrize("image, sink, match", [
    ([0, 2], None, "image"),
    ([0, -1], None, "image"),
    ([0.0, 1.0], None, "image"),
    ([[0]], None, "image"),
    ([1, 0], 0, "sink"),
    ([0, 0], 5, "sink"),
])
def test_bad_maps(image, sink, match):
    with pytest.raises(ValueError, match=match):
        unravel(np.asarray(image), sink)


@st.composite
def maps(draw):
    n = draw(st.integers(1, 60))
    image = np.array(draw(st.lists(st.integers(0, n - 1), min_size=n, max_size=n)))
    if draw(st.booleans()):  # many fixed points, as the cell maps produce
        fixed = np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n)))
        image = np.where(fixed, np.arange(n), image)
    sink = draw(st.one_of(st.none(), st.integers(0, n - 1)))
    if sink is not None:
        image[sink] = sink
    return image, sink


@settings(max_examples=300, deadline=None)
@given(maps())
def test_vectorised_equals_reference(case):
    image, sink = case
    a, b = unravel_reference(image, sink), unravel(image, sink)
    assert a.n_groups == b.n_groups
    np.testing.assert_array_equal(a.group, b.group)
    np.testing.assert_array_equal(a.period, b.period)
    np.testing.assert_array_equal(a.step, b.step)


@settings(max_examples=100, deadline=None)
@given(maps())
def test_cycle_mask_by_iteration(case):
    image, _ = case
    # A cell is periodic iff iterating the map n times from it returns to it at some point.
    n = image.size
    periodic = np.zeros(n, dtype=bool)
    for i in range(n):
        z = image[i]
        for _ in range(n):
            if z == i:
                periodic[i] = True
                break
            z = image[z]
    np.testing.assert_array_equal(cycle_mask(image), periodic)


def test_large_chain_map():
    # 10^5 cells in 100 chains of length 1000 that end in fixed points.
    n = 100_000
    image = np.arange(n) - 1
    image[::1000] = np.arange(0, n, 1000)
    r = unravel(image)
    assert r.n_groups == 100
    np.testing.assert_array_equal(r.step, np.arange(n) % 1000)
    np.testing.assert_array_equal(r.group, np.arange(n) // 1000 + 1)
