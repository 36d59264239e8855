"""Blocked rounds (cellmapping.blocks, cellmapping.blocked) against the in-memory solve().

The geometry is checked against brute force (every cell within reach, found by distance);
the blocked runs against ``solve`` on the same problem, grid, map and step rule, cell for
cell and count for count, on grids where both fit.
"""

import itertools
import json

import numpy as np
import pytest
from scipy.spatial import cKDTree

from scmpaper.cellmapping import blocks
from scmpaper.cellmapping.blocked import solve_blocked
from scmpaper.cellmapping.grid import CellGrid, as_rounds
from scmpaper.cellmapping.memory import MemoryBudgetError, block_bytes
from scmpaper.cellmapping.scm import solve
from scmpaper.evaluation.testproblems import AnchorProblem, FonsecaFleming, triangle_problem
from scmpaper.paper import pid_oscillator

TRIANGLE = triangle_problem()
ANCHORS5 = AnchorProblem([[0.2, 0.2, 0.2, 0.2, 0.2], [0.8, 0.2, 0.5, 0.5, 0.3],
                          [0.3, 0.9, 0.6, 0.2, 0.7]], [[0.0, 1.0]] * 5)


def assert_same(whole, parts):
    """Same Pareto cells, values, designs and per-round counts (except evaluations)."""
    np.testing.assert_array_equal(parts.cells, whole.cells)
    np.testing.assert_array_equal(parts.pareto_front, whole.pareto_front)
    np.testing.assert_array_equal(parts.pareto_set, whole.pareto_set)
    assert parts.grid == whole.grid
    count = [(r.divisions, r.n_cells, r.n_candidates, r.n_pareto, r.n_groups)
             for r in whole.rounds]
    assert [(r.divisions, r.n_cells, r.n_candidates, r.n_pareto, r.n_groups)
            for r in parts.rounds] == count
    # every kept cell is a fixed point of the map; the in-memory unravelling agrees
    assert np.all(whole.periods == 1) and np.all(parts.periods == 1)


CASES = {
    # name: (problem, divisions, refine, options, block_shape, most cells of a block)
    "triangle, blocks not dividing the grid": (TRIANGLE, (13, 11, 9), [], {}, (2, 3, 5), 200),
    "triangle, blocks smaller than the step": (TRIANGLE, (12, 12, 12), [], {"max_step": 3.0},
                                               (2, 2, 1), 500),
    "triangle, half-integer step": (TRIANGLE, (12, 10, 8), [(3, 3, 3)], {"max_step": 1.5},
                                    (1, 3, 2), 1000),
    "triangle, one refinement": (TRIANGLE, (13, 11, 9), [(3, 3, 3)], {}, (4, 4, 4), 1000),
    "triangle, two odd refinements": (TRIANGLE, (9, 9, 9), [(3, 3, 3), (3, 1, 3)], {},
                                      (3, 3, 3), 1000),
    "triangle, even then odd": (TRIANGLE, (10, 10, 10), [(2, 2, 2), (3, 3, 3)], {}, (5, 5, 5),
                                1000),
    "triangle, dominance map": (TRIANGLE, (12, 12, 12), [(3, 3, 3)],
                                {"cell_map": "dominance"}, (5, 2, 5), 1000),
    "triangle, physical metric": (TRIANGLE, (11, 12, 13), [(2, 2, 2)],
                                  {"metric": "physical"}, (3, 4, 5), 300),
    "q = 1": (FonsecaFleming(1), (50,), [(3,)], {}, (7,), 20),
    "q = 2, concave front": (FonsecaFleming(2), (30, 30), [(3, 3)], {}, (4, 7), 60),
    "q = 5": (ANCHORS5, (7, 7, 7, 7, 7), [(3, 3, 3, 3, 3)], {}, (3, 4, 2, 7, 7), 12000),
}


@pytest.mark.parametrize("case", list(CASES))
def test_blocked_equals_in_memory(case):
    problem, div, refine, options, shape, max_cells = CASES[case]
    q, k = len(div), problem.evaluate(problem.bounds[:, :1].T).shape[1]
    whole = solve(problem, problem.bounds, div, refine=refine, progress=False, **options)
    parts = solve_blocked(problem, problem.bounds, div, refine=refine, progress=False,
                          block_shape=shape, max_memory=block_bytes(max_cells, q, k),
                          **options)
    assert_same(whole, parts)
    halo = blocks.halo_depth(options.get("cell_map", "descent"), options.get("max_step", 1.0))
    assert len(blocks.plan_boxes(div, halo, 10**9, block_shape=shape)) > 1
    if refine:  # the last refinement round was split too
        before = solve(problem, problem.bounds, div, refine=refine[:-1], progress=False,
                       **options)
        assert len(blocks.plan_parents(before.grid, before.cells, as_rounds(refine, q)[-1],
                                       halo, max_cells)) > 1
    for r, info in enumerate(parts.rounds):
        assert info.n_evaluations >= whole.rounds[r].n_evaluations - (r == 0)  # halos cost


def test_blocked_equals_in_memory_on_the_pid_problem():
    # Sect. 4.2's problem with a 3 x 3 x 3 refinement (the 7 x 7 x 7 one takes 6 s each way);
    # a budget of about 2,500 cells a block splits both rounds into many blocks.
    p = pid_oscillator()
    whole = solve(p, refine=[(3, 3, 3)], progress=False)
    parts = solve_blocked(p, refine=[(3, 3, 3)], progress=False, max_memory=1.6e6)
    assert_same(whole, parts)
    assert whole.rounds[0].n_pareto == 446  # the count notebook 03 reproduces


def test_nan_values_are_infinite_and_counted():
    def fun(X):
        F = TRIANGLE.evaluate(X)
        F[X[:, 0] + X[:, 1] > 1.6] = np.nan
        return F

    whole = solve(fun, TRIANGLE.bounds, (12, 12, 12), refine=[2], progress=False)
    parts = solve_blocked(fun, TRIANGLE.bounds, (12, 12, 12), refine=[2], progress=False,
                          block_shape=(5, 5, 5), max_memory=2e6)
    assert_same(whole, parts)
    assert whole.n_nan > 0 and parts.n_nan >= whole.n_nan
    assert np.all(parts.nan_designs[:, 0] + parts.nan_designs[:, 1] > 1.6)


def test_a_block_is_refused_before_evaluating_when_it_cannot_fit():
    calls = []

    def fun(X):
        calls.append(X.shape[0])
        return TRIANGLE.evaluate(X)

    with pytest.raises(MemoryBudgetError, match="block_shape"):
        solve_blocked(fun, TRIANGLE.bounds, (20, 20, 20), block_shape=(10, 10, 10),
                      max_memory=1e5, progress=False)
    assert calls == [1]  # the probe only
    with pytest.raises(MemoryBudgetError, match="a single cell"):
        solve_blocked(fun, TRIANGLE.bounds, (20, 20, 20), max_memory=1e4, progress=False)


def test_refinement_blocks_refuse_a_subdivision_that_cannot_fit():
    with pytest.raises(MemoryBudgetError, match="subcells of one kept cell"):
        solve_blocked(TRIANGLE, TRIANGLE.bounds, (8, 8, 8), refine=[(9, 9, 9)],
                      max_memory=3e5, progress=False)


@pytest.mark.parametrize("kwargs, match", [
    ({"step_rule": "trial"}, "step_rule must be 'centre'"),
    ({"block_shape": (2, 2)}, "block_shape must have 3"),
    ({"block_shape": (2, 0, 2)}, "block_shape"),
    ({"min_blocks": 0}, "min_blocks"),
    ({"max_memory": -1.0}, "max_memory"),
    ({"chunk_size": 0}, "chunk_size"),
    ({"client": 3}, "client must be"),
    ({"dominance": "strict"}, "dominance must be one of"),
    ({"cell_map": "hsu"}, "cell_map"),
])
def test_bad_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        solve_blocked(TRIANGLE, TRIANGLE.bounds, (6, 6, 6), progress=False, **kwargs)


def test_an_objective_error_names_its_block_and_writes_nothing(tmp_path):
    def fun(X):
        if np.any(X[:, 2] > 0.9):
            raise ArithmeticError("no designs with x3 > 0.9")
        return TRIANGLE.evaluate(X)

    out = tmp_path / "result.json"
    with pytest.raises(ArithmeticError, match="x3 > 0.9") as err:
        solve_blocked(fun, TRIANGLE.bounds, (10, 10, 10), block_shape=(10, 10, 5),
                      progress=False, out=out, max_memory=1e7)
    assert any("round 0, block 1 (cells 0:10 x 0:10 x 5:10" in n for n in err.value.__notes__)
    assert list(tmp_path.iterdir()) == []


def test_the_result_file_holds_the_result(tmp_path):
    out = tmp_path / "sub" / "result.json"
    res = solve_blocked(TRIANGLE, TRIANGLE.bounds, (8, 8, 8), refine=[2], progress=False,
                        out=out, block_shape=(4, 4, 4))
    data = json.loads(out.read_text())
    assert data["cells"] == res.cells.tolist() and data["divisions"] == [16, 16, 16]
    assert [p.name for p in out.parent.iterdir()] == ["result.json"]



def test_an_unwritable_out_is_reported_before_any_evaluation(tmp_path):
    calls = []

    def fun(X):
        calls.append(len(X))
        return TRIANGLE.evaluate(X)

    (tmp_path / "file").write_text("")
    for out, match in ((tmp_path, "is a folder"), (tmp_path / "file" / "r.json", "is a file")):
        with pytest.raises(ValueError, match=f"out: .*{match}"):
            solve_blocked(fun, TRIANGLE.bounds, (6, 6, 6), progress=False, out=out)
    assert calls == []


def test_no_memory_limit_is_one_block():
    whole = solve(TRIANGLE, TRIANGLE.bounds, (9, 9, 9), progress=False)
    parts = solve_blocked(TRIANGLE, TRIANGLE.bounds, (9, 9, 9), progress=False,
                          max_memory=float("inf"), min_blocks=1)
    assert_same(whole, parts)
    # one block, so no halo: every centre once, plus the driver's probe of the first centre
    assert parts.n_evaluations == whole.n_evaluations + 1

# ------------------------------------------------------------------------------- geometry
@pytest.mark.parametrize("div, shape, halo", [((7,), (3,), 1), ((10, 7), (3, 4), 2),
                                              ((5, 6, 7), (2, 6, 3), 1),
                                              ((4, 4, 4, 4), (3, 1, 4, 2), 3)])
def test_boxes_tile_the_grid_and_halos_hold_every_cell_within_reach(div, shape, halo):
    grid = CellGrid([[0.0, 1.0]] * len(div), div)
    plan = blocks.plan_boxes(div, halo, 10**9, block_shape=shape)
    seen = np.zeros(grid.n_cells, dtype=int)
    multi = grid.multi_index(grid.all_cells())
    for b in plan:
        cells, own = blocks.box_cells(grid, b, halo)
        assert np.all(np.diff(cells) > 0)
        seen[cells[own]] += 1
        inside = np.all((multi >= b.lo) & (multi < b.hi), axis=1)
        np.testing.assert_array_equal(cells[own], np.flatnonzero(inside))
        # brute force: every cell within distance `halo` of the box, and no other
        dist = np.max(np.maximum(np.maximum(np.array(b.lo) - multi, multi - np.array(b.hi)
                                            + 1), 0), axis=1)
        np.testing.assert_array_equal(cells, np.flatnonzero(dist <= halo))
        assert cells.size <= blocks.box_need(div, shape, halo)
    np.testing.assert_array_equal(seen, 1)  # each cell in exactly one block


def test_chosen_boxes_fit_the_budget_and_spread_over_the_workers():
    for div, halo, max_cells, min_blocks in [((40, 40, 40, 40, 40), 1, 4_100_000, 8),
                                             ((30, 18, 8), 1, 500, 1), ((100,), 3, 10, 1),
                                             ((9, 9), 2, 10**6, 16)]:
        plan = blocks.plan_boxes(div, halo, max_cells, min_blocks=min_blocks)
        shape = [b - a for a, b in zip(plan[0].lo, plan[0].hi, strict=True)]
        assert blocks.box_need(div, shape, halo) <= max_cells
        assert len(plan) >= min(min_blocks, int(np.prod(div)))
        assert sum(b.n_cells for b in plan) == int(np.prod(div))


@pytest.mark.parametrize("factors, halo", [((3, 3, 3), 1), ((2, 2, 2), 3), ((1, 3, 2), 2)])
def test_refinement_halo_holds_every_subcell_within_reach(factors, halo):
    rng = np.random.default_rng(3)
    parent = CellGrid([[0.0, 1.0]] * 3, (6, 5, 7))
    kept = np.sort(rng.choice(parent.n_cells, 60, replace=False))
    spec = blocks.RoundSpec(1, parent.bounds, ((6, 5, 7), tuple(np.multiply((6, 5, 7),
                                                                            factors))),
                            3, halo, {}, 100, kept=kept, factors=factors)
    fine, everything = parent.subdivide(kept, factors)
    fm = fine.multi_index(everything)
    plan = blocks.plan_parents(parent, kept, factors, halo, 400)
    assert len(plan) > 1 and plan[0].start == 0 and plan[-1].stop == kept.size
    for b in plan:
        grid, cells, own = blocks.parent_cells(spec, b)
        assert grid == fine and np.all(np.diff(cells) > 0)
        assert cells.size <= 400
        mine = np.isin(parent.parent(fine, everything), kept[b.start:b.stop])
        np.testing.assert_array_equal(cells[own], everything[mine])
        # brute force: every round cell within `halo` of one of the run's subcells is there
        d = np.max(np.abs(fm[:, None, :] - fm[None, mine, :]), axis=2).min(axis=1)
        assert np.isin(everything[d <= halo], cells).all()
        assert np.isin(cells, everything).all()


def test_halo_depth_bounds_every_step_of_the_descent_map():
    # The cell reached by centre + s d, |d|_inf = 1, s <= max_step, with the map's rounding.
    rng = np.random.default_rng(0)
    d = rng.uniform(-1, 1, (20000, 3))
    d /= np.max(np.abs(d), axis=1, keepdims=True)
    for max_step in (1.0, 1.2, 1.5, 2.0, 2.5, 3.7):
        reach = max(int(np.max(np.abs(np.floor(0.5 + s * np.round(d, 9)))))
                    for s in [max_step / 2**i for i in range(4) if max_step / 2**i >= 1])
        assert blocks.halo_depth("descent", max_step) == max(1, reach)
    assert blocks.halo_depth("dominance", 5.0) == 1


# ---------------------------------------------------------------- one value per point
def test_a_point_has_one_value_in_every_round_and_block():
    # the middle subcell of an odd split is its parent's centre to the last bit, so a point
    # evaluated in two halos and two rounds is one value (grid.centres)
    rows = []

    def fun(X):
        rows.append(X.copy())
        return TRIANGLE.evaluate(X)

    solve_blocked(fun, TRIANGLE.bounds, (9, 9, 9), refine=[(3, 3, 3), (3, 3, 3)],
                  block_shape=(3, 3, 3), max_memory=2e6, progress=False)
    X = np.concatenate(rows)
    distinct, counts = np.unique(X, axis=0, return_counts=True)
    assert counts.max() > 1  # halos and rounds evaluate some points again, bit for bit:
    assert not cKDTree(distinct).query_pairs(1e-9)  # no two copies differ in the last bits


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
@pytest.mark.parametrize("options", [{"dominance": "weak"}, {"cell_map": "none"},
                                     {"cell_map": "dominance", "dominance": "weak"},
                                     {"max_step": 2.0}])
def test_both_backends_filters_and_the_identity_map(backend, options):
    whole = solve(TRIANGLE, TRIANGLE.bounds, (11, 10, 9), refine=[(3, 3, 3)], progress=False,
                  backend=backend, **options)
    parts = solve_blocked(TRIANGLE, TRIANGLE.bounds, (11, 10, 9), refine=[(3, 3, 3)],
                          progress=False, block_shape=(4, 3, 5), max_memory=2e6,
                          backend=backend, **options)
    assert_same(whole, parts)


def test_the_backend_is_passed_down_not_read_from_a_global(monkeypatch):
    """solve(backend=...) reaches the cell map and the filter: changing the default after
    the call starts would not matter, and a bad name is refused before any evaluation."""
    from scmpaper.cellmapping import cellmap, pareto

    seen = []
    real_map, real_nd = cellmap.descent_map, pareto.nondominated

    def spy_map(*args, **kwargs):
        seen.append(("map", kwargs.get("backend")))
        return real_map(*args, **kwargs)

    def spy_nd(*args, **kwargs):
        seen.append(("filter", kwargs.get("backend")))
        return real_nd(*args, **kwargs)

    from scmpaper.cellmapping import rounds
    monkeypatch.setattr(cellmap, "descent_map", spy_map)
    monkeypatch.setattr(rounds, "nondominated", spy_nd)
    solve(TRIANGLE, TRIANGLE.bounds, (6, 6, 6), refine=[2], progress=False, backend="numpy")
    assert seen and set(seen) == {("map", "numpy"), ("filter", "numpy")}
    calls = []
    with pytest.raises(ValueError, match="backend"):
        solve(lambda X: calls.append(X) or TRIANGLE(X), TRIANGLE.bounds, (4, 4, 4),
              progress=False, backend="gpu")
    assert not calls


def test_solve_evaluates_no_point_twice_over_three_rounds():
    rows = []

    def fun(X):
        rows.append(X.copy())
        return TRIANGLE.evaluate(X)

    solve(fun, TRIANGLE.bounds, (9, 9, 9), refine=[(3, 3, 3), (3, 3, 3)], progress=False)
    X = np.concatenate(rows)
    assert np.unique(X, axis=0).shape[0] == X.shape[0]


def test_offsets_of_a_radius_are_the_box_without_its_centre():
    off = blocks._offsets(np.array([1, 2]))
    want = [o for o in itertools.product(range(-1, 2), range(-2, 3)) if any(o)]
    assert sorted(map(tuple, off.tolist())) == sorted(want)
