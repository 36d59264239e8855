"""Ground truth over a full grid, checked against an O(n^2) dominance count."""

import numpy as np
import pytest

from scmpaper.evaluation.groundtruth import brute_force, compare
from scmpaper.evaluation.testproblems import segment_problem
from scmpaper.testing import brute_nondominated


def test_brute_force_is_the_nondominated_set_of_all_centres():
    problem = segment_problem()
    truth = brute_force(problem, problem.bounds, (23, 17), chunk_size=50)
    centres = truth.grid.centres(truth.grid.all_cells())
    F = problem(centres)
    expected = np.flatnonzero(brute_nondominated(F))
    np.testing.assert_array_equal(truth.cells, expected)
    np.testing.assert_array_equal(truth.front, F[expected])
    assert truth.n_evaluations == 23 * 17


def test_compare_counts_and_distances():
    problem = segment_problem()
    truth = brute_force(problem, problem.bounds, (20, 20))
    same = compare(truth.cells, truth.front, truth)
    assert same["recall"] == 1.0 and same["precision"] == 1.0 and same["igd"] == 0.0
    half = truth.cells[::2]
    part = compare(half, truth.front[::2], truth)
    assert part["recall"] == pytest.approx(half.size / truth.cells.size)
    assert part["precision"] == 1.0 and part["igd"] > 0.0


def test_bad_input():
    problem = segment_problem()
    with pytest.raises(ValueError, match="chunk_size"):
        brute_force(problem, problem.bounds, (4, 4), chunk_size=0)
    with pytest.raises(ValueError, match="fun"):
        brute_force(lambda X: X[:, 0], problem.bounds, (4, 4))
