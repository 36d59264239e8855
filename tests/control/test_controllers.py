"""Controller structures of scmpaper.control.controllers against python-control's block algebra.

Each structure's closed loop (r -> y and r -> u) is compared with the transfer functions
built by python-control from the plant and the controller (``feedback``), through step
responses on a time grid and through the closed-loop poles.
"""

import control
import numpy as np
import pytest

from scmpaper.control.continuous import step_response
from scmpaper.control.controllers import (
    FILTERED,
    STRUCTURES,
    controller_basis,
    controller_closed_loop,
    controller_response,
)

# DC motor speed (CTMS): relative degree 2
MOTOR = control.tf([0.01], [0.005, 0.06, 0.1001])
# relative degree 1
LAG = control.tf([2.0, 1.0], [1.0, 3.0, 2.0])
N = 50.0
s = control.tf("s")
T = np.linspace(0.0, 3.0, 301)

GAINS = {"pid": [40.0, 60.0, 2.0], "pid_error": [40.0, 60.0, 2.0], "pidf": [40.0, 60.0, 2.0],
         "pi": [40.0, 60.0], "pd": [40.0, 2.0], "pidf_t": [40.0, 60.0, 2.0, 0.02],
         "pidf_tb": [40.0, 60.0, 2.0, 0.02, 0.6], "pidf_tbc": [40.0, 60.0, 2.0, 0.02, 0.6, 0.3]}


def _two_dof(g, plant):
    """(Y/R, U/R, C) of u = C_r r - C y, both built from scratch."""
    kp, ki, kd, tf = g[:4]
    b = g[4] if len(g) > 4 else 1.0
    c = g[5] if len(g) > 5 else 0.0
    D = kd * s / (1 + tf * s)
    C = kp + ki / s + D
    Cr = kp * b + ki / s + c * D
    yr = control.minreal(Cr * plant / (1 + C * plant), verbose=False)
    ur = control.minreal(Cr / (1 + C * plant), verbose=False)
    return yr, ur, C


def _reference(structure, g, plant):
    """(Y/R, U/R or None, C) by block algebra."""
    if structure in FILTERED:
        return _two_dof(g, plant)
    kp = g[0]
    ki = g[1] if structure in ("pid", "pid_error", "pidf", "pi") else 0.0
    kd = g[-1] if structure != "pi" else 0.0
    I = ki / s if ki else 0 * s  # noqa: E741
    D = kd * s / (1 + s / N) if structure == "pidf" else kd * s
    C = kp + I + D
    if structure in ("pid", "pd"):  # derivative on the output only
        Cr = kp + I
        yr = control.minreal(Cr * plant / (1 + C * plant), verbose=False)
        ur = control.minreal(Cr / (1 + C * plant), verbose=False)
    else:
        yr = control.minreal(C * plant / (1 + C * plant), verbose=False)
        ur = None if structure == "pid_error" else control.minreal(C / (1 + C * plant),
                                                                     verbose=False)
    return yr, ur, C


@pytest.mark.parametrize("structure", list(STRUCTURES))
def test_structures_match_block_algebra(structure):
    g = np.array(GAINS[structure])
    loops = controller_closed_loop(MOTOR, g[None], structure, filter_N=N)
    yr, ur, _ = _reference(structure, g, MOTOR)
    y = step_response(loops.A, loops.B, loops.C, loops.D, T)[0]
    y_ref = control.step_response(yr, T).outputs
    np.testing.assert_allclose(y, y_ref, atol=1e-7 * np.abs(y_ref).max())
    if ur is not None:
        u = step_response(loops.A, loops.B, loops.Cu, loops.Du, T)[0]
        u_ref = control.step_response(ur, T).outputs
        np.testing.assert_allclose(u, u_ref, atol=1e-7 * np.abs(u_ref).max())
    # closed-loop poles: the roots of 1 + C P (the filter / integrator states included)
    ref = np.sort_complex(control.poles(control.feedback(_reference(structure, g, MOTOR)[2]
                                                         * MOTOR, 1)))
    got = np.sort_complex(loops.poles()[0])
    np.testing.assert_allclose(got, ref, rtol=1e-6)


def test_filtered_pid_on_a_relative_degree_one_plant():
    g = np.array([[3.0, 2.0, 0.5]])
    loops = controller_closed_loop(LAG, g, "pidf", filter_N=N)
    yr, _, _ = _reference("pidf", g[0], LAG)
    y = step_response(loops.A, loops.B, loops.C, loops.D, T)[0]
    np.testing.assert_allclose(y, control.step_response(yr, T).outputs, atol=1e-8)
    for structure in ("pid", "pid_error", "pd"):
        with pytest.raises(ValueError, match="relative degree >= 2"):
            controller_closed_loop(LAG, np.ones((1, len(STRUCTURES[structure][0]))), structure)


def test_basis_is_the_controller_frequency_response():
    w = np.logspace(-2, 3, 50)
    for structure, g in GAINS.items():
        _, _, C = _reference(structure, np.array(g), MOTOR)
        got = controller_response(structure, np.array([g, g]), 1j * w, N)
        np.testing.assert_allclose(got[1], C(1j * w), rtol=1e-12)
        pointwise = controller_response(structure, np.tile(g, (w.size, 1)), 1j * w, N,
                                        pointwise=True)
        np.testing.assert_allclose(pointwise, C(1j * w), rtol=1e-12)
        if structure in FILTERED:
            with pytest.raises(ValueError, match="not linear"):
                controller_basis(structure, 1j * w, N)
        else:
            np.testing.assert_allclose(np.array(g) @ controller_basis(structure, 1j * w, N),
                                       C(1j * w), rtol=1e-12)


@pytest.mark.parametrize("structure", FILTERED)
def test_filtered_structures_on_a_relative_degree_one_plant(structure):
    g = np.array(GAINS[structure])
    g[:3] = [3.0, 2.0, 0.5]
    loops = controller_closed_loop(LAG, g[None], structure)
    yr, ur, _ = _two_dof(g, LAG)
    for row, D, ref in ((loops.C, loops.D, yr), (loops.Cu, loops.Du, ur)):
        got = step_response(loops.A, loops.B, row, D, T)[0]
        want = control.step_response(ref, T).outputs
        np.testing.assert_allclose(got, want, atol=1e-8 * max(1.0, np.abs(want).max()))


def test_set_point_weights_only_move_the_reference_path():
    # b = 1, c = 0 is "pidf_t"; the poles never depend on b or c
    g6 = np.array([[40.0, 60.0, 2.0, 0.02, 1.0, 0.0], [40.0, 60.0, 2.0, 0.02, 0.2, 0.9]])
    six = controller_closed_loop(MOTOR, g6, "pidf_tbc")
    four = controller_closed_loop(MOTOR, g6[:1, :4], "pidf_t")
    five = controller_closed_loop(MOTOR, g6[:, :5], "pidf_tb")
    for M in ("A", "B", "C", "Cu", "Du"):
        np.testing.assert_allclose(getattr(six, M)[0], getattr(four, M)[0], rtol=1e-14)
    np.testing.assert_allclose(six.A[1], five.A[1], rtol=1e-14)
    np.testing.assert_allclose(np.sort_complex(six.poles()[1]), np.sort_complex(six.poles()[0]))
    with pytest.raises(ValueError, match="T_f must be > 0"):
        controller_closed_loop(MOTOR, [[1.0, 1.0, 1.0, 0.0]], "pidf_t")


def test_bad_input():
    with pytest.raises(ValueError, match="controller structure must be one of"):
        controller_closed_loop(MOTOR, np.ones((1, 3)), "lead")
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        controller_closed_loop(MOTOR, np.ones((1, 3)), "pi")
    with pytest.raises(ValueError, match="strictly proper"):
        controller_closed_loop(control.tf([1.0, 1.0], [1.0, 2.0]), np.ones((1, 2)), "pi")
    with pytest.raises(ValueError, match="filter_N"):
        controller_closed_loop(MOTOR, np.ones((1, 3)), "pidf", filter_N=0.0)
    assert controller_closed_loop(MOTOR, np.empty((0, 3)), "pidf").A.shape == (0, 4, 4)


@pytest.mark.parametrize("structure, gains, s, pointwise, match", [
    ("pidf_t", np.ones((2, 3)), np.ones(4) * 1j, False, r"shape \(n, 4\)"),
    ("pidf_t", np.ones(4), np.ones(4) * 1j, False, r"shape \(n, 4\)"),
    ("pid", np.ones((2, 3)), np.ones((3, 2)) * 1j, False, r"s must have shape \(m,\)"),
    ("pidf_tb", np.ones((2, 5)), np.ones(3) * 1j, True, r"s must have shape \(2,\)"),
])
def test_controller_response_names_a_wrong_shape(structure, gains, s, pointwise, match):
    with pytest.raises(ValueError, match=match):
        controller_response(structure, gains, s, pointwise=pointwise)
