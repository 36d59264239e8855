"""explore(): the budgeted cell mapping, on problems with a known Pareto set, and its parts
(strata, the scale quotient, the search surrogate, the counting)."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import scmpaper
from scmpaper.cellmapping.exploration import explore
from scmpaper.cellmapping.grid import CellGrid
from scmpaper.cellmapping.invariance import ScaleQuotient, detect_invariance
from scmpaper.evaluation.testproblems import triangle_problem
from scmpaper.testing import face_problem, zdt3, zdt3_set

TRIANGLE = triangle_problem()


class Counted:
    """A problem's objectives, counting the rows they are called on."""

    def __init__(self, fun, bounds):
        self.fun, self.bounds, self.calls = fun, np.asarray(bounds, float), 0

    def evaluate(self, X):
        self.calls += X.shape[0]
        return self.fun(X)


class Ratios:
    """Objectives of the ratios (x1 / x3, x2 / x3) only: the anchor problem on them, a
    scale invariance like the LQR weights'."""

    bounds = np.array([[1.0, 3.0], [2.0, 6.0], [0.5, 1.5]])
    divisions = (8, 8, 8)
    anchors = np.array([[2.5, 5.0], [4.0, 6.5], [3.0, 9.0]])

    def __init__(self):
        self.calls = 0

    def evaluate(self, X):
        self.calls += X.shape[0]
        r = X[:, :2] / X[:, 2:]
        return np.sum((r[:, None, :] - self.anchors[None]) ** 2, axis=2)


def hausdorff(A, B):
    return max(cKDTree(B).query(A)[0].max(), cKDTree(A).query(B)[0].max())


@pytest.mark.parametrize("budget", [300, 2_000, 6_000])
def test_the_evaluations_reported_are_the_objectives_calls_within_the_budget(budget):
    p = Counted(TRIANGLE.evaluate, TRIANGLE.bounds)
    res = explore(p, budget, progress=False)
    assert res.n_evaluations == p.calls <= budget
    assert sum(ph.n_evaluations for ph in res.phases) == res.n_evaluations
    assert sum(ph.n_front for ph in res.phases) == res.n_pareto
    np.testing.assert_array_equal(res.pareto_front, TRIANGLE(res.pareto_set))


def test_the_distance_to_the_pareto_set_falls_with_the_budget():
    S = TRIANGLE.pareto_sample(5_000)
    d = [hausdorff(explore(TRIANGLE, n, progress=False).pareto_set, S)
         for n in (1_000, 4_000, 16_000)]
    assert d[0] > d[1] > d[2]


def test_a_pareto_set_on_a_face_is_returned_exactly_on_the_face():
    problem, on_face = face_problem()
    res = explore(problem, 6_000, progress=False)
    assert any("x3 = -2" in s for s in res.strata)
    assert np.all(res.pareto_set[:, 2] == -2.0)  # none of the designs is off the face
    assert np.median(on_face.pareto_distance(res.pareto_set)) < 0.02


@pytest.mark.slow
def test_every_piece_of_a_disconnected_front_is_found():
    S = zdt3_set()
    p = Counted(zdt3, [[0.0, 1.0], [0.0, 1.0]])
    res = explore(p, 4_000, progress=False)
    F = zdt3(S)
    # each piece of the true front has a result point within 0.02 of it
    pieces = np.split(np.arange(S.shape[0]), np.flatnonzero(np.diff(S[:, 0]) > 0.05) + 1)
    tree = cKDTree(res.pareto_front)
    assert all(tree.query(F[i])[0].min() < 0.02 for i in pieces)


@pytest.mark.slow
def test_a_scale_invariance_is_found_and_the_reduced_run_has_the_full_runs_front():
    p = Ratios()
    g = CellGrid(p.bounds, (6, 6, 6))
    F = p.evaluate(g.centres(g.all_cells()))
    assert detect_invariance(g, g.all_cells(), F, confirm=p.evaluate).scale
    # near but not exact (the PID gains of Sect. 4.2): screened in, not confirmed
    pid = scmpaper.pid_oscillator()
    g = CellGrid(pid.bounds, (21, 13, 6))
    inv = detect_invariance(g, g.all_cells(), pid.evaluate(g.centres(g.all_cells())),
                            confirm=pid.evaluate)
    assert inv.euler_residual < 0.2 and not inv.scale
    reduced = explore(p, 4_000, progress=False)
    full = explore(Ratios(), 4_000, progress=False, reduce=False)
    assert reduced.invariance.scale and full.invariance is None
    assert reduced.n_skipped > 0  # ratios no design of the box has: not evaluated
    # the same front: each run's points lie near the other's, relative to the front's size
    size = np.ptp(full.pareto_front, axis=0).max()
    a = cKDTree(full.pareto_front).query(reduced.pareto_front)[0]
    b = cKDTree(reduced.pareto_front).query(full.pareto_front)[0]
    assert np.median(a) < 0.01 * size and np.median(b) < 0.01 * size
    assert np.all((reduced.pareto_set >= p.bounds[:, 0]) & (reduced.pareto_set <= p.bounds[:, 1]))


def test_the_scale_quotient_maps_ratios_to_designs_of_the_box():
    sq = ScaleQuotient(Ratios.bounds)
    rng = np.random.default_rng(0)
    X = Ratios.bounds[:, 0] + rng.random((500, 3)) * np.ptp(Ratios.bounds, axis=1)
    Y = sq.from_design(X)
    assert sq.in_domain(Y).all()
    back = sq.to_design(Y)
    np.testing.assert_allclose(sq.from_design(back), Y, atol=1e-12)
    assert np.all((back >= Ratios.bounds[:, 0]) & (back <= Ratios.bounds[:, 1]))
    corner = np.array([[np.log(3.0 / 0.5) + 0.1, np.log(2.0 / 1.5)]])  # beyond every design
    assert not sq.in_domain(corner)[0]


def test_the_search_surrogate_is_used_and_the_true_objectives_reported():
    p = scmpaper.pid_oscillator()
    res = explore(p, 3_000, progress=False)
    assert res.surrogate == "signed overshoot M_p"
    np.testing.assert_array_equal(res.pareto_front, p.evaluate(res.pareto_set))
    assert np.all(res.pareto_front[:, 1] >= 0)


def test_the_parts_can_be_switched_off():
    res = explore(TRIANGLE, 2_000, progress=False, strata=False, continuation=False)
    assert [p.name for p in res.phases] == ["grid", "cells"]
    res = explore(TRIANGLE, 2_000, progress=False, recovery=False)
    assert "by their centres" in res.phases[1].detail


def test_bad_input_is_refused_before_any_evaluation():
    p = Counted(TRIANGLE.evaluate, TRIANGLE.bounds)
    with pytest.raises(ValueError, match="budget"):
        explore(p, 10, progress=False)
    with pytest.raises(ValueError, match="backend"):
        explore(p, 1_000, progress=False, backend="gpu")
    assert p.calls == 0


def test_it_is_on_the_package_face():
    assert scmpaper.explore is explore


def test_strata_hold_variables_at_their_bounds_and_find_the_active_face():
    from scmpaper.cellmapping.rounds import (
        CentreCache,
        Evaluator,
        MapOptions,
        RoundValues,
        run_round,
    )
    from scmpaper.cellmapping.strata import Stratum, active_faces

    problem, _ = face_problem()
    whole = Stratum.whole(problem.bounds)
    assert whole.describe() == "box" and len(whole.real_faces()) == 6
    face = whole.face(2, 0, problem.bounds[:2])
    X = face.embed([[0.5, -1.0], [1.0, 1.5]])
    np.testing.assert_array_equal(X[:, 2], [-2.0, -2.0])
    assert face.describe() == "x3 = -2" and face.dimension == 2
    edge = face.face(0, 1, [[-2.0, 0.0]])  # x1 = 2 on it; its box covers half of x2
    assert edge.held == ((0, 1), (2, 0)) and edge.real_faces() == [(0, 0)]
    g = CellGrid(problem.bounds, (8, 8, 8))
    values = RoundValues(g, CentreCache(g.bounds, g.divisions), Evaluator(problem.evaluate))
    rnd = run_round(values, g.all_cells(), MapOptions())
    found = active_faces(g, rnd.cells, rnd.F, rnd.kept, whole)
    assert [(i, side) for i, side, _ in found] == [(2, 0)]  # the face z = -2 only
