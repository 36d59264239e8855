"""Finite-difference Jacobian and the cell maps, against analytic gradients and brute force."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from scmpaper.cellmapping.cellmap import (
    descent_map,
    dominance_map,
    fd_jacobian,
    positions,
)
from scmpaper.cellmapping.grid import SINK, CellGrid
from scmpaper.evaluation.testproblems import segment_problem, triangle_problem
from scmpaper.testing import dominates_rows

# f(x) = [x^T A x + b x, (x - c)^2 summed]: quadratics, so central differences are exact and
# one-sided ones are off by exactly h f''/2.
A = np.array([[2.0, 0.5], [0.5, 1.0]])
B = np.array([1.0, -3.0])
C = np.array([0.3, -0.2])


def quad(X):
    return np.column_stack([np.einsum("ni,ij,nj->n", X, A, X) + X @ B,
                            np.sum((X - C) ** 2, axis=1)])


def quad_grad(X):
    return np.stack([X @ (A + A.T) + B, 2 * (X - C)], axis=1)  # (n, k, q)


def quad_hess_diag():
    return np.array([np.diag(A + A.T), [2.0, 2.0]])  # (k, q)


GRID = CellGrid([[-1.0, 1.0], [0.0, 3.0]], [8, 6])


def test_positions():
    cells = np.array([2, 5, 9])
    np.testing.assert_array_equal(positions(cells, np.array([5, 3, SINK, 9, 2, 10])),
                                  [1, -1, -1, 2, 0, -1])
    np.testing.assert_array_equal(positions(np.arange(4), np.array([3, SINK]), 4), [3, -1])


def test_fd_jacobian_central_interior_one_sided_at_boundary():
    cells = GRID.all_cells()
    X = GRID.centres(cells)
    J = fd_jacobian(GRID, cells, quad(X))
    m = GRID.multi_index(cells)
    expected = quad_grad(X)
    for j, w in enumerate(GRID.widths):
        # forward difference at the lower edge, backward at the upper one
        sign = np.where(m[:, j] == 0, 1.0, np.where(m[:, j] == GRID.divisions[j] - 1, -1, 0))
        expected[:, :, j] += sign[:, None] * w * quad_hess_diag()[:, j] / 2
    np.testing.assert_allclose(J, expected, atol=1e-12)


def test_fd_jacobian_holes_nan_and_isolated_cells():
    cells = GRID.all_cells()
    X = GRID.centres(cells)
    F = quad(X)
    target = GRID.flat_index([[3, 2]])[0]
    right = GRID.flat_index([[4, 2]])[0]
    F[right] = np.nan  # a failed neighbour: only the left difference along axis 0
    J = fd_jacobian(GRID, cells, F)
    left = GRID.flat_index([[2, 2]])[0]
    np.testing.assert_allclose(J[target, :, 0], (F[target] - F[left]) / GRID.widths[0])
    np.testing.assert_array_equal(J[right], 0.0)  # own value not finite
    # A set of two far-apart cells: no neighbours, zero Jacobian.
    sub = np.array([0, GRID.n_cells - 1])
    np.testing.assert_array_equal(fd_jacobian(GRID, sub, quad(GRID.centres(sub))), 0.0)
    # Remove the right neighbour from the set instead: same one-sided difference.
    sub = np.setdiff1d(cells, [right])
    J2 = fd_jacobian(GRID, sub, quad(GRID.centres(sub)))
    np.testing.assert_allclose(J2[positions(sub, np.array([target]))[0], :, 0],
                               J[target, :, 0])


def test_fd_jacobian_empty_and_bad_shape():
    assert fd_jacobian(GRID, np.zeros(0, int), np.zeros((0, 2))).shape == (0, 2, 2)
    with pytest.raises(ValueError, match="F"):
        fd_jacobian(GRID, GRID.all_cells(), np.zeros((3, 2)))


@pytest.mark.parametrize("mapper", ["descent", "dominance"])
@pytest.mark.parametrize("problem, div", [(segment_problem(), (25, 25)),
                                          (triangle_problem(), (9, 9, 9))])
def test_maps_move_to_dominating_neighbours_only(mapper, problem, div):
    g = CellGrid(problem.bounds, div)
    cells = g.all_cells()
    F = problem(g.centres(cells))
    image = descent_map(g, cells, F) if mapper == "descent" else dominance_map(g, cells, F)
    moved = image != cells
    assert np.all(image >= 0)
    # Every move is to one of the 3^q - 1 neighbours and Pareto-dominates the cell.
    step = g.multi_index(image[moved]) - g.multi_index(cells[moved])
    assert np.all(np.abs(step) <= 1)
    assert np.all(dominates_rows(F[image[moved]], F[moved]))
    # Fixed points include every cell no other cell dominates (brute force).
    dominated = np.array([np.any(dominates_rows(F, F[i][None])) for i in range(cells.size)])
    assert np.all(~moved[~dominated])
    assert moved.sum() > 0.8 * cells.size  # most cells flow somewhere


def test_descent_map_single_objective_follows_rounded_gradient():
    # One objective: (14) gives v = -grad f, so the image is the neighbour in the rounded
    # direction of -grad f measured in cells (widths differ per axis here).
    g = CellGrid([[-4.0, 4.0], [-1.0, 1.0]], [16, 16])
    cells = g.all_cells()
    X = g.centres(cells)
    a = np.array([0.05, 0.02])
    F = np.sum(((X - a) / [4.0, 1.0]) ** 2, axis=1)[:, None]
    image = descent_map(g, cells, F)
    m = g.multi_index(cells)
    far = np.max(np.abs(m - 7.5), axis=1) > 3  # away from the minimiser and the boundary
    far &= np.min(np.minimum(m, 15 - m), axis=1) >= 1
    grad_cells = 2 * (X - a) / np.array([4.0, 1.0]) ** 2 * g.widths
    d = -grad_cells / np.max(np.abs(grad_cells), axis=1, keepdims=True)
    expected = np.floor(m + 0.5 + d).astype(int)
    np.testing.assert_array_equal(g.multi_index(image[far]), expected[far])


def test_descent_map_nan_cells_and_sink_boundary():
    problem = segment_problem()
    g = CellGrid(problem.bounds, (10, 10))
    cells = g.all_cells()
    F = problem(g.centres(cells))
    F[5] = np.nan
    image = descent_map(g, cells, F)
    assert image[5] == SINK
    assert np.all(image[np.arange(cells.size) != 5] != SINK)  # projection keeps others in
    # The Pareto segment lies inside the box, so flows never need to leave it...
    np.testing.assert_array_equal(descent_map(g, cells, F, boundary="sink") == SINK,
                                  image == SINK)
    # ...but with the minimiser outside the box, the "sink" rule loses the boundary cells.
    F_out = np.sum((g.centres(cells) - [3.0, 0.0]) ** 2, axis=1)[:, None]
    edge = g.multi_index(cells)[:, 0] == 9
    assert np.all(descent_map(g, cells, F_out, boundary="sink")[edge] == SINK)
    proj = descent_map(g, cells, F_out)
    # Projected onto the box, boundary cells slide along the edge to the constrained optimum.
    assert np.all(proj != SINK) and np.all(g.multi_index(proj[edge])[:, 0] == 9)
    fixed = cells[proj == cells]
    np.testing.assert_array_equal(fixed, g.locate([[1.8, -0.2], [1.8, 0.2]]))  # tied pair


def test_descent_map_values_outside_the_set():
    problem = segment_problem()
    g = CellGrid(problem.bounds, (20, 20))
    # A 3 x 3 block of cells far from the segment: the flow leaves it through one side.
    block = g.flat_index([[i, j] for i in range(2, 5) for j in range(14, 17)])
    cells = np.sort(block)
    F = problem(g.centres(cells))
    calls = []

    class Outside:
        def centres(self, c):
            calls.append(c)
            return problem(g.centres(c))

    outside = Outside()
    image = descent_map(g, cells, F, values=outside)
    full = descent_map(g, g.all_cells(), problem(g.centres(g.all_cells())))[cells]
    leaving = ~np.isin(full, cells)
    assert 0 < leaving.sum() < cells.size
    np.testing.assert_array_equal(image[leaving], SINK)  # improving images outside: sink
    np.testing.assert_array_equal(image[~leaving], full[~leaving])
    asked = np.concatenate(calls)
    assert not np.any(np.isin(asked, cells))  # only cells outside the set are evaluated
    # Without the callback the same cells leave to the sink unevaluated.
    np.testing.assert_array_equal(descent_map(g, cells, F), image)
    # A cell no outside cell improves stays, although its neighbours are absent.
    best = g.locate(problem.anchors[:1])
    assert descent_map(g, best, problem(g.centres(best)), values=outside)[0] == best[0]


def test_descent_map_longer_trial_steps():
    problem = segment_problem()
    g = CellGrid(problem.bounds, (30, 30))
    cells = g.all_cells()
    F = problem(g.centres(cells))
    image = descent_map(g, cells, F, max_step=4.0)
    moved = image != cells
    jump = np.max(np.abs(g.multi_index(image[moved]) - g.multi_index(cells[moved])), axis=1)
    assert jump.max() == 4 and set(np.unique(jump)) <= {1, 2, 4}
    assert np.all(dominates_rows(F[image[moved]], F[moved]))


def test_dominance_map_matches_brute_force_choice():
    rng = np.random.default_rng(3)
    g = CellGrid([[0, 1], [0, 1], [0, 1]], [4, 3, 5])
    cells = np.sort(rng.choice(g.n_cells, 45, replace=False))
    F = rng.random((cells.size, 3))
    F[rng.random(cells.size) < 0.1] = np.inf
    image = dominance_map(g, cells, F)
    finite = np.all(np.isfinite(F), axis=1)
    scale = np.ptp(F[finite], axis=0)
    m = g.multi_index(cells)
    for i in range(cells.size):
        if not finite[i]:
            assert image[i] == SINK
            continue
        best, best_score = cells[i], 0.0
        for j in range(cells.size):  # in lexicographic offset order = increasing index
            off = m[j] - m[i]
            if np.max(np.abs(off)) == 1 and np.all(F[j] <= F[i]) and np.any(F[j] < F[i]):
                score = np.sum((F[i] - F[j]) / scale)
                if score > best_score:
                    best, best_score = cells[j], score
        assert image[i] == best


@pytest.mark.parametrize("kwargs, name", [({"metric": "meters"}, "metric"),
                                          ({"boundary": "wrap"}, "boundary"),
                                          ({"max_step": 0.5}, "max_step"),
                                          ({"step_rule": "exact"}, "step_rule"),
                                          ({"step_rule": "trial"}, "values"),
                                          ({"descent_backend": "gpu"}, "descent_backend"),
                                          ({"backend": "gpu"}, "backend")])
def test_descent_map_bad_options(kwargs, name):
    cells = GRID.all_cells()
    with pytest.raises(ValueError, match=name):
        descent_map(GRID, cells, quad(GRID.centres(cells)), **kwargs)


def test_trial_rule_evaluates_only_trial_points_of_moving_cells():
    problem = segment_problem()
    g = CellGrid(problem.bounds, (20, 20))
    cells = g.all_cells()
    X = g.centres(cells)
    F = problem(X)
    seen = []

    class Points:
        def points(self, P):
            seen.append(P)
            return problem(P)

    image = descent_map(g, cells, F, step_rule="trial", values=Points())
    P = np.concatenate(seen)
    # The first batch is one trial point per moving cell at the largest cell width.
    dist = cKDTree(X).query(seen[0])[0]
    assert seen[0].shape[0] <= cells.size and np.all(dist <= np.max(g.widths) + 1e-12)
    assert np.all((P >= g.lo) & (P <= g.hi))  # projected onto the box
    assert len(seen) <= 2  # equal widths: steps w and w / 2, then the floor
    moved = image != cells
    assert np.all(image >= 0) and moved.sum() > 0.8 * cells.size
    step = g.multi_index(image[moved]) - g.multi_index(cells[moved])
    assert np.all(np.abs(step) <= 1)


def test_metrics_agree_on_square_cells_and_differ_on_elongated_ones():
    # With equal widths the Jacobian in cell units is a multiple of the physical one, and the
    # min-norm point of the hull of scaled gradients is the scaled min-norm point.
    problem = triangle_problem()
    g = CellGrid(problem.bounds, (7, 7, 7))
    cells = g.all_cells()
    F = problem(g.centres(cells))
    np.testing.assert_array_equal(descent_map(g, cells, F, metric="physical"),
                                  descent_map(g, cells, F))
    g2 = CellGrid(problem.bounds, (4, 12, 7))
    F2 = problem(g2.centres(g2.all_cells()))
    a = descent_map(g2, g2.all_cells(), F2, metric="physical")
    b = descent_map(g2, g2.all_cells(), F2)
    assert np.any(a != b)
    for image in (a, b):
        moved = image != g2.all_cells()
        assert np.all(dominates_rows(F2[image[moved]], F2[moved]))
