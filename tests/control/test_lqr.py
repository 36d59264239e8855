"""Tests of the batched DARE / discrete LQR against scipy and python-control."""

import control
import numpy as np
import pytest
import scipy.linalg

from scmpaper.control import digital, lqr

RNG = np.random.default_rng(21)


def _scipy_gain(A, B, Q, R):
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    return P, np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)


def _random_problem(rng, S, m):
    """A stabilisable system (controllable almost surely) with unstable modes, Q PSD, R SPD."""
    A = rng.normal(size=(S, S)) * 1.2 / np.sqrt(S)
    B = rng.normal(size=(S, m))
    M = rng.normal(size=(S, S))
    Q = M @ M.T + 0.1 * np.eye(S)
    N = rng.normal(size=(m, m))
    R = N @ N.T + 0.5 * np.eye(m)
    return A, B, Q, R


def _relerr(X, Y):
    return np.abs(X - Y).max() / np.abs(Y).max()


@pytest.mark.parametrize("S, m", [(1, 1), (3, 1), (4, 2), (6, 3)])
def test_batched_systems_match_scipy_and_control(S, m):
    n = 12
    probs = [_random_problem(RNG, S, m) for _ in range(n)]
    A, B, Q, R = (np.array([p[i] for p in probs]) for i in range(4))
    assert (np.abs(np.linalg.eigvals(A)).max(axis=1) > 1).any()  # open loop unstable somewhere
    P = lqr.solve_dare(A, B, Q, R)
    K = lqr.dlqr(A, B, Q, R)
    assert P.shape == (n, S, S) and K.shape == (n, m, S)
    for i in range(n):
        Pref, Kref = _scipy_gain(A[i], B[i], Q[i], R[i])
        assert _relerr(P[i], Pref) < 1e-9
        assert _relerr(K[i], Kref) < 1e-9
        Kc, Pc, _ = control.dlqr(A[i], B[i], Q[i], R[i])
        assert _relerr(K[i], Kc) < 1e-9


def test_shared_system_batched_weights():
    A, B, _, _ = _random_problem(RNG, 4, 1)
    n = 10
    M = RNG.normal(size=(n, 4, 2))
    Q = M @ np.swapaxes(M, 1, 2)  # rank 2: PSD, singular
    R = RNG.uniform(0.1, 2.0, size=(n, 1, 1))
    K = lqr.dlqr(A, B, Q, R)
    for i in range(n):
        assert _relerr(K[i], _scipy_gain(A, B, Q[i], R[i])[1]) < 1e-9


def _paper_extended():
    """The Sect. 4.1 extended system, built here from scipy's ZOH (independent of the package)."""
    import scipy.signal

    A = np.array([[-1.0, 0.0], [1.0, 0.0]])
    B = np.array([[1.0], [0.0]])
    Phi, Gam, *_ = scipy.signal.cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), 0.05)
    N, S = 10, 12
    Az = np.zeros((S, S))
    Az[:2, :2], Az[:2, 2] = Phi, Gam[:, 0]
    Az[2:-1, 3:] = np.eye(N - 1)
    Bz = np.zeros((S, 1))
    Bz[-1, 0] = 1.0
    return Phi, Gam, Az, Bz


def _box_weights(n, rng):
    X = np.column_stack([rng.uniform(1, 3, n), rng.uniform(200, 500, n),
                         rng.uniform(0.011, 0.0134, n)])
    Q = np.zeros((n, 12, 12))
    Q[:, 0, 0], Q[:, 1, 1] = X[:, 0], X[:, 1]
    return Q, X[:, 2:, None]


@pytest.mark.parametrize("method", ["sda", "auto"])
def test_paper_extended_system_matches_scipy(method):
    _, _, Az, Bz = _paper_extended()
    assert np.linalg.matrix_rank(Az) < 12  # singular: the shift register
    Q, R = _box_weights(20, RNG)
    K = lqr.dlqr(Az, Bz, Q, R, method=method)
    P = lqr.solve_dare(Az, Bz, Q, R)
    for i in range(20):
        Pref, Kref = _scipy_gain(Az, Bz, Q[i], R[i])
        assert _relerr(P[i], Pref) < 1e-9
        assert _relerr(K[i], Kref) < 1e-9
    for i in range(0, 20, 5):
        Kc, _, _ = control.dlqr(Az, Bz, Q[i], R[i])
        assert _relerr(K[i], Kc) < 1e-9


def test_predictor_structure_of_the_delayed_gain():
    # analytic: K = K0 [Phi^N, Phi^(N-1) Gamma, ..., Gamma] with K0 the delay-free gain
    Phi, Gam, Az, Bz = _paper_extended()
    Q, R = _box_weights(5, RNG)
    K = lqr.dlqr(Az, Bz, Q, R, method="sda")[:, 0]
    for i in range(5):
        _, K0 = _scipy_gain(Phi, Gam, Q[i, :2, :2], R[i])
        blocks = [np.linalg.matrix_power(Phi, 10)]
        blocks += [np.linalg.matrix_power(Phi, 9 - j) @ Gam for j in range(10)]
        np.testing.assert_allclose(K[i], (K0 @ np.hstack(blocks))[0], rtol=1e-9)


def test_input_delay_slots_detection():
    Phi, Gam, _, _ = _paper_extended()
    for N in (1, 3, 10):
        Az, Bz, _ = digital.input_delay_extension(Phi, Gam, None, N)
        Q = np.zeros((1, 2 + N, 2 + N))
        Q[0, 0, 0] = 1.0
        assert lqr.input_delay_slots(Az, Bz, Q) == N
        Q[0, -1, -1] = 1.0  # a weight on a past control: no deflation
        assert lqr.input_delay_slots(Az, Bz, Q) == 0
        K = lqr.dlqr(Az, Bz, Q, np.array([[[0.5]]]))  # auto falls back to the full DARE
        assert _relerr(K[0], _scipy_gain(Az, Bz, Q[0], np.array([[0.5]]))[1]) < 1e-9
    A, B, Q, _ = _random_problem(RNG, 5, 1)
    assert lqr.input_delay_slots(A, B, Q) == 0


def test_half_factor_of_the_cost_leaves_the_gain():
    # (21) has 1/2 on both terms: scaling Q and R together does not move K
    _, _, Az, Bz = _paper_extended()
    Q, R = _box_weights(3, RNG)
    np.testing.assert_allclose(lqr.dlqr(Az, Bz, Q / 2, R / 2), lqr.dlqr(Az, Bz, Q, R),
                               rtol=1e-10)


def test_not_stabilisable_raises_or_marks():
    A = np.diag([2.0, 0.5])  # the unstable mode 2 is not reachable from B
    B = np.array([[0.0], [1.0]])
    Q = np.array([np.eye(2), np.eye(2)])
    R = np.ones((2, 1, 1))
    A2 = np.array([A, np.diag([0.5, 2.0])])  # row 1 is stabilisable
    with pytest.raises(np.linalg.LinAlgError, match="rows"):
        lqr.solve_dare(A2, B, Q, R)
    P = lqr.solve_dare(A2, B, Q, R, on_fail="nan")
    assert np.isnan(P[0]).all()
    assert _relerr(P[1], scipy.linalg.solve_discrete_are(A2[1], B, Q[1], R[1])) < 1e-9
    assert np.isnan(lqr.dlqr(A2, B, Q, R, on_fail="nan")[0]).all()


def test_empty_batch():
    A, B = np.eye(3), np.ones((3, 1))
    assert lqr.dlqr(A, B, np.zeros((0, 3, 3)), np.zeros((0, 1, 1))).shape == (0, 1, 3)
    assert lqr.solve_dare(A, B, np.zeros((0, 3, 3)), np.zeros((0, 1, 1))).shape == (0, 3, 3)


def test_bad_input():
    A, B = 0.5 * np.eye(3), np.ones((3, 1))
    Q, R = np.eye(3)[None], np.ones((1, 1, 1))
    cases = [
        ((np.ones((3, 2)), B, Q, R), "A"),
        ((A, np.ones((2, 1)), Q, R), "B"),
        ((A, B, np.eye(2)[None], R), "Q"),
        ((A, B, Q, np.ones((1, 2, 2))), "R"),
        ((A, B, np.triu(np.ones((3, 3)))[None], R), "Q must be symmetric"),
        ((A, B, -np.eye(3)[None], R), "Q must be symmetric positive semidefinite"),
        ((A, B, Q, np.zeros((1, 1, 1))), "R must be symmetric positive definite"),
        ((A, B, Q, -np.ones((1, 1, 1))), "R"),
        ((A, B, np.full((1, 3, 3), np.nan), R), "Q must be finite"),
        ((np.full((3, 3), np.inf), B, Q, R), "A must be finite"),
        ((A, B, np.repeat(Q, 2, axis=0), np.ones((3, 1, 1))), "batch size"),
    ]
    for args, msg in cases:
        with pytest.raises(ValueError, match=msg):
            lqr.dlqr(*args)
    with pytest.raises(ValueError, match="on_fail"):
        lqr.solve_dare(A, B, Q, R, on_fail="ignore")
    with pytest.raises(ValueError, match="method"):
        lqr.dlqr(A, B, Q, R, method="schur")
