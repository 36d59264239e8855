"""Conservative deletion with recovery (cellmapping.conservative) and the queries it rests on
(pareto.dominated_by): the covering guarantee on problems whose Pareto set is known."""

import numpy as np
import pytest

from scmpaper.cellmapping.conservative import cell_margins, cover, may_hold_pareto
from scmpaper.cellmapping.grid import CellGrid
from scmpaper.cellmapping.pareto import dominated_by, nondominated
from scmpaper.evaluation.testproblems import triangle_problem
from scmpaper.testing import dominates_rows, face_problem, zdt3, zdt3_set

TRIANGLE = triangle_problem()


def test_dominated_by_matches_brute_force():
    rng = np.random.default_rng(0)
    for k in (1, 2, 3, 4):
        for trial in range(10):
            P = np.round(rng.random((rng.integers(1, 50), k)), 1)
            Q = np.round(rng.random((rng.integers(1, 50), k)), 1)
            Q[::7] = P[0]  # equal to a source: not dominated by it
            Q[1::9, 0] = -np.inf  # no lower bound there
            Q[2::11, -1] = np.inf
            if trial % 4 == 0:
                P[0, 0] = np.inf  # an infeasible source dominates nothing
            ok = np.all(np.isfinite(P), axis=1)
            brute = np.array([np.any(dominates_rows(P[ok], q)) for q in Q])
            np.testing.assert_array_equal(dominated_by(Q, P), brute)


def test_dominated_by_does_not_let_queries_compete():
    P = np.array([[1.0, 1.0]])
    Q = np.array([[0.5, 0.5], [0.6, 0.6]])  # the first dominates the second; P neither
    assert not dominated_by(Q, P).any()
    assert nondominated(Q).tolist() == [True, False]


def test_margins_bound_a_linear_function_exactly():
    g = CellGrid([[0, 3], [-1, 1], [0, 2]], (6, 4, 5))
    X = g.centres(g.all_cells())
    w = np.array([2.0, -1.5, 0.5])
    F = (X @ w)[:, None]
    eps = cell_margins(g, g.all_cells(), F)
    # the lowest corner of each cell: centre - sign(w) * width / 2 per axis
    np.testing.assert_allclose(eps[:, 0], np.abs(w) @ (g.widths / 2))


def test_margins_are_infinite_where_nothing_is_known():
    g = CellGrid([[0, 1], [0, 1]], (3, 3))
    F = np.full((9, 2), np.inf)
    F[4] = [1.0, 2.0]  # the middle cell alone is finite: no finite neighbour
    eps = cell_margins(g, g.all_cells(), F)
    assert np.all(np.isinf(eps))
    assert not may_hold_pareto(F, eps, F)[np.isinf(F[:, 0])].any()  # infinite centres go


@pytest.mark.parametrize("budget", [2_000, 8_000, 30_000])
def test_every_point_of_the_triangle_lies_in_a_kept_cell(budget):
    S = TRIANGLE.pareto_sample(5_000)
    cov = cover(lambda g, c: TRIANGLE(g.centres(c)), CellGrid(TRIANGLE.bounds, (8, 8, 8)),
                budget)
    assert cov.n_evaluations <= budget
    assert np.isin(cov.grid.locate(S), cov.kept_cells).all()


def test_the_guarantee_holds_on_a_face():
    problem, on_face = face_problem()
    S = on_face.pareto_sample(5_000)  # z = -2 exactly: the lowest layer of cells
    cov = cover(lambda g, c: problem(g.centres(c)), CellGrid(problem.bounds, (8, 8, 8)),
                30_000)
    assert cov.rounds >= 2
    assert np.isin(cov.grid.locate(S), cov.kept_cells).all()


@pytest.mark.slow
def test_a_front_in_five_pieces_is_covered_and_the_centres_alone_lose_one():
    S = zdt3_set()
    x1 = S[:, 0]
    pieces = 1 + np.sum(np.diff(x1) > 0.05)
    assert pieces == 5
    fun = lambda g, c: zdt3(g.centres(c))  # noqa: E731
    box = np.array([[0.0, 1.0], [0.0, 1.0]])
    for budget in (2_000, 8_000):
        cov = cover(fun, CellGrid(box, (10, 10)), budget)
        assert np.isin(cov.grid.locate(S), cov.kept_cells).all()
        plain = cover(fun, CellGrid(box, (10, 10)), budget, conservative=False,
                      recovery=False)  # the simple cell mapping's test: centres only
        assert np.isin(plain.grid.locate(S), plain.kept_cells).mean() < 0.9
    # Finer, the sine's curvature beats the differences at a piece's end; 1.5 covers it.
    cov = cover(fun, CellGrid(box, (10, 10)), 32_000, safety=1.5)
    assert cov.grid.divisions[0] >= 540
    assert np.isin(cov.grid.locate(S), cov.kept_cells).all()


def test_recovery_brings_back_a_neighbour_the_margins_missed():
    # Margins shrunk to nothing (safety 0) delete every cell whose centre is dominated;
    # recovery re-examines their neighbours against the same test and adds what passes.
    S = TRIANGLE.pareto_sample(2_000)
    fun = lambda g, c: TRIANGLE(g.centres(c))  # noqa: E731
    bare = cover(fun, CellGrid(TRIANGLE.bounds, (8, 8, 8)), 8_000, safety=0.0,
                 recovery=False)
    healed = cover(fun, CellGrid(TRIANGLE.bounds, (8, 8, 8)), 8_000, safety=0.0)
    assert healed.recovered > 0
    covered = lambda c: np.isin(c.grid.locate(S), c.kept_cells).mean()  # noqa: E731
    assert covered(healed) >= covered(bare)


def test_a_round_the_budget_cannot_complete_is_not_made():
    fun = lambda g, c: TRIANGLE(g.centres(c))  # noqa: E731
    calls = []
    cov = cover(lambda g, c: calls.append(c.size) or fun(g, c),
                CellGrid(TRIANGLE.bounds, (8, 8, 8)), 1_000)
    assert sum(calls) == cov.n_evaluations <= 1_000
    assert cov.rounds == 0  # 512 + (kept cells x 7) would not fit
    part = cover(fun, CellGrid(TRIANGLE.bounds, (8, 8, 8)), 1_000, partial=True)
    assert part.rounds == 1 and part.n_evaluations <= 1_000
