"""Decision support on fronts whose knee, ideal-nearest point and feasible set are known."""

import numpy as np
import pytest

from scmpaper.evaluation import decision
from scmpaper.show.parallel_coordinates import parallel_coordinates


def _circle_front(m=201):
    # f2 = 1 - sqrt(1 - (1 - f1)^2)... use the quarter circle (1 - f1)^2 + (1 - f2)^2 = 1
    th = np.linspace(0.0, np.pi / 2, m)
    return np.column_stack([1 - np.sin(th), 1 - np.cos(th)])


def test_knee_of_a_quarter_circle_is_its_middle():
    F = _circle_front()
    k = decision.knee_point(F)
    # the extreme points are (0, 1) and (1, 0); the farthest point from f1 + f2 = 1 towards
    # the ideal (0, 0) is on the diagonal, at 1 - 1/sqrt(2) in each objective
    np.testing.assert_allclose(F[k], 1 - 1 / np.sqrt(2), atol=1e-2)
    # scaling one objective does not move the knee (normalised objectives)
    assert decision.knee_point(F * [1.0, 1000.0]) == k


def test_knee_of_a_skewed_front_brute_force():
    # points of a skewed convex surface in 3 objectives, with its three extreme points
    rng = np.random.default_rng(1)
    u = np.abs(rng.normal(size=(400, 3)))
    u = np.vstack([np.eye(3), u / np.linalg.norm(u, axis=1, keepdims=True)])
    F = (1 - u) * [1.0, 3.0, 0.2] + 0.3 * (1 - u[:, :1]) ** 2
    k = decision.knee_point(F)
    Fn = (F - F.min(0)) / (F.max(0) - F.min(0))
    E = Fn[[np.argmin(Fn[:, j]) for j in range(3)]]
    assert np.linalg.matrix_rank(E) == 3
    # brute force: signed distance to the plane through the extremes, towards the ideal
    n = np.cross(E[1] - E[0], E[2] - E[0])
    n = n if n @ (np.zeros(3) - E[0]) > 0 else -n
    d = (Fn - E[0]) @ n / np.linalg.norm(n)
    assert k == int(np.argmax(d))


def test_closest_to_ideal_brute_force():
    rng = np.random.default_rng(0)
    F = rng.random((300, 4)) * [1, 10, 100, 0.1]
    i = decision.closest_to_ideal(F)
    Fn = (F - F.min(0)) / (F.max(0) - F.min(0))
    assert i == int(np.argmin(np.linalg.norm(Fn, axis=1)))
    assert decision.closest_to_ideal(F, p=np.inf) == int(np.argmin(Fn.max(axis=1)))


def test_constraint_mask():
    F = np.array([[0.0, 0.01, -50.0], [1.0, 0.2, -60.0], [2.0, 0.04, -30.0]])
    names = ("t_s", "M_p", "phase_margin")
    np.testing.assert_array_equal(decision.constraint_mask(F, names, {"M_p": 0.05}),
                                  [True, False, True])
    got = decision.constraint_mask(F, names, ["M_p <= 0.05", "phase_margin >= 45"])
    np.testing.assert_array_equal(got, [True, False, False])
    got = decision.constraint_mask(F, names, [("t_s", ">=", 1.0)])
    np.testing.assert_array_equal(got, [False, True, True])
    with pytest.raises(ValueError, match="unknown objective 'ISE'"):
        decision.constraint_mask(F, names, {"ISE": 1.0})
    with pytest.raises(ValueError, match="NAME <= VALUE"):
        decision.parse_constraint("M_p < 0.05")


def test_parallel_coordinates_figure():
    F = _circle_front(11)
    X = np.column_stack([np.arange(11.0), np.arange(11.0) ** 2])
    fig = parallel_coordinates(F, ["a", "b"], pareto_set=X, variable_names=["x", "y"],
                                        constraints={"a": 0.5}, marks={"knee": 5})
    trace = fig.data[0]
    assert trace.type == "parcoords"
    assert [d.label for d in trace.dimensions] == ["x", "y", "a", "b"]
    np.testing.assert_allclose(trace.dimensions[2].constraintrange, [F[:, 0].min(), 0.5])
    assert list(np.asarray(trace.line.color)).count(1.0) == 1
    with pytest.raises(ValueError, match="finite"):
        parallel_coordinates(np.array([[np.inf, 1.0]]), ["a", "b"])


def test_a_bound_may_name_the_quantity_a_reader_knows():
    """``PM >= 45`` is ``phase_margin >= 45``: the phase margin in degrees, as printed."""
    F = np.array([[0.0, 0.01, -50.0], [1.0, 0.2, -60.0], [2.0, 0.04, -30.0]])
    names = ("t_s", "M_p", "phase_margin")
    np.testing.assert_array_equal(decision.constraint_mask(F, names, ["PM >= 45"]),
                                  decision.constraint_mask(F, names, ["phase_margin >= 45"]))
    np.testing.assert_array_equal(decision.constraint_mask(F, names, ["PM <= 55"]),
                                  [True, False, True])
    with pytest.raises(ValueError, match="unknown objective 'PM'"):
        decision.constraint_mask(F[:, :2], names[:2], ["PM >= 45"])


def test_margin_constraints_are_in_the_units_shown():
    """Issue 23: ``phase_margin >= 45`` filtered on -PM (every design failed), and
    ``gain_margin`` on 1/GM. The bound is on PM in degrees and on GM as a ratio (or in dB
    by that name), the quantities the summary prints, computed here by hand."""
    pm = np.array([40.9, 50.0, 140.6, 45.0])
    gm = np.array([1.5, 2.0, np.inf, 4.0])  # an infinite GM is the objective 1/GM = 0
    F = np.column_stack([-pm, 1.0 / gm])
    names = ("phase_margin", "gain_margin")
    mask = decision.constraint_mask
    np.testing.assert_array_equal(mask(F, names, ["phase_margin >= 45"]), pm >= 45)
    np.testing.assert_array_equal(mask(F, names, ["gain_margin >= 2"]), gm >= 2)
    np.testing.assert_array_equal(mask(F, names, ["GM <= 3"]), gm <= 3)
    db = 20 * np.log10(gm)
    np.testing.assert_array_equal(mask(F, names, ["GM_dB >= 6"]), db >= 6)
    np.testing.assert_array_equal(mask(F, names, ["1/GM <= 0.5"]), 1 / gm <= 0.5)
    np.testing.assert_array_equal(mask(F, names, {"PM": 100.0}), pm <= 100)
    with pytest.raises(ValueError, match="may name .*'PM', 'GM', 'GM_dB', '1/GM'"):
        mask(F, names, ["margin >= 1"])


def test_parallel_coordinates_show_the_phase_margin_positive():
    F = np.array([[0.01, -50.0], [0.2, -60.0], [0.04, -30.0]])
    fig = parallel_coordinates(F, ["M_p", "phase_margin"],
                               constraints={"M_p": 0.05, "phase_margin": -45.0})
    m_p, pm = fig.data[0].dimensions
    assert pm.label == "PM [deg]"
    np.testing.assert_allclose(pm.values, [50.0, 60.0, 30.0])
    np.testing.assert_allclose(pm.constraintrange, [45.0, 60.0])  # PM >= 45
    np.testing.assert_allclose(m_p.constraintrange, [0.01, 0.05])
    assert fig.layout.margin.t > 90  # room for the title above the axis labels
