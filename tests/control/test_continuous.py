"""Tests of scmpaper.control.continuous: exact step responses and step objectives.

References used: python-control's simulated step response, scipy's matrix
exponential, scipy.integrate.quad, scipy.optimize, closed-form answers for first
order systems, and the numbers printed under Fig. 8 of the paper.
"""

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize

from scmpaper.control import continuous
from scmpaper.control.continuous.tolerances import TERM_TOL
from scmpaper.control.controllers import pid_closed_loop
from scmpaper.control.plants import oscillator

FIG8 = np.array([[40.0, 2.8796, 1.9792]])
T_SS = 20.0


def expm_output(A, B, C, D, t):
    """Step response of one system from expm([[A, B], [0, 0]] t): independent of the modal form."""
    s = A.shape[0]
    M = np.zeros((s + 1, s + 1))
    M[:s, :s], M[:s, s] = A, B
    return np.array([D + C @ scipy.linalg.expm(M * ti)[:s, s] for ti in np.atleast_1d(t)])


def expm_grid_output(A, B, C, D, dt, m):
    """Step responses of a batch on t = k dt, k < m, by exact one-step recursion (reference)."""
    n, s = B.shape
    M = np.zeros((n, s + 1, s + 1))
    M[:, :s, :s], M[:, :s, s] = A, B
    F = scipy.linalg.expm(M * dt)
    Ad, Bd = F[:, :s, :s], F[:, :s, s]
    w = np.zeros((n, s))
    y = np.empty((n, m))
    for k in range(m):  # deliberately slow reference
        y[:, k] = np.einsum("ni,ni->n", C, w) + D
        w = np.einsum("nij,nj->ni", Ad, w) + Bd
    return y


def sampled_objectives(t, y, r=1.0):
    """t_p, M_p, e_IAE from samples (argmax and trapezoid rule)."""
    i = np.argmax(y, axis=1)
    tp = t[i]
    mp = np.maximum(0.0, (y.max(axis=1) - r) / r)
    iae = np.trapezoid(np.abs(r - y), t, axis=1)
    return tp, mp, iae


def trapezoid_error_bound(t, y, r=1.0):
    """Bound on |trapezoid - exact| for int |r - y| from the samples.

    Smooth parts: dt^2 / 12 int |e''|; each interval where e changes sign adds at
    most |e(a)| + |e(b)| times dt / 2 (the kink of |e|). A factor 2 covers the
    estimate of e'' by second differences.
    """
    dt = t[1] - t[0]
    e = r - y
    smooth = dt**2 / 12 * np.abs(np.diff(e, 2, axis=1)).sum(axis=1) / dt
    flips = np.signbit(e[:, 1:]) != np.signbit(e[:, :-1])
    kink = (flips * (np.abs(e[:, 1:]) + np.abs(e[:, :-1]))).sum(axis=1) * dt / 2
    return 2 * (smooth + kink) + 1e-9


def pid_loops(X):
    return pid_closed_loop(oscillator(), np.asarray(X, dtype=float))


def objectives(loops, t_final=T_SS, **kw):
    return continuous.step_objectives(loops.A, loops.B, loops.C, loops.D, t_final=t_final, **kw)


# ------------------------------------------------------------------- Fig. 8 design

def test_fig8_peak_time_and_overshoot_match_paper():
    tp, mp, _ = objectives(pid_loops(FIG8))[0]
    assert abs(tp - 0.1555) <= 5e-4  # Fig. 8: t_p = 0.1555
    assert mp == 0.0  # Fig. 8: M_p = 0.0 (the response peaks just below r = 1)


def test_fig8_iae_is_about_one_percent_below_paper():
    # Fig. 8 prints e_IAE = 0.2774. The exact integral (16) over [0, 20] s is 0.2740:
    # 1.2 % lower. A slow closed-loop pole near -0.07 leaves a long small error tail, so
    # the value depends on T_ss: the paper's number is (16) over about 20.7 s.
    loops = pid_loops(FIG8)
    iae = objectives(loops)[0, 2]
    assert 0.273 < iae < 0.275
    assert 0.005 < (0.2774 - iae) / 0.2774 < 0.02
    slow = np.linalg.eigvals(loops.A[0])
    assert np.min(np.abs(slow.real)) == pytest.approx(0.0705, abs=5e-4)
    horizon = scipy.optimize.brentq(lambda T: objectives(loops, t_final=T)[0, 2] - 0.2774,
                                    19.0, 22.0, xtol=1e-3)
    assert 20.5 < horizon < 20.8  # a 3 % longer horizon accounts for the 1.2 %


def test_fig8_against_scipy_quad_and_optimize():
    loop = pid_loops(FIG8)
    A, B, C, D = loop.A[0], loop.B[0], loop.C[0], loop.D[0]
    tp, mp, iae = objectives(loop)[0]

    def y(t):
        return expm_output(A, B, C, D, t)[0]

    # t_p: maximise y near the best point of a fine grid
    grid = np.linspace(0.0, T_SS, 4001)
    yg = expm_grid_output(loop.A, loop.B, loop.C, loop.D, grid[1], grid.size)[0]
    k = int(np.argmax(yg))
    res = scipy.optimize.minimize_scalar(lambda t: -y(t), bounds=(grid[k - 1], grid[k + 1]),
                                         method="bounded", options={"xatol": 1e-10})
    assert abs(tp - res.x) < 1e-6
    assert mp == max(0.0, -res.fun - 1.0)

    # e_IAE: quad of |1 - y| with the zero crossings of the error as breakpoints
    flips = np.flatnonzero(np.signbit(1 - yg[1:]) != np.signbit(1 - yg[:-1]))
    roots = [scipy.optimize.brentq(lambda t: 1 - y(t), grid[i], grid[i + 1], xtol=1e-14)
             for i in flips]
    edges = np.r_[0.0, roots, 0.5, 2.0, T_SS]
    edges = np.unique(edges)
    quad = sum(scipy.integrate.quad(lambda t: abs(1 - y(t)), a, b, epsabs=1e-13, limit=200)[0]
               for a, b in zip(edges[:-1], edges[1:], strict=True))
    assert abs(iae - quad) < 1e-8


# ------------------------------------------------------- random designs of the box (25)

def python_control_responses(loops, t, rows):
    """y of designs `rows` from control.step_response of ClosedLoop.system(i).

    The systems are stacked block-diagonally behind one common input, so one
    simulation serves a group of designs (python-control loops over time steps).
    """
    out = []
    for group in np.array_split(np.asarray(rows), max(1, len(rows) // 50)):
        big = control.append(*[loops.system(int(i)) for i in group])
        k = len(group)
        fan_out = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((k, 0)),
                             np.ones((k, 1)))
        resp = control.step_response(big * fan_out, t)
        out.append(resp.outputs[0::2, 0, :])  # outputs [y_0, u_0, y_1, u_1, ...]
    return np.vstack(out)


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_random_pid_designs_agree_with_python_control(backend):
    rng = np.random.default_rng(20130925)
    n = 200
    X = np.column_stack([rng.uniform(10, 50, n), rng.uniform(1, 30, n), rng.uniform(1, 2, n)])
    loops = pid_loops(X)
    F = objectives(loops, backend=backend)
    assert np.all(np.isfinite(F))
    dt = 2e-3
    t = np.linspace(0.0, T_SS, int(round(T_SS / dt)) + 1)
    Y = python_control_responses(loops, t, np.arange(n))
    tp_s, mp_s, iae_s = sampled_objectives(t, Y)
    ymax = 1.0 + F[:, 1]  # exact max y where it overshoots, checked against samples below
    # the exact maximum is at least every sample, and the samples come within the
    # curvature bound sup|y''| dt^2 / 8 of it
    curv = np.abs(np.diff(Y, 2, axis=1)).max(axis=1) / dt**2
    over = F[:, 1] > 0
    assert np.all(Y.max(axis=1)[over] <= ymax[over] + 1e-9)
    assert np.all(ymax[over] - Y.max(axis=1)[over] <= curv[over] * dt**2 / 8 + 1e-9)
    assert np.all(mp_s <= F[:, 1] + 1e-9)
    # t_p: within one grid step of the sampled argmax, unless two maxima nearly tie
    near = np.abs(F[:, 0] - tp_s) <= dt
    assert near.mean() > 0.95
    # python-control at the exact t_p gives the exact maximum (one exact ZOH step)
    for i in np.flatnonzero(over)[:25]:
        yp = control.step_response(loops.system(int(i)), np.array([0.0, F[i, 0]])).outputs[0, 0, 1]
        assert abs(yp - ymax[i]) < 1e-9
    # e_IAE: within the trapezoid rule's error on this grid
    assert np.all(np.abs(F[:, 2] - iae_s) <= trapezoid_error_bound(t, Y))


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_unstable_designs_get_inf(backend):
    X = np.array([[-5.0, 2.0, 1.5],   # kp < -1: a1 < 0
                  [20.0, -3.0, 1.5],  # ki < 0: a0 < 0
                  [20.0, 3.0, -1.0],  # kd < 0: a2 < 0
                  [10.0, 900.0, 0.1],  # Routh: a2 a1 < a0
                  [40.0, 2.8796, 1.9792]])
    loops = pid_loops(X)
    F = objectives(loops, backend=backend)
    unstable = np.linalg.eigvals(loops.A).real.max(axis=1) > 0
    assert unstable.tolist() == [True, True, True, True, False]
    assert np.all(np.isinf(F[unstable]))
    assert np.all(np.isfinite(F[~unstable]))


def against_expm(A, B, C, D, t_final, dt, backend):
    """The objectives of the loops, and their output on a dt grid by expm with its objectives."""
    F = objectives(continuous_batch(A, B, C, D), t_final=t_final, backend=backend)
    m = int(round(t_final / dt)) + 1
    t = dt * np.arange(m)
    Y = expm_grid_output(A, B, C, D, dt, m)
    return F, t, Y, sampled_objectives(t, Y)


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_generic_fourth_order_batch_vs_expm(backend):
    rng = np.random.default_rng(4)
    n, s = 60, 4
    A = rng.normal(size=(n, s, s)) * 2
    shift = np.linalg.eigvals(A).real.max(axis=1) + rng.uniform(0.3, 2.0, n)
    A -= shift[:, None, None] * np.eye(s)
    B, C = rng.normal(size=(n, s)), rng.normal(size=(n, s))
    D = 0.1 * rng.normal(size=n)
    dt = 5e-4
    F, t, Y, (tp_s, mp_s, iae_s) = against_expm(A, B, C, D, 8.0, dt, backend)
    # settle criterion: amplitude of the transient at t_final <= 0.5
    finite = np.all(np.isfinite(F), axis=1)
    assert finite.sum() > 40
    curv = np.abs(np.diff(Y, 2, axis=1)).max(axis=1) / dt**2
    ymax = Y.max(axis=1)
    exact_max = 1.0 + F[:, 1]
    over = finite & (F[:, 1] > 0)
    assert np.all(ymax[over] <= exact_max[over] + 1e-9)
    assert np.all(exact_max[over] - ymax[over] <= curv[over] * dt**2 / 8 + 1e-9)
    assert np.all(np.abs(F[finite, 0] - tp_s[finite]) <= dt)
    assert np.all(np.abs(F[finite, 2] - iae_s[finite])
                  <= trapezoid_error_bound(t, Y)[finite])


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_defective_matrices_use_exact_fallback(backend):
    # Jordan blocks (exactly defective) and a repeated real pole: the modal form breaks
    # down; the answer must still match expm-based sampling
    R = np.array([[-1.0, 3.0], [-3.0, -1.0]])
    A = np.zeros((3, 4, 4))
    A[0, :3, :3] = [[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]]  # 3x3 Jordan block
    A[0, 3, 3] = -2.0
    A[1] = np.block([[R, np.eye(2)], [np.zeros((2, 2)), R]])  # repeated complex pair
    A[2] = A[1] + 1e-9 * np.triu(np.ones((4, 4)), 1)  # nearly so
    B = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 100.0], [0.0, 0.0, 0.0, 100.0]])
    C = np.array([[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    D = np.zeros(3)
    _, V = np.linalg.eig(A)
    assert np.all(np.linalg.cond(V) > 1e6)  # the modal form is not to be trusted here
    dt = 1e-3
    F, t, Y, (tp_s, mp_s, iae_s) = against_expm(A, B, C, D, 15.0, dt, backend)
    assert np.all(np.isfinite(F))
    assert np.all(np.abs(F[:, 0] - tp_s) <= dt)
    assert np.all(np.abs(F[:, 1] - mp_s) <= 1e-5)
    assert np.all(np.abs(F[:, 2] - iae_s) <= trapezoid_error_bound(t, Y))


class continuous_batch:  # noqa: N801 - a tiny stand-in for ClosedLoop
    def __init__(self, A, B, C, D):
        self.A, self.B, self.C, self.D = A, B, C, D


# -------------------------------------------------------------------- analytic cases

def first_order(a, b, n=1):
    """y' = -a y + b u: A = -a, B = b, C = 1, D = 0, as a batch of n equal rows."""
    return continuous_batch(np.full((n, 1, 1), -a), np.full((n, 1), b), np.ones((n, 1)),
                            np.zeros(n))


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_creeping_response_peaks_at_t_final(backend):
    # y = 1 - exp(-0.1 t): largest at t_final, no overshoot, IAE = 10 (1 - e^-2);
    # transient at 20 s is e^-2 = 0.14 < 0.5: settled
    F = objectives(first_order(0.1, 0.1), backend=backend)[0]
    assert F[0] == T_SS
    assert F[1] == 0.0
    assert abs(F[2] - 10 * (1 - np.exp(-2.0))) < 1e-12


def test_not_settled_is_inf_and_reference_scales():
    # transient at 20 s is exp(-0.2) = 0.82 > 0.5 |r|: not settled
    assert np.all(np.isinf(objectives(first_order(0.01, 0.01))))
    # linearity: reference r scales the error integral, not t_p or M_p
    loops = pid_loops(np.array([[30.0, 10.0, 1.2], [45.0, 25.0, 1.1]]))
    F1 = objectives(loops)
    F2 = objectives(loops, reference=2.5)
    np.testing.assert_allclose(F2[:, :2], F1[:, :2], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(F2[:, 2], 2.5 * F1[:, 2], rtol=1e-9)


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_second_order_overshoot_closed_form(backend):
    # y'' + 2 z w y' + w^2 y = w^2 r: t_p = pi / w_d, M_p = exp(-z pi / sqrt(1 - z^2))
    w, z = 3.0, np.array([0.1, 0.3, 0.6])
    n = z.size
    A = np.zeros((n, 2, 2))
    A[:, 0, 1], A[:, 1, 0], A[:, 1, 1] = 1.0, -w * w, -2 * z * w
    B = np.column_stack([np.zeros(n), np.full(n, w * w)])
    C = np.column_stack([np.ones(n), np.zeros(n)])
    F = objectives(continuous_batch(A, B, C, np.zeros(n)), backend=backend)
    wd = w * np.sqrt(1 - z * z)
    np.testing.assert_allclose(F[:, 0], np.pi / wd, atol=1e-9)
    np.testing.assert_allclose(F[:, 1], np.exp(-z * np.pi / np.sqrt(1 - z * z)), atol=1e-10)


def test_a_peak_after_every_mode_has_died_is_read_off_the_grid_in_both_backends():
    # y = 1 - exp(-s t) (cos w t + (s / w) sin w t), s = 23.6, w = 2.7: the only peak,
    # exp(-s pi / w) = 1.2e-12 above y_ss at t = pi / w = 1.16 s, comes after the mode has
    # died (|c| |lambda| exp(-s t) < 1e-8 from t = 1.01 s). The tail rule: the tail opens
    # no peak bracket (y' there changes sign every half period at the size of rounding,
    # and each backend's rounding used to pick its own root: t_p 8.08 s against 5.77 s on
    # such a design), so max y is read off the grid. Every grid point before the peak has
    # y < 1 - 1e-10 and y(t_final) = 1 to rounding: t_p = t_final and the signed
    # overshoot y(t_final) - 1 is zero to rounding (the rule gives up the bump of
    # 1.2e-12: its error is at most the dead modes' bound, 2 TERM_TOL here); e_IAE =
    # int (1 - y) = 2 s / (s^2 + w^2) (the bump's area, 1.2e-12 / s, is below rounding).
    s, w = 23.6, 2.7
    A = np.array([[[0.0, 1.0], [-(s * s + w * w), -2 * s]]])
    B = np.array([[0.0, s * s + w * w]])
    loops = continuous_batch(A, B, np.array([[1.0, 0.0]]), np.zeros(1))
    true_overshoot = np.exp(-s * np.pi / w)
    F = {b: objectives(loops, overshoot="signed", backend=b)[0] for b in ("numpy", "compiled")}
    for f in F.values():
        assert f[0] == T_SS
        assert abs(f[1]) < 4e-15 and true_overshoot < 2 * TERM_TOL
        assert abs(f[2] - 2 * s / (s * s + w * w)) < 1e-12
    np.testing.assert_allclose(F["numpy"], F["compiled"], rtol=1e-9, atol=1e-15)


# ------------------------------------------------------------------- step_response

def test_step_response_matches_python_control():
    loops = pid_loops(np.array([[40.0, 2.8796, 1.9792], [12.0, 28.0, 1.05], [-5.0, 2.0, 1.5]]))
    t = np.linspace(0.0, 5.0, 501)
    Y = continuous.step_response(loops.A, loops.B, loops.C, loops.D, t)
    U = continuous.step_response(loops.A, loops.B, loops.Cu, loops.Du, t)
    for i in range(loops.n):
        ref = control.step_response(loops.system(i), t).outputs[:, 0, :]
        scale = max(1.0, np.abs(ref).max())
        np.testing.assert_allclose(Y[i], ref[0], atol=1e-9 * scale)
        np.testing.assert_allclose(U[i], ref[1], atol=1e-9 * scale)


def test_step_response_defective_and_singular():
    # a Jordan block and a pure integrator (singular A): both are exact
    A = np.array([[[-1.0, 1.0], [0.0, -1.0]], [[0.0, 1.0], [0.0, 0.0]]])
    B = np.array([[0.0, 1.0], [0.0, 1.0]])
    C = np.array([[1.0, 0.0], [1.0, 0.0]])
    t = np.linspace(0.0, 3.0, 7)
    Y = continuous.step_response(A, B, C, np.zeros(2), t)
    np.testing.assert_allclose(Y[0], 1 - np.exp(-t) * (1 + t), atol=1e-12)
    np.testing.assert_allclose(Y[1], t**2 / 2, atol=1e-12)


# ---------------------------------------------------------------- input checking

def test_empty_batch():
    A, B, C, D = np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
    assert continuous.step_objectives(A, B, C, D, t_final=1.0).shape == (0, 3)
    assert continuous.step_response(A, B, C, D, np.linspace(0, 1, 5)).shape == (0, 5)


@pytest.mark.parametrize("change, match", [
    (lambda a: {**a, "A": a["A"][0]}, "A must have shape"),
    (lambda a: {**a, "B": a["B"][:, :2]}, "B must have shape"),
    (lambda a: {**a, "C": a["C"][:1]}, "C must have shape"),
    (lambda a: {**a, "D": np.zeros((2, 1))}, "D must have shape"),
    (lambda a: {**a, "A": np.where(np.eye(3) > 0, np.nan, a["A"])}, "A must be finite"),
    (lambda a: {**a, "t_final": 0.0}, "t_final"),
    (lambda a: {**a, "t_final": np.inf}, "t_final"),
    (lambda a: {**a, "reference": 0.0}, "reference"),
])
def test_bad_input_raises(change, match):
    loops = pid_loops(np.array([[40.0, 2.8796, 1.9792], [20.0, 5.0, 1.5]]))
    args = dict(A=loops.A, B=loops.B, C=loops.C, D=loops.D, t_final=20.0, reference=1.0)
    args = change(args)
    with pytest.raises(ValueError, match=match):
        continuous.step_objectives(args["A"], args["B"], args["C"], args["D"],
                                   t_final=args["t_final"], reference=args["reference"])


def test_step_response_bad_times():
    loops = pid_loops(FIG8)
    with pytest.raises(ValueError, match="t must"):
        continuous.step_response(loops.A, loops.B, loops.C, loops.D, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="t must"):
        continuous.step_response(loops.A, loops.B, loops.C, loops.D, np.array([-1.0, 0.0]))


def test_negative_reference_by_linearity():
    """A step of -2 peaks where y is most negative: same t_p and M_p, twice the e_IAE."""
    from scmpaper.control import plants
    from scmpaper.control.controllers import pid_closed_loop

    loops = pid_closed_loop(plants.oscillator(), np.array([[40.0, 2.8796, 1.9792],
                                                           [20.0, 10.0, 1.5]]))
    unit = continuous.step_objectives(loops.A, loops.B, loops.C, loops.D, t_final=20.0)
    neg = continuous.step_objectives(loops.A, loops.B, loops.C, loops.D, t_final=20.0,
                                     reference=-2.0)
    np.testing.assert_allclose(neg[:, :2], unit[:, :2], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(neg[:, 2], 2 * unit[:, 2], rtol=1e-12)
    # and the peak really is the most negative value of the response to r = -2
    t = np.linspace(0.0, 20.0, 200_001)
    y = -2 * continuous.step_response(loops.A, loops.B, loops.C, loops.D, t)
    assert abs(t[np.argmin(y[1])] - neg[1, 0]) < 2e-4


def test_stable_poles_rule():
    lam = np.array([[-1.0, -2.0], [-1.0, 1e-12], [-1.0 + 5j, -1.0 - 5j], [np.nan, -1.0]])
    np.testing.assert_array_equal(continuous.stable_poles(lam), [True, False, True, False])
    assert continuous.stable_poles(np.zeros((0, 2))).shape == (0,)
