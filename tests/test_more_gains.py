"""Problems with 4-6 controller parameters against python-control, built from scratch.

The two-degree-of-freedom loop ``u = C_r r - C y`` with
``C = kp + ki/s + kd s/(1 + T_f s)`` and ``C_r = kp b + ki/s + c kd s/(1 + T_f s)`` is
assembled from transfer functions by python-control's block algebra; its step response on
a fine grid gives peak time, overshoot, IAE and peak control, and ``stability_margins`` of
``C P`` the margins.
"""

import pickle
import warnings

import control
import numpy as np
import pytest

from scmpaper.control.controllers import STRUCTURES
from scmpaper.paper import oscillator_gains, pid_oscillator
from scmpaper.problems import dc_motor_gains, pid_problem
from scmpaper.problems.more_gains import LADDER

s = control.tf("s")


def _loops(x, plant):
    kp, ki, kd, tf = x[:4]
    b = x[4] if len(x) > 4 else 1.0
    c = x[5] if len(x) > 5 else 0.0
    C = kp + ki / s + kd * s / (1 + tf * s)
    Cr = kp * b + ki / s + c * kd * s / (1 + tf * s)
    yr = control.minreal(Cr * plant / (1 + C * plant), verbose=False)
    ur = control.minreal(Cr / (1 + C * plant), verbose=False)
    return yr, ur, C * plant


@pytest.mark.parametrize("q, x", [(4, [30.0, 10.0, 1.5, 0.02]),
                                  (4, [20.0, 30.0, 1.0, 0.03]),
                                  (5, [20.0, 30.0, 1.0, 0.03, 0.9]),
                                  (6, [45.0, 5.0, 1.8, 0.01, 0.8, 0.6]),
                                  (6, [15.0, 30.0, 1.2, 0.04, 1.0, 1.0])])
def test_oscillator_objectives_match_python_control(q, x):
    p = oscillator_gains(q)
    t_p, M_p, iae = p.evaluate(x)[0]
    yr, _, _ = _loops(x, p.plant)
    t = np.linspace(0.0, p.t_final, 100_001)
    y = control.step_response(yr, t).outputs
    # the exact peak is at least the sampled one, and above it by O(h^2 y'') only
    assert max(0.0, y.max() - 1.0) - 1e-9 <= M_p <= max(0.0, y.max() - 1.0) + 2e-5
    assert iae == pytest.approx(np.trapezoid(np.abs(1.0 - y), t), rel=1e-5)
    if M_p > 0:  # the highest peak (three of the five designs overshoot)
        assert t_p == pytest.approx(t[np.argmax(y)], abs=2 * (t[1] - t[0]))
    else:  # no overshoot: these responses creep up, the peak is the horizon
        assert t_p == p.t_final and y.max() <= 1.0


def test_dc_motor_objectives_match_python_control():
    p = dc_motor_gains(6)
    x = [80.0, 150.0, 4.0, 0.02, 0.7, 0.4]
    itae, M_p, u_max, pm = p.evaluate(x)[0]
    yr, ur, L = _loops(x, p.plant)
    t = np.linspace(0.0, p.t_final, 60_001)
    y = control.step_response(yr, t).outputs
    u = control.step_response(ur, t).outputs
    assert M_p == pytest.approx(max(0.0, y.max() - 1.0), abs=1e-6)
    assert itae == pytest.approx(np.trapezoid(t * np.abs(1.0 - y), t), rel=1e-4)
    assert u_max == pytest.approx(np.abs(u).max(), rel=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, pm_ref, *_ = control.stability_margins(L)
    assert -pm == pytest.approx(pm_ref, abs=1e-6)


def test_the_ladder_nests():
    # b = 1, c = 0 is the four-parameter loop; T_f -> 0 is the paper's law (24)
    x6 = np.array([[40.0, 2.8796, 1.9792, 0.01, 1.0, 0.0]])
    F6 = oscillator_gains(6).evaluate(x6)
    np.testing.assert_allclose(oscillator_gains(4).evaluate(x6[:, :4]), F6, rtol=1e-12)
    np.testing.assert_allclose(oscillator_gains(5).evaluate(x6[:, :5]), F6, rtol=1e-12)
    p3 = oscillator_gains(3)
    assert p3.controller == "pid" and p3.divisions == pid_oscillator().divisions
    np.testing.assert_array_equal(p3.evaluate(x6[:, :3]), pid_oscillator().evaluate(x6[:, :3]))
    # a filter 1e-6 s fast: a stiff loop, on the numpy reference path (the compiled kernel
    # is meant for the box's T_f >= 0.002 s)
    near = pid_problem(p3.plant, np.r_[p3.bounds, [[1e-7, 1e-6]]], (2, 2, 2, 2),
                       controller="pidf_t", backend="numpy")
    np.testing.assert_allclose(near.evaluate(np.c_[x6[:, :3], [[1e-6]]])[0],
                               p3.evaluate(x6[:, :3])[0], atol=1e-5)
    for q, structure in LADDER.items():
        p = oscillator_gains(q)
        assert p.n_var == q == len(STRUCTURES[structure][0])
        assert p.variable_names == STRUCTURES[structure][0]


def test_margins_ignore_the_set_point_weights():
    p = dc_motor_gains(6, objectives=("gain_margin", "phase_margin", "M_s"))
    X = np.array([[80.0, 150.0, 4.0, 0.02, 1.0, 0.0], [80.0, 150.0, 4.0, 0.02, 0.1, 0.9]])
    F = p.evaluate(X)
    np.testing.assert_array_equal(F[0], F[1])


def test_bad_ladders_and_filters():
    with pytest.raises(ValueError, match="q must be one of"):
        oscillator_gains(7)
    with pytest.raises(ValueError, match="divisions must have 5"):
        oscillator_gains(5, divisions=(2, 2, 2, 2))
    with pytest.raises(ValueError, match="divisions must be a whole number.*30.7"):
        oscillator_gains(4, divisions=(30.7, 18, 8, 6))  # not truncated to 30
    with pytest.raises(ValueError, match=r"bounds\[3\] \(T_f"):
        pid_problem(control.tf([1.0], [1.0, 1.0, 1.0]), [[1, 2], [1, 2], [1, 2], [0, 1]],
                    (2, 2, 2, 2), controller="pidf_t")


def test_filtered_problems_pickle_for_worker_processes():
    p = oscillator_gains(6)
    X = np.array([[40.0, 10.0, 1.5, 0.01, 0.7, 0.2]])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(p)).evaluate(X), p.evaluate(X))
