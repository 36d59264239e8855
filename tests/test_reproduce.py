"""The numbers the reproduction tables print, checked independently of the notebooks.

The Pareto sets are checked against brute force over every centre of the final grid,
with moocore's non-dominance filter (a C library, not our code) and the closed-loop
eigenvalues computed directly with numpy; the Fig. 4 and Fig. 8 numbers against scipy.
"""

import moocore
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from scmpaper.app import results
from scmpaper.cellmapping.grid import CellGrid
from scmpaper.paper import printed as paper
from scmpaper.paper import reproduce, tables


def _truth(problem, divisions):
    grid = CellGrid(problem.bounds, divisions)
    cells = grid.all_cells()
    F = np.concatenate([problem.evaluate(grid.centres(cells[i:i + 200_000]))
                        for i in range(0, cells.size, 200_000)])
    finite = np.all(np.isfinite(F), axis=1)
    keep = np.zeros(cells.size, dtype=bool)
    keep[finite] = moocore.is_nondominated(F[finite], keep_weakly=True)
    return cells[keep], F


@pytest.fixture(scope="module")
def sect41():
    return reproduce.sect41()


@pytest.fixture(scope="module")
def sect42():
    return reproduce.sect42()


def test_sect41_pareto_set_is_the_nondominated_set_of_the_grid(sect41):
    truth, _ = _truth(sect41.problem, sect41.problem.divisions)
    np.testing.assert_array_equal(np.sort(sect41.result.cells), np.sort(truth))
    assert sect41.result.pareto_set.shape[0] == truth.size  # the table's "Pareto cells"


def test_sect41_pareto_designs_are_stable(sect41):
    p, X = sect41.problem, sect41.result.pareto_set
    Q = np.zeros((p.Az.shape[0],) * 2)
    for x, f in zip(X[::7], sect41.result.pareto_front[::7], strict=True):
        Q[0, 0], Q[1, 1] = x[0], x[1]
        P = scipy.linalg.solve_discrete_are(p.Az, p.Bz, Q, [[x[2]]])
        K = np.linalg.solve(x[2] + p.Bz.T @ P @ p.Bz, p.Bz.T @ P @ p.Az)
        assert np.abs(np.linalg.eigvals(p.Az - p.Bz @ K)).max() < 1
        assert np.all(np.isfinite(f))


def test_sect41_table_rows(sect41):
    rows = {r[0]: r for r in tables.rows_sect41(sect41)}
    np.testing.assert_allclose(rows["Fig. 4 k_x from its weights"][2], [53.62, 110.93],
                               atol=5e-3)
    assert rows["Fig. 4 t_p [s]"][2] == pytest.approx(1.05)
    assert round(rows["Fig. 4 M_p [%]"][2], 4) == paper.SECT41["fig4_M_p_percent"]
    # the smallest-e_IAE design of the table is the smallest e_IAE of the brute force
    _, F = _truth(sect41.problem, sect41.problem.divisions)
    assert rows["objectives of that design"][2][2] == pytest.approx(F[:, 2].min(), rel=1e-12)


def test_sect42_pareto_set_is_mutually_nondominated(sect42):
    F = sect42.result.pareto_front
    assert np.all(np.isfinite(F))
    assert moocore.is_nondominated(F, keep_weakly=True).all()


@pytest.mark.slow
def test_sect42_against_ground_truth(sect42):
    """On 210 x 126 x 56, at most 0.1 % of SCM's cells are dominated and >= 99 % are found.

    SCM refines only the cells kept in round 0, so a cell can look non-dominated among
    the refined ones while a cell it never refined dominates it (1 of 21,882 here).
    """
    divisions = np.array(sect42.problem.divisions) * 7
    truth, F = _truth(sect42.problem, divisions)
    precision = np.count_nonzero(np.isin(sect42.result.cells, truth)) / sect42.result.cells.size
    recall = np.count_nonzero(np.isin(truth, sect42.result.cells)) / truth.size
    assert precision >= 0.999
    assert recall >= 0.99
    comparison = reproduce.compare(sect42, reproduce.brute_force(sect42.problem, (7, 7, 7)))
    assert comparison["precision"] == pytest.approx(precision)
    assert comparison["recall"] == pytest.approx(recall)
    # and the objectives SCM reports are those of the cells' centres
    np.testing.assert_array_equal(sect42.result.pareto_front, F[sect42.result.cells])


def test_sect42_table_rows(sect42):
    rows = {r[0]: r for r in tables.rows_sect42(sect42)}
    assert rows["Fig. 8 t_p [s]"][2] == pytest.approx(0.1555, abs=5e-4)
    assert rows["Fig. 8 M_p"][2] == 0.0
    # e_IAE of Fig. 8 by adaptive quadrature of the closed-form response
    loop = sect42.problem.closed_loop(np.array([paper.SECT42["fig8_gains"]]))
    A, B, C = loop.A[0], loop.B[0], loop.C[0]

    def y(t):
        return C @ np.linalg.solve(A, (scipy.linalg.expm(A * t) - np.eye(3)) @ B)

    iae = scipy.integrate.quad(lambda t: abs(1 - y(t)), 0, 20, limit=400)[0]
    assert rows["Fig. 8 e_IAE"][2] == pytest.approx(iae, rel=1e-6)
    # the Fig. 8 design is not dominated by any design of our Pareto set
    F = sect42.result.pareto_front
    f8 = np.array([rows["Fig. 8 t_p [s]"][2], rows["Fig. 8 M_p"][2], rows["Fig. 8 e_IAE"][2]])
    assert not np.any(np.all(F <= f8, axis=1) & np.any(F < f8, axis=1))
    assert rows["Fig. 8 design dominated by our front?"][2] == "no"


def test_sect42_pareto_designs_are_stable(sect42):
    poles = np.linalg.eigvals(sect42.problem.closed_loop(sect42.result.pareto_set).A)
    assert poles.real.max() < 0


def test_saved_results_are_current(sect41, sect42):
    """data/ holds what the current code computes (regenerate: scmpaper reproduce)."""
    assert results.same_cells(results.load_saved("sect41"), sect41)
    assert results.same_cells(results.load_saved("sect42"), sect42)


def test_the_runs_solve_the_problem_they_are_given():
    """A reader's edit of the plant reaches the paper's runs: nothing rebuilds a default."""
    from scmpaper.paper import lqr_foptd, pid_oscillator

    edited = pid_oscillator(zeta=0.02)
    run = reproduce.sect42(edited, refine=())
    assert run.problem is edited
    np.testing.assert_array_equal(run.result.pareto_front,
                                  edited.evaluate(run.result.pareto_set))
    default = reproduce.sect42(refine=())
    assert run.result.n_pareto != default.result.n_pareto
    rows = {r[0]: r for r in tables.rows_sect42(run)}
    np.testing.assert_allclose(rows["Fig. 8 t_p [s]"][2],
                               edited.evaluate(paper.SECT42["fig8_gains"])[0, 0])
    slower = lqr_foptd(tau=0.4)
    run41 = reproduce.sect41(slower)
    assert run41.problem is slower and slower.n_delay == 8
    np.testing.assert_array_equal(run41.result.pareto_front,
                                  slower.evaluate(run41.result.pareto_set))
    assert "8-sample shift register" in tables.table_sect41(run41).rows[1][3]
