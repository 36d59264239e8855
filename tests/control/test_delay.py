"""Tests of the scmpaper.control.delay package: CTA (4)-(5) against exact delay references.

References used: the closed-form transfer function of a chain of lags, e^{-s tau},
Lambert W roots checked by their residual, Newton roots of the quasi-polynomial
started from a grid (independent of the CTA), the D-subdivision curve checked by
its residual, python-control's Pade approximant, and the analytic solution of the
delayed loop on the first two delay intervals.
"""

from __future__ import annotations

from math import factorial

import control
import numpy as np
import pytest

from scmpaper.control import delay as d
from scmpaper.control.plants import foptd

SCALAR_CASES = [  # (a, b, tau): stable complex, unstable complex, unstable real, stable real
    (-1.0, -2.0, 1.0),
    (0.0, -1.0, 2.0),
    (1.0, -0.5, 1.0),
    (-1.0, 0.5, 1.0),
]
# error bound of the rightmost root at N = 40 for each scheme
BOUND_40 = {"upwind1": 0.05, "upwind2": 2e-3, "chebyshev": 1e-10}

K, T, TAU = 1.0, 1.0, 0.5
A18 = np.array([[-1.0 / T, 0.0], [1.0, 0.0]])
B18 = np.array([K / T, 0.0])


def _grid_guesses() -> np.ndarray:
    """Newton starting points over a box of the upper half plane (independent of any CTA)."""
    re, im = np.meshgrid(np.linspace(-4.0, 3.0, 15), np.linspace(0.0, 30.0, 31))
    return (re + 1j * im).ravel()


def _exact_pi_roots(kp: float, ki: float) -> np.ndarray:
    p, dp = d.pi_foptd_quasipolynomial(K, T, TAU, kp, ki)
    r = d.refine_roots(p, dp, _grid_guesses())
    return d.unique_roots(np.r_[r, np.conj(r)])  # the grid covers Im >= 0 only


def _cta_pi_eigs(kp: float, ki: float, N: int, scheme: str) -> np.ndarray:
    Abar, Bbar, _ = d.cta_input_delay_matrices(A18, B18, TAU, N, scheme=scheme)
    return np.linalg.eigvals(d.extended_feedback(Abar, Bbar, [[kp, ki]]))


# ----------------------------------------------------------------------------- CTA structure


@pytest.mark.parametrize("N", [1, 3, 7])
def test_upwind1_is_a_chain_of_lags(N):
    D, d0 = d.transport_matrices(0.7, N, "upwind1")
    s = np.array([0.3, 2.0 + 1.5j, -0.4 + 5j])
    # transfer from u to the last node u(t - tau): e_N^T (s I - D)^{-1} d0
    G = np.array([np.linalg.solve(si * np.eye(N) - D, d0)[-1] for si in s])
    np.testing.assert_allclose(G, (1 + s * 0.7 / N) ** (-N), rtol=1e-12)


@pytest.mark.parametrize("scheme", d.SCHEMES)
def test_transport_dc_gain_and_stability(scheme):
    for N in (1, 2, 5, 20):
        D, d0 = d.transport_matrices(0.5, N, scheme)
        np.testing.assert_allclose(np.linalg.solve(-D, d0), np.ones(N), atol=1e-10)
        assert np.linalg.eigvals(D).real.max() < 0


@pytest.mark.parametrize("scheme", ["upwind2", "chebyshev"])
def test_higher_order_transfer_matches_exp(scheme):
    tau, N = 0.5, 20
    D, d0 = d.transport_matrices(tau, N, scheme)
    w = np.array([0.1, 1.0, 3.0])
    G = np.array([np.linalg.solve(1j * wi * np.eye(N) - D, d0)[-1] for wi in w])
    err = np.abs(G - np.exp(-1j * w * tau))
    G1 = np.array([(1 + 1j * wi * tau / N) ** (-N) for wi in w])
    assert np.all(err < np.abs(G1 - np.exp(-1j * w * tau)))
    assert err.max() < (5e-3 if scheme == "upwind2" else 1e-10)


def test_cta_input_delay_layout_eq4():
    pl = foptd(K, T, TAU)
    N = 3
    sys = d.cta_input_delay(pl.A, pl.B, TAU, N, C=pl.C, E=pl.E)
    Z = np.asarray(sys.A)
    # x' uses u(t - tau_N), which eq. (4) stores right after x
    np.testing.assert_allclose(Z[:2, 2:], np.hstack([pl.B, np.zeros((2, N - 1))]))
    # the newest sample u(t - tau_1) is the last state and is driven by u
    np.testing.assert_allclose(np.asarray(sys.B)[:, 0], np.r_[0, 0, 0, 0, N / TAU])
    np.testing.assert_allclose(np.asarray(sys.B)[:, 1], np.r_[pl.E[:, 0], 0, 0, 0])
    # delay-free plant times (1 + s tau / N)^-N, checked at one frequency
    s = 0.7 + 1.3j
    G = control.evalfr(sys[0, 0], s)
    G0 = (pl.C @ np.linalg.solve(s * np.eye(2) - pl.A, pl.B))[0, 0]
    np.testing.assert_allclose(G, G0 * (1 + s * TAU / N) ** (-N), rtol=1e-12)
    np.testing.assert_allclose(d.cta_nodes(TAU, N), [TAU / 3, 2 * TAU / 3, TAU])
    assert d.cta_nodes(TAU, 4, "chebyshev")[-1] == pytest.approx(TAU)


def test_batches_and_empty():
    a = np.array([-1.0, 0.0, 2.0]).reshape(3, 1, 1)
    Z = d.cta_state_delay(a, -1.0, 1.0, 6, scheme="upwind2")
    for i in range(3):
        np.testing.assert_array_equal(Z[i], d.cta_state_delay(a[i, 0, 0], -1.0, 1.0, 6,
                                                              scheme="upwind2"))
    Abar, Bbar, _ = d.cta_input_delay_matrices(A18, B18, TAU, 5)
    assert d.extended_feedback(Abar, Bbar, np.zeros((0, 2))).shape == (0, 7, 7)
    gains = np.array([[1.0, 0.5], [2.0, 1.0]])
    Acl = d.extended_feedback(Abar, Bbar, gains)
    np.testing.assert_allclose(Acl[1], Abar - Bbar @ np.array([[2.0, 1.0, 0, 0, 0, 0, 0]]))


# ----------------------------------------------------------------------------- scalar DDE


@pytest.mark.parametrize(("a", "b", "tau"), SCALAR_CASES)
def test_lambert_roots_solve_characteristic_equation(a, b, tau):
    r = d.lambert_roots(a, b, tau, branches=range(-4, 5))
    np.testing.assert_allclose(np.abs(r - a - b * np.exp(-r * tau)), 0, atol=1e-10)
    assert np.all(np.diff(r.real) <= 1e-12)
    # the principal branch is the rightmost root: no root to its right on a Newton grid
    f = lambda s: s - a - b * np.exp(-s * tau)  # noqa: E731
    df = lambda s: 1 + b * tau * np.exp(-s * tau)  # noqa: E731
    grid = d.refine_roots(f, df, _grid_guesses())
    assert grid.real.max() == pytest.approx(r[0].real, abs=1e-10)


@pytest.mark.parametrize(("a", "b", "tau"), SCALAR_CASES)
@pytest.mark.parametrize("scheme", d.SCHEMES)
def test_cta_state_delay_converges_to_lambert(a, b, tau, scheme):
    exact = d.lambert_roots(a, b, tau)[:2]  # rightmost root (and its conjugate or next root)
    lead = exact[:1] if exact[0].imag == 0 else exact
    err = {N: d.match_roots(lead, np.linalg.eigvals(
        d.cta_state_delay(a, b, tau, N, scheme=scheme))).max() for N in (5, 10, 40)}
    assert err[40] < BOUND_40[scheme]
    if scheme == "chebyshev":
        # spectral: at rounding level from N of about 10 on, so only the first step must fall
        assert err[10] < err[5]
    else:
        assert err[40] < err[10] < err[5]


@pytest.mark.parametrize(("a", "b", "tau"), SCALAR_CASES)
def test_higher_order_beats_first_order(a, b, tau):
    lead = d.lambert_roots(a, b, tau)[0]
    e = {s: d.match_roots([lead], np.linalg.eigvals(d.cta_state_delay(a, b, tau, 40, scheme=s)))
         [0] for s in d.SCHEMES}
    assert e["chebyshev"] < e["upwind2"] < e["upwind1"]


def test_pade_state_delay_converges():
    a, b, tau = SCALAR_CASES[0]
    lead = d.lambert_roots(a, b, tau)[0]
    errs = [d.match_roots([lead], np.linalg.eigvals(d.pade_state_delay(a, b, tau, n)))[0]
            for n in (1, 3, 6)]
    assert errs[2] < errs[1] < errs[0] and errs[2] < 1e-5


# ----------------------------------------------------------------------------- Pade


@pytest.mark.parametrize("order", [1, 3, 6])
def test_pade_dc_gain_and_phase(order):
    tau = 0.5
    G = d.pade_delay(tau, order)
    assert control.dcgain(G) == pytest.approx(1.0, abs=1e-12)
    w = np.array([0.01, 0.1, 0.5])
    Gw = np.array([control.evalfr(G, 1j * wi) for wi in w])
    np.testing.assert_allclose(np.abs(Gw), 1.0, atol=1e-12)  # all-pass
    # the [n/n] approximant's phase error is about (n!)^2 / ((2n)! (2n+1)!) (w tau)^(2n+1)
    c = factorial(order) ** 2 / (factorial(2 * order) * factorial(2 * order + 1))
    err = np.abs(np.angle(Gw) + w * tau)
    assert np.all(err <= 1.5 * c * (w * tau) ** (2 * order + 1) + 1e-14)


def test_pade_input_delay_transfer():
    Abar, Bbar, _ = d.pade_input_delay_matrices(A18, B18, TAU, 4)
    s = 0.4 + 2.0j
    G = np.linalg.solve(s * np.eye(Abar.shape[0]) - Abar, Bbar)[0, 0]
    P = control.evalfr(d.pade_delay(TAU, 4), s)
    np.testing.assert_allclose(G, P * K / (T * s + 1), rtol=1e-10)


# ----------------------------------------------------------------------------- PI loop (17)-(18)


def test_quasipolynomial_sign_convention():
    kp, ki = 1.3, 0.7
    p, dp = d.pi_foptd_quasipolynomial(K, T, TAU, kp, ki)
    f, df = d.input_delay_charfn(A18, B18, [[kp, ki]], TAU)
    s = np.array([0.3 + 1j, -1.5 + 4j, 2.0])
    np.testing.assert_allclose(p(s), T * f(s), rtol=1e-12)
    np.testing.assert_allclose(dp(s), T * df(s), rtol=1e-10)
    h = 1e-6
    np.testing.assert_allclose(dp(s), (p(s + h) - p(s - h)) / (2 * h), rtol=1e-6)


@pytest.mark.parametrize(("kp", "ki"), [(0.8, 0.6), (2.0, 1.5)])
def test_cta_pi_roots_converge_to_exact(kp, ki):
    exact = _exact_pi_roots(kp, ki)
    p, _ = d.pi_foptd_quasipolynomial(K, T, TAU, kp, ki)
    assert np.abs(p(exact[:4])).max() < 1e-10
    seeded = d.pi_foptd_exact_roots(K, T, TAU, kp, ki)
    np.testing.assert_allclose(seeded[:4], exact[:4], atol=1e-9)
    lead = exact[:3]
    for scheme, bound in BOUND_40.items():
        err = {N: d.match_roots(lead, _cta_pi_eigs(kp, ki, N, scheme)).max()
               for N in (5, 10, 40)}
        assert err[40] < bound * 2, (scheme, err)
        assert err[10] < err[5]
        if scheme != "chebyshev":
            assert err[40] < err[10]


def test_d_curve_has_imaginary_root():
    w = np.array([0.3, 1.7, 3.5, 6.0])
    kp, ki = d.pi_foptd_d_curve(K, T, TAU, w)
    for wi, a, b in zip(w, kp, ki, strict=True):
        p, _ = d.pi_foptd_quasipolynomial(K, T, TAU, a, b)
        assert abs(p(1j * wi)) < 1e-12
    kpb, kib = d.pi_foptd_boundary(K, T, TAU)
    assert kpb[0] == pytest.approx(-1 / K) and kib[0] == 0 and np.all(kib >= -1e-12)


def _near_boundary_pairs() -> list[tuple[float, float]]:
    kp_arc, ki_arc = d.pi_foptd_d_curve(K, T, TAU, np.array([1.5, 3.0]))
    pairs = [(0.8, 0.6), (-1.1, 0.2), (1.0, -0.1), (4.5, 0.5), (2.0, 6.0)]
    for a, b in zip(kp_arc, ki_arc, strict=True):
        pairs += [(a, 0.95 * b), (a, 1.05 * b)]
    return pairs


@pytest.mark.parametrize(("kp", "ki"), _near_boundary_pairs())
def test_stability_verdicts_agree(kp, ki):
    exact = _exact_pi_roots(kp, ki)
    assert abs(exact[0].real) > 1e-3  # the pair is not on the boundary itself
    stable_exact = exact[0].real < 0
    stable_cta = _cta_pi_eigs(kp, ki, 30, "chebyshev").real.max() < 0
    assert stable_cta == stable_exact
    assert bool(d.pi_foptd_is_stable(K, T, TAU, kp, ki)) == stable_exact


# ----------------------------------------------------------------------------- exact response


def test_method_of_steps_matches_analytic():
    kp, ki = 0.8, 0.6
    t = np.linspace(0, 2 * TAU, 41)
    x = d.simulate_delayed_feedback(A18, B18, [0.0, -1.0], [kp, ki], TAU, t)
    # [0, tau]: no input yet, x1 = 0, x2 = -t, so u = ki t; [tau, 2 tau]: x1' = -x1 + ki (t - tau)
    s = np.clip(t - TAU, 0, None)
    x1 = ki * (s - 1 + np.exp(-s))
    np.testing.assert_allclose(x[:, 0], x1, atol=1e-9)
    np.testing.assert_allclose(x[t <= TAU, 1], -t[t <= TAU], atol=1e-9)


def test_cta_step_response_approaches_exact():
    kp, ki = 0.8, 0.6
    t = np.linspace(0, 8, 161)
    exact = d.simulate_delayed_feedback(A18, B18, [0.0, -1.0], [kp, ki], TAU, t)[:, 0]
    errs = []
    for N in (5, 20):
        Abar, Bbar, Ebar = d.cta_input_delay_matrices(A18, B18, TAU, N, scheme="upwind1",
                                                      E=[0.0, -1.0])
        Acl = d.extended_feedback(Abar, Bbar, [[kp, ki]])
        sys = control.ss(Acl, Ebar, np.eye(1, Acl.shape[0]), 0)
        errs.append(np.abs(control.step_response(sys, t).outputs - exact).max())
    assert errs[1] < errs[0] < 0.1


# ----------------------------------------------------------------------------- error curves


def test_root_error_curve_analytic():
    # eigenvalues -1 - 1/n and 5: the distance to the targets -1 and 5 is exactly 1/n
    ns = np.array([1, 2, 4, 8])
    err = d.root_error_curve(lambda n: np.diag([-1.0 - 1.0 / n, 5.0]), ns, [-1.0, 5.0])
    np.testing.assert_allclose(err, 1.0 / ns, rtol=1e-12)
    assert d.root_error_curve(lambda n: np.eye(2), [], [0.0]).shape == (0,)


@pytest.mark.parametrize(("a", "b", "tau"), SCALAR_CASES[:2])
def test_root_error_curve_rates_against_lambert(a, b, tau):
    lead = d.lambert_roots(a, b, tau)[:1]
    for scheme, power in (("upwind1", 1), ("upwind2", 2)):
        err = d.root_error_curve(lambda n, s=scheme: d.cta_state_delay(a, b, tau, n, scheme=s),
                                 [40, 80], lead)
        # error x N^power is constant in the asymptotic range
        assert err[0] * 40**power == pytest.approx(err[1] * 80**power, rel=0.1), scheme


def test_feedback_root_error_curve():
    # Abar = diag(-n, -2), Bbar = e1, Kx = [1, 0]: closed-loop eigenvalues -n - 1 and -2
    err = d.feedback_root_error_curve(
        lambda n: (np.diag([-float(n), -2.0]), np.array([[1.0], [0.0]]), None),
        [1, 2, 3], [[1.0, 0.0]], [-2.0, -4.0])
    np.testing.assert_allclose(err, [2.0, 1.0, 0.0], atol=1e-14)
    # Chebyshev CTA of the PI loop against Newton roots started from a grid
    kp, ki = 2.0, 1.5
    exact = _exact_pi_roots(kp, ki)[:3]
    err = d.feedback_root_error_curve(
        lambda n: d.cta_input_delay_matrices(A18, B18, TAU, n, scheme="chebyshev"),
        [5, 24], [[kp, ki]], exact)
    assert err[1] < 1e-8 < err[0]


def test_cta_spectral_abscissa_against_exact_roots():
    gains = np.array(_near_boundary_pairs())
    alpha = d.cta_spectral_abscissa(A18, B18, TAU, 30, gains, scheme="chebyshev")
    exact = np.array([_exact_pi_roots(kp, ki)[0].real for kp, ki in gains])
    assert alpha.shape == (gains.shape[0],)
    np.testing.assert_allclose(alpha, exact, atol=1e-8)
    np.testing.assert_array_equal(alpha < 0, d.pi_foptd_is_stable(K, T, TAU, *gains.T))
    one = d.cta_spectral_abscissa(A18, B18, TAU, 30, gains[:1], scheme="chebyshev")
    assert one.shape == (1,) and one[0] == pytest.approx(exact[0], abs=1e-8)
    assert d.cta_spectral_abscissa(A18, B18, TAU, 5, np.zeros((0, 2))).shape == (0,)
    with pytest.raises(ValueError, match="Kx"):
        d.cta_spectral_abscissa(A18, B18, TAU, 5, [1.0, 2.0])
    with pytest.raises(ValueError, match="one plant"):
        d.cta_spectral_abscissa(np.stack([A18, A18]), B18, TAU, 5, gains)


def test_package_reexports_submodules():
    from scmpaper.control.delay import cta, pade, pi_foptd, roots, simulate

    for mod in (cta, pade, pi_foptd, roots, simulate):
        for name in mod.__all__:
            assert getattr(d, name) is getattr(mod, name), name
    assert sorted(d.__all__) == sorted({n for m in (cta, pade, pi_foptd, roots, simulate)
                                        for n in m.__all__})


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"tau": -0.1}, "tau"),
    ({"tau": 0.0}, "tau"),
    ({"N": 0}, "N"),
    ({"N": 2.5}, "N"),
    ({"scheme": "upwind3"}, "scheme"),
    ({"B": np.ones(3)}, "B"),
    ({"A": np.ones((2, 3))}, "A"),
])
def test_bad_cta_input(kwargs, match):
    args = {"A": A18, "B": B18, "tau": TAU, "N": 5, "scheme": "upwind1"} | kwargs
    with pytest.raises(ValueError, match=match):
        d.cta_input_delay_matrices(args["A"], args["B"], args["tau"], args["N"],
                                   scheme=args["scheme"])


def test_bad_other_input():
    with pytest.raises(ValueError, match="tau"):
        d.cta_state_delay(-1.0, -2.0, -1.0, 5)
    with pytest.raises(ValueError, match="Ad"):
        d.cta_state_delay(np.eye(2), np.eye(3), 1.0, 5)
    with pytest.raises(ValueError, match="order"):
        d.pade_delay(0.5, 0)
    with pytest.raises(ValueError, match="tau"):
        d.lambert_roots(-1, -2, -1.0)
    with pytest.raises(ValueError, match="branches"):
        d.lambert_roots(-1, -2, 1.0, branches=[])
    with pytest.raises(ValueError, match="T"):
        d.pi_foptd_quasipolynomial(1.0, 0.0, 0.5, 1.0, 1.0)
    with pytest.raises(ValueError, match="Kx"):
        d.extended_feedback(np.eye(4), np.ones((4, 1)), np.ones((2, 2, 2)))
    assert d.lambert_roots(-1.0, -2.0, 0.0)[0] == -3.0


def test_delayed_input_step_matches_analytic():
    # held unit input from t = 0: x1 = K (1 - exp(-(t - tau) / T)) after the dead time
    t = np.linspace(0, 3, 61)
    x = d.simulate_delayed_input(A18, B18, [0.0, -1.0], lambda s: float(s >= 0), TAU, t,
                                 breaks=[0.0])
    s = np.clip(t - TAU, 0, None)
    np.testing.assert_allclose(x[:, 0], K * (1 - np.exp(-s / T)), atol=1e-10)
    x2 = K * (s - T * (1 - np.exp(-s / T))) - t  # integral of x1 - r
    np.testing.assert_allclose(x[:, 1], x2, atol=1e-10)
