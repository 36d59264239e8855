"""Tests of scmpaper.control.digital against scipy, python-control and plain simulation loops."""

from collections import deque

import control
import numpy as np
import pytest
import scipy.signal

from scmpaper.control import digital

RNG = np.random.default_rng(20130905)


# -- delay_samples ---------------------------------------------------------------------------

def test_delay_samples_paper_and_zero():
    assert digital.delay_samples(0.5, 0.05) == 10  # Sect. 4.1, 0.5 / 0.05 is not exact in binary
    assert digital.delay_samples(0.0, 0.1) == 0
    assert digital.delay_samples(0.3, 0.1) == 3


@pytest.mark.parametrize("tau", [-0.1, np.nan, np.inf])
def test_delay_samples_bad_tau(tau):
    with pytest.raises(ValueError, match="tau"):
        digital.delay_samples(tau, 0.05)


def test_delay_samples_not_whole():
    with pytest.raises(ValueError, match=r"tau.*dt"):
        digital.delay_samples(0.52, 0.05)


@pytest.mark.parametrize("dt", [0.0, -0.05, np.nan])
def test_delay_samples_bad_dt(dt):
    with pytest.raises(ValueError, match="dt"):
        digital.delay_samples(0.5, dt)


# -- zoh -------------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(4))
def test_zoh_matches_scipy_and_control(seed):
    rng = np.random.default_rng(seed)
    s, m, dt = 3, 2, 0.07
    A = rng.normal(size=(s, s))
    A[0] = 0.0  # singular A: the block exponential needs no inverse
    B = rng.normal(size=(s, m))
    Phi, Gam = digital.zoh(A, B, dt)
    Ad, Bd, *_ = scipy.signal.cont2discrete((A, B, np.eye(s), np.zeros((s, m))), dt,
                                            method="zoh")
    np.testing.assert_allclose(Phi, Ad, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(Gam, Bd, rtol=1e-12, atol=1e-14)
    sysd = control.c2d(control.ss(A, B, np.eye(s), 0), dt, method="zoh")
    np.testing.assert_allclose(Phi, sysd.A, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(Gam, sysd.B, rtol=1e-12, atol=1e-14)


def test_zoh_paper_plant_analytic():
    # x1' = -x1 + u, x2' = x1: Phi and Gamma in closed form
    dt = 0.05
    Phi, Gam = digital.zoh(np.array([[-1.0, 0.0], [1.0, 0.0]]), np.array([1.0, 0.0]), dt)
    e = np.exp(-dt)
    np.testing.assert_allclose(Phi, [[e, 0.0], [1 - e, 1.0]], rtol=1e-14)
    np.testing.assert_allclose(Gam, [[1 - e], [dt - (1 - e)]], rtol=1e-12)


def test_zoh_bad_input():
    with pytest.raises(ValueError, match="A"):
        digital.zoh(np.ones((2, 3)), np.ones((2, 1)), 0.1)
    with pytest.raises(ValueError, match="B"):
        digital.zoh(np.eye(2), np.ones((3, 1)), 0.1)
    with pytest.raises(ValueError, match="dt"):
        digital.zoh(np.eye(2), np.ones((2, 1)), 0.0)
    with pytest.raises(ValueError, match="A"):
        digital.zoh(np.array([[np.nan, 0], [0, 1]]), np.ones((2, 1)), 0.1)


# -- input_delay_extension -------------------------------------------------------------------

def _buffer_simulation(Phi, Gam, E, N, u, r):
    """x(k+1) = Phi x(k) + Gam u(k-N) + E r(k) with an explicit FIFO of past inputs."""
    x = np.zeros(Phi.shape[0])
    buf = deque([0.0] * N)
    xs = [x]
    for k in range(len(u)):
        buf.append(u[k])
        ud = buf.popleft()  # u(k - N); for N = 0 it is u(k)
        x = Phi @ x + Gam[:, 0] * ud + E[:, 0] * r[k]
        xs.append(x)
    return np.array(xs)


@pytest.mark.parametrize("N", [0, 1, 3, 10])
def test_input_delay_extension_matches_buffer(N):
    s = 2
    Phi = RNG.normal(size=(s, s)) * 0.5
    Gam = RNG.normal(size=(s, 1))
    E = RNG.normal(size=(s, 1))
    Az, Bz, Ez = digital.input_delay_extension(Phi, Gam, E, N)
    assert Az.shape == (s + N, s + N) and Bz.shape == (s + N, 1) and Ez.shape == (s + N, 1)
    u, r = RNG.normal(size=40), RNG.normal(size=40)
    xs = _buffer_simulation(Phi, Gam, E, N, u, r)
    z = np.zeros(s + N)
    for k in range(40):
        np.testing.assert_allclose(z[:s], xs[k], atol=1e-12)
        if N:  # the register holds [u(k-N), ..., u(k-1)]
            past = [u[k - N + i] if k - N + i >= 0 else 0.0 for i in range(N)]
            np.testing.assert_allclose(z[s:], past, atol=0)
        z = Az @ z + Bz[:, 0] * u[k] + Ez[:, 0] * r[k]


def test_input_delay_extension_matches_control_delay():
    # the plant in series with z^-N from python-control, driven by the same input
    dt, N = 0.05, 10
    Phi, Gam = digital.zoh(np.array([[-1.0, 0.0], [1.0, 0.0]]), np.array([[1.0], [0.0]]), dt)
    Az, Bz, Ez = digital.input_delay_extension(Phi, Gam, None, N)
    assert not Ez.any()
    plant = control.ss(Phi, Gam, np.eye(2), 0, dt)
    delay = control.tf([1.0], [1.0] + [0.0] * N, dt)
    delayed = control.series(control.ss(delay), plant)
    u = RNG.normal(size=60)
    ref = control.forced_response(delayed, T=dt * np.arange(60), U=u).outputs
    Cz = np.zeros((2, 2 + N))
    Cz[:, :2] = np.eye(2)
    ext = control.forced_response(control.ss(Az, Bz, Cz, 0, dt), T=dt * np.arange(60), U=u)
    np.testing.assert_allclose(ext.outputs, ref, atol=1e-12)


def test_input_delay_extension_bad_input():
    with pytest.raises(ValueError, match="n_delay"):
        digital.input_delay_extension(np.eye(2), np.ones((2, 1)), None, -1)
    with pytest.raises(ValueError, match="n_delay"):
        digital.input_delay_extension(np.eye(2), np.ones((2, 1)), None, 1.5)
    with pytest.raises(ValueError, match="Gamma"):
        digital.input_delay_extension(np.eye(2), np.ones((3, 1)), None, 2)
    with pytest.raises(ValueError, match="E"):
        digital.input_delay_extension(np.eye(2), np.ones((2, 1)), np.ones((3, 1)), 2)


# -- step_response ---------------------------------------------------------------------------

def _random_loops(n, S, rng, radius=0.95):
    A = rng.normal(size=(n, S, S))
    rho = np.abs(np.linalg.eigvals(A)).max(axis=1)
    A *= (radius * rng.uniform(0.3, 1.0, size=n) / rho)[:, None, None]
    return A, rng.normal(size=(n, S)), rng.normal(size=(n, S))


def _loop_response(A, B, C, n_steps, r=1.0):
    w = np.zeros(A.shape[0])
    y = [C @ w]
    for _ in range(n_steps):
        w = A @ w + B * r
        y.append(C @ w)
    return np.array(y)


@pytest.mark.parametrize("n_steps", [0, 1, 2, 7, 64, 100, 129])
def test_step_response_matches_loop(n_steps):
    A, B, C = _random_loops(5, 4, RNG)
    y = digital.step_response(A, B, C, n_steps)
    assert y.shape == (5, n_steps + 1)
    for i in range(5):
        np.testing.assert_allclose(y[i], _loop_response(A[i], B[i], C[i], n_steps),
                                   rtol=1e-10, atol=1e-12)


def test_step_response_jordan_block_matches_control():
    # the delayed-LQR shape: a shift register (defective eigenvalue 0) fed back at its end
    S, n_steps = 8, 50
    A = np.eye(S, k=1)[None].repeat(3, axis=0)
    A[:, -1] = RNG.normal(size=(3, S)) * 0.2
    B = np.zeros((3, S))
    B[:, -1] = 1.0
    C = RNG.normal(size=(3, S))
    y = digital.step_response(A, B, C, n_steps)
    for i in range(3):
        sys = control.ss(A[i], B[i][:, None], C[i][None], 0, 1.0)
        ref = control.step_response(sys, T=np.arange(n_steps + 1)).outputs
        np.testing.assert_allclose(y[i], ref, rtol=1e-10, atol=1e-12)


def test_step_response_empty_and_bad_shapes():
    assert digital.step_response(np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros((0, 3)),
                                 10).shape == (0, 11)
    with pytest.raises(ValueError, match="A"):
        digital.step_response(np.zeros((2, 3, 4)), np.zeros((2, 3)), np.zeros((2, 3)), 5)
    with pytest.raises(ValueError, match="B"):
        digital.step_response(np.zeros((2, 3, 3)), np.zeros((3, 3)), np.zeros((2, 3)), 5)
    with pytest.raises(ValueError, match="C"):
        digital.step_response(np.zeros((2, 3, 3)), np.zeros((2, 3)), np.zeros((2, 2)), 5)
    with pytest.raises(ValueError, match="n_steps"):
        digital.step_response(np.zeros((2, 3, 3)), np.zeros((2, 3)), np.zeros((2, 3)), -1)


# -- step_objectives -------------------------------------------------------------------------

def _brute_objectives(A, B, C, dt, n_steps, r=1.0, settle_tol=0.02):
    """The documented definitions, sample by sample."""
    if np.abs(np.linalg.eigvals(A)).max() >= 1 - 1e-9:
        return [np.inf] * 3
    y = _loop_response(A, B, C, n_steps, r)
    e = np.abs(r - y)
    tail = int(np.ceil(0.1 * n_steps))
    if e[-tail:].max() > settle_tol * abs(r):
        return [np.inf] * 3
    out = y / r
    k = next(i for i in range(n_steps + 1) if out[i] >= out.max() - 1e-9)  # ties: first
    iae = sum(0.5 * (e[i] + e[i + 1]) * dt for i in range(n_steps))
    return [k * dt, max(0.0, out.max() - 1.0), iae]


def _unit_dc(A, B, C):
    """Scale B so that each loop's static gain C (I - A)^-1 B is 1 (it settles at r)."""
    g = np.einsum("ns,ns->n", C, np.linalg.solve(np.eye(A.shape[1]) - A, B[..., None])[..., 0])
    return B / g[:, None]


@pytest.mark.parametrize("r", [1.0, 2.5, -0.7])
def test_step_objectives_match_brute_force(r):
    A, B, C = _random_loops(30, 4, RNG, radius=0.8)
    B = _unit_dc(A, B, C)
    dt, n_steps = 0.05, 100
    F = digital.step_objectives(A, B, C, dt=dt, n_steps=n_steps, reference=r)
    ref = np.array([_brute_objectives(A[i], B[i], C[i], dt, n_steps, r) for i in range(30)])
    assert np.isfinite(F).all()
    np.testing.assert_array_equal(F[:, 0], ref[:, 0])
    np.testing.assert_allclose(F[:, 1:], ref[:, 1:], rtol=1e-9, atol=1e-13)


def test_step_objectives_first_order_analytic():
    # y(k) = 1 - a^k: no overshoot, peak at the last sample, trapezoid sum in closed form
    a, dt, N = 0.85, 0.1, 100  # a^99 - a^100 > PEAK_TOL: the last sample is the peak
    F = digital.step_objectives(np.array([[[a]]]), np.array([[1 - a]]), np.array([[1.0]]),
                                dt=dt, n_steps=N)
    iae = dt * ((1 - a ** (N + 1)) / (1 - a) - 0.5 * (1 + a**N))
    np.testing.assert_allclose(F[0], [N * dt, 0.0, iae], rtol=1e-12)


def test_step_objectives_unstable_and_unsettled_are_inf():
    dt = 0.05
    A = np.array([[[1.2]], [[1.0]], [[0.999]], [[0.5]], [[-1.0]], [[3.0]]])
    B = np.array([[1.0], [1.0], [0.001], [0.25], [1.0], [1.0]])  # row 3 settles at 0.5
    C = np.ones((6, 1))
    with np.errstate(over="raise", invalid="raise"):  # handled, not warned about
        F = digital.step_objectives(A, B, C, dt=dt, n_steps=2000)
    assert np.isposinf(F).all()  # unstable, marginal, too slow, wrong level, unstable...
    assert not np.isnan(F).any()


def test_step_objectives_jordan_block_stable():
    # nilpotent A (defective eigenvalue 0): stable; the certificate must not reject it
    S = 10
    A = np.eye(S, k=1)[None]
    B = np.zeros((1, S))
    B[0, -1] = 1.0
    C = np.zeros((1, S))
    C[0, 0] = 1.0  # y(k) = 1 for k >= S: a pure delay of S samples
    F = digital.step_objectives(A, B, C, dt=0.1, n_steps=50)
    np.testing.assert_allclose(F[0], [1.0, 0.0, 0.1 * (S - 0.5)], rtol=1e-12)


def test_step_objectives_empty_and_bad_input():
    F = digital.step_objectives(np.zeros((0, 2, 2)), np.zeros((0, 2)), np.zeros((0, 2)),
                                dt=0.1, n_steps=10)
    assert F.shape == (0, 3)
    args = (np.zeros((1, 2, 2)), np.ones((1, 2)), np.ones((1, 2)))
    for kw, name in [({"dt": 0.0, "n_steps": 10}, "dt"), ({"dt": 0.1, "n_steps": 0}, "n_steps"),
                     ({"dt": 0.1, "n_steps": 10, "reference": 0.0}, "reference"),
                     ({"dt": 0.1, "n_steps": 10, "settle_fraction": 2.0}, "settle_fraction")]:
        with pytest.raises(ValueError, match=name):
            digital.step_objectives(*args, **kw)
    with pytest.raises(ValueError, match="A"):
        digital.step_objectives(np.full((1, 2, 2), np.nan), np.ones((1, 2)), np.ones((1, 2)),
                                dt=0.1, n_steps=10)


def test_stable_poles_rule():
    from scmpaper.control import digital

    lam = np.array([[0.5, 0.0], [0.999, -1.0], [0.3 + 0.9j, 0.3 - 0.9j]])
    np.testing.assert_array_equal(digital.stable_poles(lam), [True, False, True])
    assert digital.stable_poles(np.zeros((0, 2))).shape == (0,)
