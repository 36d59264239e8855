"""Plant models and PID closed loops against python-control's own algebra."""

import control
import numpy as np
import pytest

from scmpaper.control import plants
from scmpaper.control.controllers import pid_closed_loop


def test_oscillator_matches_transfer_function():
    wn, zeta = 5.0, 0.01
    sys = plants.oscillator(wn, zeta)
    ref = control.tf([wn**2], [1, 2 * zeta * wn, wn**2])
    w = np.logspace(-1, 2, 25)
    np.testing.assert_allclose(sys(1j * w).ravel(), ref(1j * w).ravel(), rtol=1e-12)


def test_foptd_is_eq_18():
    p = plants.foptd(K=2.0, T=0.5, tau=0.3)
    assert p.tau == 0.3
    # x1' = -x1/T + K/T u, x2' = x1 - r
    np.testing.assert_array_equal(p.A, [[-2.0, 0.0], [1.0, 0.0]])
    np.testing.assert_array_equal(p.B.ravel(), [4.0, 0.0])
    np.testing.assert_array_equal(p.E.ravel(), [0.0, -1.0])
    # the delay-free transfer u -> y is K / (T s + 1)
    g = control.ss2tf(p.ss()[0, 0])
    np.testing.assert_allclose(g(1j), 2.0 / (0.5j + 1), rtol=1e-12)


@pytest.mark.parametrize("bad", [dict(T=0.0), dict(tau=-0.1), dict(K=np.nan), dict(T=np.inf)])
def test_foptd_bad_input(bad):
    name = next(iter(bad))
    with pytest.raises(ValueError, match=name):
        plants.foptd(**bad)


def test_oscillator_bad_input():
    with pytest.raises(ValueError, match="omega_n"):
        plants.oscillator(omega_n=-1)
    with pytest.raises(ValueError, match="zeta"):
        plants.oscillator(zeta=-0.1)


def test_pid_closed_loop_matches_block_diagram():
    """r -> y and r -> u of law (24) against python-control's feedback algebra."""
    P = control.tf([25.0], [1, 0.1, 25.0])
    rng = np.random.default_rng(0)
    gains = rng.uniform([10, 1, 1], [50, 30, 2], size=(5, 3))
    loops = pid_closed_loop(plants.oscillator(), gains)
    s = control.tf("s")
    w = np.logspace(-1, 2, 15)
    for i, (kp, ki, kd) in enumerate(gains):
        Cpi = kp + ki / s
        T_ry = control.minreal(P * Cpi / (1 + P * (Cpi + kd * s)), verbose=False)
        T_ru = control.minreal(Cpi / (1 + P * (Cpi + kd * s)), verbose=False)
        ours = loops.system(i)
        np.testing.assert_allclose(ours[0, 0](1j * w).ravel(), T_ry(1j * w).ravel(), rtol=1e-9)
        np.testing.assert_allclose(ours[1, 0](1j * w).ravel(), T_ru(1j * w).ravel(), rtol=1e-9)


def test_pid_closed_loop_bad_input():
    with pytest.raises(ValueError, match="gains"):
        pid_closed_loop(plants.oscillator(), np.ones((4, 2)))
    with pytest.raises(ValueError, match="relative degree"):
        pid_closed_loop(control.tf([1.0], [1.0, 1.0]), np.ones((1, 3)))
    with pytest.raises(ValueError, match="SISO"):
        pid_closed_loop(control.ss(np.eye(2), np.eye(2), np.eye(2), 0), np.ones((1, 3)))
    assert pid_closed_loop(plants.oscillator(), np.empty((0, 3))).A.shape == (0, 3, 3)


def test_problems_pickle_for_process_pools():
    """A problem goes to a process pool or a Dask worker and evaluates the same there."""
    import pickle

    from scmpaper.paper import lqr_foptd, pid_oscillator

    X = np.array([[40.0, 2.8796, 1.9792], [20.0, 10.0, 1.5]])
    for problem, x in ((pid_oscillator(), X), (lqr_foptd(), [[2.0, 300.0, 0.012]])):
        clone = pickle.loads(pickle.dumps(problem))
        np.testing.assert_array_equal(clone.evaluate(x), problem.evaluate(x))
