"""CellGrid: index arithmetic checked against direct per-cell formulas and brute force."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scmpaper.cellmapping.grid import SINK, CellGrid

BOUNDS = [[-1.0, 2.0], [0.0, 1.0], [10.0, 50.0]]
DIVS = [3, 4, 5]


def test_flat_index_is_c_order_like_numpy():
    g = CellGrid(BOUNDS, DIVS)
    multi = np.array(list(itertools.product(*(range(d) for d in DIVS))))
    flat = g.flat_index(multi)
    np.testing.assert_array_equal(flat, np.ravel_multi_index(multi.T, DIVS))
    np.testing.assert_array_equal(g.multi_index(flat), multi)
    assert g.n_cells == 60
    np.testing.assert_allclose(g.widths, [1.0, 0.25, 8.0])


def test_centres_and_locate():
    g = CellGrid(BOUNDS, DIVS)
    cells = g.all_cells()
    m = g.multi_index(cells)
    lo = np.array(BOUNDS)[:, 0]
    np.testing.assert_allclose(g.centres(cells), lo + (m + 0.5) * g.widths)
    np.testing.assert_array_equal(g.locate(g.centres(cells)), cells)


def test_locate_half_open_cells_and_sink():
    g = CellGrid([[0.0, 1.0]], [4])
    x = np.array([0.0, 0.25, 0.2499, 0.5, 0.99, 1.0, -1e-9, 1.0 + 1e-9, np.nan, np.inf])
    expected = [0, 1, 0, 2, 3, 3, SINK, SINK, SINK, SINK]
    np.testing.assert_array_equal(g.locate(x[:, None]), expected)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=2, max_size=2), st.integers(1, 7), st.integers(1, 7))
def test_locate_agrees_with_per_axis_search(point, n1, n2):
    g = CellGrid([[-2.0, 2.0], [-1.0, 1.5]], [n1, n2])
    cell = g.locate(np.array([point]))[0]
    edges = [np.linspace(-2, 2, n1 + 1), np.linspace(-1, 1.5, n2 + 1)]
    idx = []
    for x, e in zip(point, edges, strict=True):
        if x < e[0] or x > e[-1]:
            idx = None
            break
        # Last edge <= x, with the upper boundary in the last cell.
        idx.append(min(int(np.searchsorted(e, x, side="right")) - 1, len(e) - 2))
    if idx is None:
        assert cell == SINK
    else:
        # Rounding of the edges may move a point on an edge by one cell; accept only
        # disagreement within floating point distance of an edge.
        if cell != idx[0] * n2 + idx[1]:
            near = [np.min(np.abs(e - x)) for x, e in zip(point, edges, strict=True)]
            assert min(near) < 1e-12


def test_neighbours_match_brute_force():
    g = CellGrid(BOUNDS, DIVS)
    cells = g.all_cells()
    m = g.multi_index(cells)
    full = g.neighbours(cells)
    axis = g.axis_neighbours(cells)
    assert full.shape == (60, 26) and axis.shape == (60, 6)
    cheb = np.max(np.abs(m[:, None, :] - m[None, :, :]), axis=2)
    manh = np.sum(np.abs(m[:, None, :] - m[None, :, :]), axis=2)
    for i in cells:
        want_full = set(np.flatnonzero(cheb[i] == 1))
        got_full = set(full[i][full[i] != SINK])
        assert got_full == want_full
        assert set(axis[i][axis[i] != SINK]) == set(np.flatnonzero(manh[i] == 1))
        assert np.sum(full[i] == SINK) == 26 - len(want_full)
    # Column order of the axis neighbours: -e1, +e1, -e2, ...
    c = g.flat_index([[1, 1, 1]])[0]
    np.testing.assert_array_equal(g.multi_index(g.axis_neighbours([c])[0]),
                                  [[0, 1, 1], [2, 1, 1], [1, 0, 1], [1, 2, 1], [1, 1, 0],
                                   [1, 1, 2]])


def test_subdivide_gives_subcells_inside_parents():
    g = CellGrid(BOUNDS, DIVS)
    parents = np.array([0, 7, 59])
    fine, sub = g.subdivide(parents, [2, 3, 1])
    np.testing.assert_array_equal(fine.divisions, [6, 12, 5])
    assert sub.size == 3 * 6 and np.unique(sub).size == sub.size
    np.testing.assert_array_equal(np.sort(np.unique(g.locate(fine.centres(sub)))), parents)
    np.testing.assert_array_equal(np.bincount(g.parent(fine, sub), minlength=60)[parents], 6)
    # Together the subcells of all cells are every cell of the finer grid.
    _, all_sub = g.subdivide(g.all_cells(), 3)
    np.testing.assert_array_equal(all_sub, CellGrid(BOUNDS, [9, 12, 15]).all_cells())


def test_odd_subdivision_keeps_parent_centre():
    g = CellGrid(BOUNDS, DIVS)
    fine, sub = g.subdivide([17], [3, 3, 3])
    assert np.any(np.all(np.isclose(fine.centres(sub), g.centres([17])), axis=1))


@pytest.mark.parametrize("bounds, divisions, name", [
    ([[1.0, 1.0]], [3], "bounds"),
    ([[2.0, 1.0]], [3], "bounds"),
    ([[0.0, np.inf]], [3], "bounds"),
    ([[0.0, np.nan]], [3], "bounds"),
    ([0.0, 1.0], [3], "bounds"),
    ([[0.0, 1.0]], [0], "divisions"),
    ([[0.0, 1.0]], [2.5], "divisions"),
    ([[0.0, 1.0]], [1, 2], "divisions"),
])
def test_bad_grid_arguments(bounds, divisions, name):
    with pytest.raises(ValueError, match=name):
        CellGrid(bounds, divisions)


@pytest.mark.parametrize("factors", [0, [1, 0], [2, 1.5], [1, 2, 3]])
def test_bad_factors(factors):
    g = CellGrid([[0, 1], [0, 1]], [2, 2])
    with pytest.raises(ValueError, match="factors"):
        g.subdivide([0], factors)


def test_invalid_cells_rejected():
    g = CellGrid([[0, 1]], [4])
    with pytest.raises(ValueError, match="cells"):
        g.centres([4])
    assert g.centres([]).shape == (0, 1)
