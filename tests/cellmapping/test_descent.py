"""Fliege-Svaiter directions (13)-(14): fast exact solver against cvxpy, KKT and closed forms."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from scmpaper.cellmapping.descent import DescentDirection, fliege_svaiter, min_norm_point


def random_jacobians(rng, n, k, q):
    """Random Jacobians with a share of the degenerate cases spelled out in the brief."""
    J = rng.normal(size=(n, k, q)) * rng.choice([1e-3, 1.0, 1e2], size=(n, 1, 1))
    m = n // 8
    J[:m, 1] = J[:m, 0]  # identical gradients
    J[m : 2 * m, 1] = 2.5 * J[m : 2 * m, 0]  # parallel, same sense
    J[2 * m : 3 * m, 1] = -0.7 * J[2 * m : 3 * m, 0]  # parallel, opposite: critical
    J[3 * m : 4 * m, k - 1] = 0.0  # a zero gradient: critical
    J[4 * m : 5 * m] = np.round(J[4 * m : 5 * m])  # integer entries: ties, rank deficiency
    if k >= 3:  # 0 in the relative interior of the hull of three gradients
        J[5 * m : 6 * m, 2] = -(0.3 * J[5 * m : 6 * m, 0] + 0.5 * J[5 * m : 6 * m, 1])
    return J


def kkt_residual(G, p, lam):
    """Optimality of p = lam @ G over the hull: p.(g_i - p) >= 0, with equality where lam_i > 0."""
    scale = np.max(np.linalg.norm(G, axis=2), axis=1)[:, None] ** 2 + 1e-300
    slack = (np.einsum("nkq,nq->nk", G, p) - np.sum(p * p, axis=1)[:, None]) / scale
    return slack, np.abs(lam * slack)


@pytest.mark.parametrize("k", [2, 3, 4])
@pytest.mark.parametrize("q", [1, 2, 3, 5])
def test_fast_agrees_with_cvxpy(k, q):
    rng = np.random.default_rng(10 * k + q)
    J = random_jacobians(rng, 256, k, q)
    fast = fliege_svaiter(J)
    ref = fliege_svaiter(J, backend="cvxpy")
    scale = np.max(np.linalg.norm(J, axis=2), axis=1)[:, None] + 1e-300
    # Clarabel stops at a duality gap of 1e-13 per chunk, i.e. |dv| < 5e-7 (strong convexity)
    np.testing.assert_allclose(fast / scale, ref / scale, rtol=0, atol=1e-6)


@pytest.mark.parametrize("k", [2, 3, 4, 5])
@pytest.mark.parametrize("q", [1, 2, 3, 5])
def test_kkt_of_fast_solution(k, q):
    rng = np.random.default_rng(100 * k + q)
    J = random_jacobians(rng, 2000, k, q)
    res = fliege_svaiter(J, full_output=True)
    p = -res.v
    lam = res.weights
    np.testing.assert_allclose(lam.sum(axis=1), 1.0, atol=1e-12)
    assert lam.min() >= 0
    np.testing.assert_allclose(np.einsum("nk,nkq->nq", lam, J), p, atol=1e-9 * np.abs(J).max())
    slack, complementarity = kkt_residual(J, p, lam)
    assert slack.min() >= -1e-10
    assert complementarity.max() <= 1e-10
    # optimal value of (14) equals the dual value -|v|^2 / 2
    scale = np.max(np.linalg.norm(J, axis=2), axis=1) ** 2 + 1e-300
    np.testing.assert_allclose(res.theta / scale, -0.5 * np.sum(p * p, 1) / scale, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    st.integers(1, 4).flatmap(
        lambda k: st.integers(1, 4).flatmap(
            lambda q: arrays(np.float64, (3, k, q), elements=st.integers(-3, 3).map(float))
        )
    )
)
def test_kkt_on_integer_jacobians(J):
    # small integer gradients: coincident, parallel and zero gradients galore
    p, lam = min_norm_point(J, return_weights=True)
    slack, complementarity = kkt_residual(J, p, lam)
    assert slack.min() >= -1e-12
    assert complementarity.max() <= 1e-12


def test_descent_property():
    J = random_jacobians(np.random.default_rng(5), 4000, 3, 3)
    v = fliege_svaiter(J)
    moving = np.any(v != 0, axis=1)
    assert moving.sum() > 1000
    Jv = np.einsum("nkq,nq->nk", J, v)
    # (J v)_i <= -|v|^2 < 0 for every objective
    assert np.all(Jv[moving] < 0)
    assert np.all(Jv[moving] <= -0.999999 * np.sum(v * v, axis=1)[moving, None])


def test_exact_zero_at_pareto_critical_points():
    rng = np.random.default_rng(6)
    a = rng.normal(size=(500, 3))
    b = rng.normal(size=(500, 3))
    w = rng.uniform(0.1, 1.0, size=(500, 3))
    # w0 g0 + w1 g1 + w2 g2 = 0 with positive weights: 0 lies in the hull
    g2 = -(w[:, :1] * a + w[:, 1:2] * b) / w[:, 2:]
    J = np.stack([a, b, g2], axis=1)
    res = fliege_svaiter(J, full_output=True)
    assert np.all(res.v == 0.0) and np.all(res.theta == 0.0)
    # the weights recover the positive combination up to scale
    np.testing.assert_allclose(res.weights, w / w.sum(axis=1, keepdims=True), atol=1e-8)
    J2 = np.array([[[1.0, 2.0], [-2.0, -4.0]], [[0.0, 0.0], [3.0, 1.0]]])
    assert np.all(fliege_svaiter(J2) == 0.0)


def test_closed_form_two_objectives():
    # k = 2: the minimum-norm point of the segment [g1, g2]
    rng = np.random.default_rng(7)
    g1, g2 = rng.normal(size=(2, 1000, 4))
    d = g2 - g1
    t = np.clip(-np.sum(g1 * d, axis=1) / np.sum(d * d, axis=1), 0.0, 1.0)[:, None]
    expected = -(g1 + t * d)
    np.testing.assert_allclose(fliege_svaiter(np.stack([g1, g2], 1)), expected, atol=1e-12)


def test_closed_form_one_parameter_and_textbook_case():
    # q = 1: the hull is the interval [min g, max g]
    g = np.array([[[1.0], [3.0]], [[-2.0], [-0.5]], [[-1.0], [2.0]]])
    assert fliege_svaiter(g)[:, 0].tolist() == [-1.0, 0.5, 0.0]
    # orthogonal unit gradients: v = -(1/2, 1/2), theta = -1/4
    res = fliege_svaiter(np.eye(2)[None], full_output=True)
    np.testing.assert_allclose(res.v, [[-0.5, -0.5]], atol=1e-15)
    np.testing.assert_allclose(res.theta, [-0.25], atol=1e-15)
    # one objective: steepest descent
    np.testing.assert_allclose(fliege_svaiter(np.array([[[3.0, -4.0]]])), [[-3.0, 4.0]])


def test_more_objectives_than_parameters():
    # 5 gradients in the plane, 0 outside the hull: the answer is the nearest hull point
    ang = np.linspace(0.2, 1.3, 5)
    G = np.column_stack([np.cos(ang), np.sin(ang)]) + np.array([1.0, 1.0])
    v = fliege_svaiter(G[None])
    ref = fliege_svaiter(G[None], backend="cvxpy")
    np.testing.assert_allclose(v, ref, atol=1e-6)


def test_non_finite_jacobians_flagged():
    J = np.ones((4, 3, 2))
    J[1, 0, 0] = np.nan
    J[2, 2, 1] = np.inf
    for backend in ("fast", "cvxpy"):
        res = fliege_svaiter(J, backend=backend, full_output=True)
        assert isinstance(res, DescentDirection)
        assert res.valid.tolist() == [True, False, False, True]
        assert np.all(np.isfinite(res.v)) and np.all(np.isfinite(res.theta))
        assert np.all(res.v[1:3] == 0.0)
        np.testing.assert_allclose(res.v[[0, 3]], -1.0, atol=1e-6)


def test_shapes_and_errors():
    assert fliege_svaiter(np.zeros((0, 3, 2))).shape == (0, 2)
    assert fliege_svaiter(np.zeros((0, 3, 2)), backend="cvxpy").shape == (0, 2)
    assert fliege_svaiter(np.eye(2)).shape == (1, 2)
    with pytest.raises(ValueError, match="backend"):
        fliege_svaiter(np.zeros((1, 2, 2)), backend="scipy")
    with pytest.raises(ValueError, match=r"J must have shape \(n, k, q\)"):
        fliege_svaiter(np.zeros(3))
    with pytest.raises(ValueError, match="J must have shape"):
        fliege_svaiter(np.zeros((2, 0, 3)))
    with pytest.raises(ValueError, match="k <= 10"):
        min_norm_point(np.zeros((1, 11, 2)))
    with pytest.raises(ValueError, match="critical_tol"):
        min_norm_point(np.zeros((1, 2, 2)), critical_tol=-1.0)
