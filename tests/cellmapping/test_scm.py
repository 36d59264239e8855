"""solve(): known Pareto sets, brute-force non-dominated filters, input checks, NaN, executors."""

import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from scipy.spatial import cKDTree

from scmpaper.cellmapping.cellmap import descent_map
from scmpaper.cellmapping.grid import CellGrid
from scmpaper.cellmapping.scm import SCMResult, solve
from scmpaper.evaluation.testproblems import FonsecaFleming, segment_problem, triangle_problem
from scmpaper.testing import brute_nondominated, sweep_nondominated_2d

MAPS = ["descent", "dominance"]


def test_sweep_filter_agrees_with_pairwise_brute_force():
    rng = np.random.default_rng(5)
    F = np.round(rng.random((600, 2)), 2)  # many ties and duplicates
    F[:20] = np.inf
    np.testing.assert_array_equal(sweep_nondominated_2d(F), brute_nondominated(F))


def all_centres(problem, divisions):
    g = CellGrid(problem.bounds, divisions)
    X = g.centres(g.all_cells())
    return g, X, problem(X)


class Counting:
    """Wraps a problem, counting calls and rows and keeping every row evaluated."""

    def __init__(self, fun):
        self.fun, self.calls, self.rows = fun, 0, []

    def __call__(self, X):
        self.calls += 1
        self.rows.append(np.array(X))
        return self.fun(X)

    @property
    def n_rows(self):
        return sum(r.shape[0] for r in self.rows)


@pytest.mark.parametrize("mapper", MAPS)
@pytest.mark.parametrize("problem, div", [(segment_problem(), (30, 30)),
                                          (triangle_problem(), (12, 12, 12)),
                                          (FonsecaFleming(2), (40, 40))])
def test_first_round_equals_brute_force_filter(mapper, problem, div):
    # Both maps only move a cell to a dominating one, so on the full grid the periodic cells
    # contain every non-dominated centre and filtering them gives exactly that set.
    r = solve(problem, problem.bounds, div, cell_map=mapper, progress=False)
    g, X, F = all_centres(problem, div)
    np.testing.assert_array_equal(r.cells, np.flatnonzero(brute_nondominated(F)))
    np.testing.assert_allclose(r.pareto_set, X[r.cells])
    np.testing.assert_allclose(r.pareto_front, F[r.cells])
    assert r.n_evaluations == g.n_cells
    assert np.all(r.periods == 1) and np.all(r.groups >= 2)  # fixed points; group 1 = sink


def hausdorff_parts(problem, result):
    """(max distance of result centres to the true set, max distance of the set to centres)."""
    d_out = problem.pareto_distance(result.pareto_set).max()
    d_cover = cKDTree(result.pareto_set).query(problem.pareto_sample(3000))[0].max()
    return d_out, d_cover


@pytest.mark.parametrize("mapper", MAPS)
@pytest.mark.parametrize("problem, div, factor", [(segment_problem(), (40, 40), 3),
                                                  (triangle_problem(), (16, 16, 16), 3)])
def test_known_pareto_sets_and_refinement(mapper, problem, div, factor):
    coarse = solve(problem, problem.bounds, div, cell_map=mapper, progress=False)
    fine = solve(problem, problem.bounds, div, refine=[factor], cell_map=mapper, progress=False)
    for r in (coarse, fine):
        d_out, d_cover = hausdorff_parts(problem, r)
        diag = r.grid.diagonal
        # Every point of the true set is within one cell diagonal of a result cell...
        assert d_cover <= diag
        # ...but the non-dominated centres themselves form a band a little more than one cell
        # wide around an oblique set (a lattice point close to the set is dominated only by
        # points in a thin lens around it), so result cells lie within 2.5 diagonals.
        assert d_out <= 2.5 * diag
    assert np.allclose(fine.cell_widths * factor, coarse.cell_widths)
    c_out, c_cover = hausdorff_parts(problem, coarse)
    f_out, f_cover = hausdorff_parts(problem, fine)
    assert f_cover <= 1.3 * c_cover / factor  # proportional to the cell size
    assert f_out <= 0.6 * c_out  # shrinks too, a little slower than the cell size
    assert [x.n_cells for x in fine.rounds] == [np.prod(div),
                                                fine.rounds[0].n_pareto * factor ** len(div)]


@pytest.mark.parametrize("problem, div, factor", [(segment_problem(), (40, 40), 3),
                                                  (triangle_problem(), (16, 16, 16), 3)])
def test_known_pareto_sets_with_the_groups_trial_step_rule(problem, div, factor):
    # Trial points off the lattice let cells next to the set move on, so only the cells the
    # set passes through stay: within one cell diagonal both ways.
    coarse = solve(problem, problem.bounds, div, step_rule="trial", progress=False)
    fine = solve(problem, problem.bounds, div, refine=[factor], step_rule="trial",
                 progress=False)
    for r in (coarse, fine):
        d_out, d_cover = hausdorff_parts(problem, r)
        assert d_out <= r.grid.diagonal and d_cover <= r.grid.diagonal
    c_out, c_cover = hausdorff_parts(problem, coarse)
    f_out, f_cover = hausdorff_parts(problem, fine)
    assert f_out <= 1.5 * c_out / factor and f_cover <= 1.5 * c_cover / factor
    # Trial points are extra evaluations: more than one per cell in the first round.
    assert coarse.n_evaluations > np.prod(div)


@pytest.mark.parametrize("mapper", MAPS)
@pytest.mark.parametrize("n_var, div", [(2, (40, 40)), (3, (16, 16, 16))])
def test_fonseca_fleming_against_brute_force_on_fine_grid(mapper, n_var, div):
    problem = FonsecaFleming(n_var)
    r = solve(problem, problem.bounds, div, refine=[3], cell_map=mapper, progress=False)
    g, X, F = all_centres(problem, r.grid.divisions)
    ref = X[sweep_nondominated_2d(F)]  # non-dominated centres of the whole fine grid
    dist_ref = cKDTree(ref).query(r.pareto_set)[0].max()
    dist_res = cKDTree(r.pareto_set).query(ref)[0].max()
    assert max(dist_ref, dist_res) <= g.diagonal
    assert problem.pareto_distance(r.pareto_set).max() <= 2.5 * g.diagonal
    assert cKDTree(r.pareto_set).query(problem.pareto_sample(2000))[0].max() <= g.diagonal
    # The front is concave: its middle lies above the chord f1 + f2 = 1 of the end points.
    mid = np.argmin(np.abs(r.pareto_front[:, 0] - r.pareto_front[:, 1]))
    assert r.pareto_front[mid].sum() > 1.1


def test_cache_evaluates_each_centre_once():
    problem = segment_problem()
    fun = Counting(problem)
    r = solve(fun, problem.bounds, (20, 20), refine=[(3, 3), (2, 2)], cell_map="dominance",
              progress=False, chunk_size=97)
    X = np.concatenate(fun.rows)
    assert fun.n_rows == r.n_evaluations
    assert np.unique(np.round(X, 12), axis=0).shape[0] == X.shape[0]  # no repeated centre
    r0, r1, r2 = r.rounds
    assert r0.n_evaluations == 400
    # Odd factor: the middle subcell's centre is its parent's, already known.
    assert r1.n_evaluations == r1.n_cells - r0.n_pareto
    assert r2.n_evaluations == r2.n_cells  # even factor: all new
    assert max(len(x) for x in fun.rows[1:]) <= 97


@pytest.mark.parametrize("step_rule", ["centre", "trial"])
def test_descent_counts_extra_evaluations(step_rule):
    problem = segment_problem()
    fun = Counting(problem)
    r = solve(fun, problem.bounds, (20, 20), refine=[3], step_rule=step_rule, progress=False)
    r1 = r.rounds[1]
    extra = r1.n_evaluations - (r1.n_cells - r.rounds[0].n_pareto)
    assert extra >= 0 and fun.n_rows == r.n_evaluations
    assert sum(x.n_evaluations for x in r.rounds) == r.n_evaluations


def test_add_neighbours():
    problem = segment_problem()
    base = solve(problem, problem.bounds, (25, 25), refine=[3], progress=False)
    more = solve(problem, problem.bounds, (25, 25), refine=[3], add_neighbours=True,
                 progress=False)
    assert more.rounds[1].n_cells >= base.rounds[1].n_cells
    _, cover_base = hausdorff_parts(problem, base)
    _, cover_more = hausdorff_parts(problem, more)
    assert cover_more <= cover_base + 1e-12
    assert np.all(np.diff(more.cells) > 0)


def test_nan_counts_as_infeasible():
    problem = segment_problem()

    def fun(X):
        F = problem(X)
        F[X[:, 0] > 1.2] = np.nan  # a failed region away from the Pareto set
        F[(X[:, 1] < -1.5), 1] = np.nan  # a partly failed row
        return F

    r = solve(fun, problem.bounds, (30, 30), progress=False)
    g, X, F = all_centres(problem, (30, 30))
    failed = (X[:, 0] > 1.2) | (X[:, 1] < -1.5)
    assert r.n_nan == failed.sum()
    assert np.all(np.isfinite(r.pareto_front))
    F[failed] = np.inf
    np.testing.assert_array_equal(r.cells, np.flatnonzero(brute_nondominated(F)))


@pytest.mark.parametrize("mapper", MAPS)
def test_all_nan(mapper):
    r = solve(lambda X: np.full((len(X), 2), np.nan), [[0, 1], [0, 1]], (5, 5), refine=[2],
              cell_map=mapper, progress=False)
    assert r.n_pareto == 0 and r.n_nan == 25 and r.rounds[1].n_cells == 0
    assert r.pareto_set.shape == (0, 2) and r.pareto_front.shape == (0, 2)


@pytest.mark.parametrize("kwargs, name", [
    ({"bounds": [[0, 0], [0, 1]]}, "bounds"),
    ({"bounds": [[0, np.nan], [0, 1]]}, "bounds"),
    ({"divisions": (0, 4)}, "divisions"),
    ({"divisions": (4.5, 4)}, "divisions"),
    ({"divisions": (4, 4, 4)}, "divisions"),
    ({"refine": [(3, 0)]}, "refine"),
    ({"refine": [(3, 3, 3)]}, "refine"),
    ({"cell_map": "gradient"}, "cell_map"),
    ({"descent_backend": "scipy"}, "descent_backend"),
    ({"chunk_size": 0}, "chunk_size"),
    ({"executor": object()}, "executor"),
    ({"max_step": 0.5}, "max_step"),
    ({"metric": "units"}, "metric"),
    ({"step_rule": "armijo"}, "step_rule"),
])
def test_bad_input_before_any_evaluation(kwargs, name):
    problem = segment_problem()
    fun = Counting(problem)
    args = {"bounds": problem.bounds, "divisions": (4, 4), **kwargs}
    with pytest.raises(ValueError, match=name):
        solve(fun, args.pop("bounds"), args.pop("divisions"), progress=False, **args)
    assert fun.calls == 0


@pytest.mark.parametrize("bad", [lambda X: X[:, 0], lambda X: np.zeros((len(X) + 1, 2)),
                                 lambda X: np.zeros((len(X), 0))])
def test_wrong_output_shape_names_fun_after_one_probe(bad):
    fun = Counting(bad)
    with pytest.raises(ValueError, match="fun"):
        solve(fun, [[0, 1], [0, 1]], (10, 10), progress=False)
    assert fun.calls == 1 and fun.n_rows == 1


def test_inconsistent_output_later_is_caught():
    def fun(X):
        return np.zeros((len(X), 2 if len(X) == 1 else 3))

    with pytest.raises(ValueError, match="fun"):
        solve(fun, [[0, 1], [0, 1]], (10, 10), progress=False)


@pytest.mark.parametrize("with_executor", [False, True])
def test_keyboard_interrupt_propagates(with_executor):
    calls = []

    def fun(X):
        calls.append(len(X))
        if len(calls) == 3:
            raise KeyboardInterrupt
        return np.sum(X**2, axis=1, keepdims=True)

    with ThreadPoolExecutor(2) if with_executor else _null() as ex:
        with pytest.raises(KeyboardInterrupt):
            solve(fun, [[0, 1], [0, 1]], (20, 20), chunk_size=50, executor=ex,
                  progress=False)


class _null:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def test_executor_gives_the_same_result():
    problem = triangle_problem()
    a = solve(problem, problem.bounds, (10, 10, 10), refine=[3], progress=False)
    with ThreadPoolExecutor(2) as ex:
        b = solve(problem, problem.bounds, (10, 10, 10), refine=[3], executor=ex,
                  chunk_size=333, progress=False)
    np.testing.assert_array_equal(a.cells, b.cells)
    np.testing.assert_array_equal(a.pareto_front, b.pareto_front)


def test_cvxpy_backend_gives_the_same_map():
    problem = triangle_problem()
    g, X, F = all_centres(problem, (6, 6, 6))
    cells = g.all_cells()
    np.testing.assert_array_equal(descent_map(g, cells, F, descent_backend="cvxpy"),
                                  descent_map(g, cells, F))


def test_result_object(capsys):
    problem = segment_problem()
    r = solve(problem, problem.bounds, (10, 10), refine=[2], progress=True)
    assert isinstance(r, SCMResult)
    d = json.loads(json.dumps(r.to_dict()))
    assert d["divisions"] == [20, 20] and len(d["rounds"]) == 2
    assert d["n_evaluations"] == r.n_evaluations and len(d["cells"]) == r.n_pareto
    assert r.fun_seconds <= sum(x.seconds for x in r.rounds)
    assert r.grid == CellGrid(problem.bounds, (20, 20))
    assert "SCM round" in capsys.readouterr().err


def test_fun_must_be_callable():
    with pytest.raises(ValueError, match="fun"):
        solve(np.ones(3), [[0, 1], [0, 1]], (4, 4), progress=False)
