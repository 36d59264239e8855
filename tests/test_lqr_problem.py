"""The Sect. 4.1 problem (FOPTD plant, 0.5 s input delay, digital LQR) end to end.

Checked against the paper's printed numbers (Fig. 4) and against a slow,
independent computation: scipy's ZOH and DARE per design and a simulation of
the delayed loop with an explicit buffer of past controls (and, for a few
designs, python-control's interconnection of the plant, a z^-N delay and the
controller).
"""

from collections import deque
from functools import cache

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from scmpaper.paper import lqr_foptd

DT, N, N_STEPS = 0.05, 10, 100
FIG4 = np.array([3.10, 495.0, 0.012])


@cache
def _plant():
    A = np.array([[-1.0, 0.0], [1.0, 0.0]])
    BE = np.array([[1.0, 0.0], [0.0, -1.0]])  # columns: u (delayed) and r, eq. (18)
    Phi, G, *_ = scipy.signal.cont2discrete((A, BE, np.eye(2), np.zeros((2, 2))), DT)
    return Phi, G[:, :1], G[:, 1]


def _reference_gain(x):
    """scipy DARE on the extended system (19)-(20), built by hand."""
    Phi, Gam, _ = _plant()
    S = 2 + N
    Az = np.zeros((S, S))
    Az[:2, :2], Az[:2, 2] = Phi, Gam[:, 0]
    Az[2:-1, 3:] = np.eye(N - 1)
    Bz = np.zeros((S, 1))
    Bz[-1] = 1.0
    Q = np.diag(np.r_[x[:2], np.zeros(N)])
    R = np.array([[x[2]]])
    P = scipy.linalg.solve_discrete_are(Az, Bz, Q, R)
    return np.linalg.solve(R + Bz.T @ P @ Bz, Bz.T @ P @ Az)[0]


def _reference_response(K):
    """u(k) = -k_x x(k) - sum_i k_i u(k-N+i-1), the plant fed by a FIFO of past controls."""
    Phi, Gam, Ed = _plant()
    x = np.zeros(2)
    past = deque([0.0] * N)  # u(k-N), ..., u(k-1)
    y = [x[0]]
    for _ in range(N_STEPS):
        u = -K[:2] @ x - np.dot(K[2:], past)
        x = Phi @ x + Gam[:, 0] * past[0] + Ed  # r = 1
        past.popleft()
        past.append(u)
        y.append(x[0])
    return np.array(y)


def _reference_objectives(y):
    """t_p, M_p (fraction), e_IAE (trapezoid), with the documented conventions."""
    e = np.abs(1.0 - y)
    if e[-N_STEPS // 10:].max() > 0.02:
        return [np.inf] * 3
    k = next(i for i in range(len(y)) if y[i] >= y.max() - 1e-9)
    iae = sum(0.5 * (e[i] + e[i + 1]) * DT for i in range(N_STEPS))
    return [k * DT, max(0.0, y.max() - 1.0), iae]


def _control_response(K):
    """The same loop as a python-control interconnection with the delay as z^-N."""
    Phi, Gam, Ed = _plant()
    plant = control.ss(Phi, np.column_stack([Gam, Ed]), np.eye(2), 0, DT,
                       inputs=["ud", "r"], outputs=["x1", "x2"], name="plant")
    zN = [1.0] + [0.0] * N
    delay = control.tf2ss(control.tf([1.0], zN, DT), inputs="u", outputs="ud", name="delay")
    # sum_i k_i u(k-N+i-1) = F(z) u with F(z) = sum_i k_i z^(i-1) / z^N
    fir = control.tf2ss(control.tf(K[2:][::-1], zN, DT), inputs="u", outputs="f", name="fir")
    law = control.ss([], [], [], [[-K[0], -K[1], -1.0]], DT, inputs=["x1", "x2", "f"],
                     outputs="u", name="law")
    loop = control.interconnect([plant, delay, fir, law], inplist=["r"], outlist=["x1"])
    T = DT * np.arange(N_STEPS + 1)
    return control.forced_response(loop, T=T, U=np.ones(N_STEPS + 1)).outputs


@pytest.fixture(scope="module")
def problem():
    return lqr_foptd()


def test_paper_setup(problem):
    assert problem.n_delay == N and problem.n_steps == N_STEPS
    assert problem.Az.shape == (12, 12)


def test_fig4_gains(problem):
    # printed under Fig. 4: k_x = [53.62, 110.93]
    K = problem.gains(FIG4)[0]
    np.testing.assert_array_equal(np.round(K[:2], 2), [53.62, 110.93])
    np.testing.assert_allclose(K, _reference_gain(FIG4), rtol=1e-10)


def test_fig4_peak_time_and_overshoot(problem):
    t_p, M_p, _ = problem.evaluate(FIG4)[0]
    assert t_p == pytest.approx(1.05, rel=1e-12)  # Fig. 4: t_p = 1.05
    # Fig. 4 prints M_p = 0.1839, in percent; the package's M_p is a fraction
    assert round(100 * M_p, 4) == 0.1839
    ref = _reference_objectives(_reference_response(_reference_gain(FIG4)))
    assert M_p == pytest.approx(ref[1], rel=1e-9)


def test_fig4_iae_is_at_least_the_dead_time(problem):
    # Fig. 4 prints e_IAE = 0.4407, which (16) cannot give: u(k) enters the plant N
    # samples later, so y = 0 and |r - y| = 1 on at least the first tau = 0.5 s of a unit
    # step, and e_IAE >= 0.5 for every design. We report (16) instead.
    e_iae = problem.evaluate(FIG4)[0, 2]
    assert e_iae >= 0.5
    y = problem.response(FIG4).y
    assert np.all(y[:N + 1] <= 0.0)  # nothing reaches the output before the dead time


def test_fig4_response_matches_python_control(problem):
    K = problem.gains(FIG4)[0]
    np.testing.assert_allclose(problem.response(FIG4).y, _control_response(K), atol=1e-12)


def test_random_designs_match_slow_reference(problem):
    rng = np.random.default_rng(41)
    lo, hi = problem.bounds.T
    X = lo + (hi - lo) * rng.random((200, 3))
    F = problem.evaluate(X)
    K = problem.gains(X)
    assert F.shape == (200, 3) and np.isfinite(F).all()
    for i in range(200):
        Kref = _reference_gain(X[i])
        np.testing.assert_allclose(K[i], Kref, rtol=1e-9)
        ref = _reference_objectives(_reference_response(Kref))
        assert F[i, 0] == pytest.approx(ref[0], rel=1e-12)
        np.testing.assert_allclose(F[i, 1:], ref[1:], rtol=1e-9, atol=1e-14)
    for i in range(0, 200, 70):  # python-control's own simulation of a few loops
        np.testing.assert_allclose(problem.response(X[i]).y, _control_response(K[i]),
                                   atol=1e-12)


def test_bad_input():
    with pytest.raises(ValueError, match="tau"):
        lqr_foptd(tau=-0.5)
    with pytest.raises(ValueError, match=r"tau.*dt"):
        lqr_foptd(tau=0.52)
    p = lqr_foptd()
    with pytest.raises(ValueError, match="X"):
        p.evaluate(np.array([[3.0, np.nan, 0.012]]))
    with pytest.raises(ValueError, match="X"):
        p.evaluate(np.array([[3.0, np.inf, 0.012]]))
    with pytest.raises(ValueError, match="X"):
        p.evaluate(np.ones((2, 4)))
    with pytest.raises(ValueError, match="R > 0"):
        p.evaluate(np.array([[3.0, 400.0, 0.0]]))
    with pytest.raises(ValueError, match="R > 0"):
        p.evaluate(np.array([[3.0, 400.0, -0.01]]))


def test_empty_batch(problem):
    assert problem.evaluate(np.zeros((0, 3))).shape == (0, 3)
