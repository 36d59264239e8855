"""The objective registry against python-control and scipy.

Time-domain objectives are checked against ``control.step_info`` on a very fine time
grid (rise, settling, peak, overshoot) and against ``scipy.integrate.quad`` of the
closed-form error (ISE, ITAE); margins against ``control.stability_margins``; the
sensitivity peak against ``max |1 / (1 + L)|`` on a dense grid. Both builders are used:
the continuous PID problem (also with an input delay) and the digital LQR problem.
"""

import warnings

import control
import numpy as np
import pytest
from scipy.integrate import quad

from scmpaper.control import objectives as O
from scmpaper.paper import lqr_foptd, pid_oscillator
from scmpaper.problems import pid_problem

ALL = tuple(O.REGISTRY)
MOTOR = control.tf([0.01], [0.005, 0.06, 0.1001])
N = 100.0
s = control.tf("s")
DESIGNS = np.array([[100.0, 200.0, 10.0], [5.0, 30.0, 0.2]])


@pytest.fixture(scope="module")
def motor():
    return pid_problem(MOTOR, [[1, 200], [1, 300], [0.1, 20]], (4, 4, 4), controller="pidf",
                       objectives=ALL, t_final=5.0, filter_N=N)


def _loop(x):
    return (x[0] + x[1] / s + x[2] * s / (1 + s / N)) * MOTOR


def test_time_objectives_match_step_info_and_quad(motor):
    F = motor.evaluate(DESIGNS)
    col = {n: F[:, j] for j, n in enumerate(ALL)}
    h = motor.t_final / (motor.n_samples - 1)
    loops = motor.closed_loop(DESIGNS)
    for i in range(1):  # one design: python-control on 1e5 samples is slow
        sys = loops.system(i)
        fine = np.linspace(0.0, motor.t_final, 100_001)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            info = control.step_info(sys[0, 0], T=fine)
        # step_info snaps to its own samples (1e-5 s apart here); ours interpolate
        # linearly between samples h apart: an O(h^2) error, well below h / 20
        assert col["t_r"][i] == pytest.approx(info["RiseTime"], abs=h / 20)
        assert col["t_s"][i] == pytest.approx(info["SettlingTime"], abs=h / 20)
        assert col["t_p"][i] == pytest.approx(info["PeakTime"], abs=2e-5)
        assert col["M_p"][i] == pytest.approx(info["Overshoot"] / 100, abs=1e-9)
        u = control.step_response(sys[1, 0], fine).outputs
        assert col["u_max"][i] == pytest.approx(np.abs(u).max(), rel=1e-4)
        # ISE and ITAE from python-control's response on the fine grid (h_fine = 5e-5 s)
        e = 1.0 - control.step_response(sys[0, 0], fine).outputs
        ise = np.trapezoid(e ** 2, fine)
        itae = np.trapezoid(fine * np.abs(e), fine)
        # Simpson (ISE) and trapezoid (ITAE) on the coarser grid h: O(h^2) at worst
        assert col["ISE"][i] == pytest.approx(ise, rel=2e-4, abs=h * h)
        assert col["ITAE"][i] == pytest.approx(itae, rel=2e-4, abs=h * h)


def test_ise_itae_against_quad_of_closed_form():
    p = pid_problem(control.tf([1.0], [1.0, 0.0]), [[0.5, 5.0], [0.5, 5.0]], (2, 2),
                    controller="pi", objectives=("ISE", "ITAE"), t_final=10.0)
    x = np.array([[2.0, 0.0]])  # P = 1/s, C = 2: y = 1 - exp(-2 t)
    # ki = 0 keeps an uncontrollable integrator state at 0 (a pole at 0): unstable -> inf
    assert np.all(np.isinf(p.evaluate(x)))
    # P = 1/s, C = 3 + 2/s: E(s) = s / ((s + 1)(s + 2)), so e(t) = 2 e^{-2t} - e^{-t}
    x = np.array([[3.0, 2.0]])
    F = p.evaluate(x)[0]
    def e(t):
        return 2 * np.exp(-2 * t) - np.exp(-t)
    ref_ise = quad(lambda t: e(t) ** 2, 0, 10)[0]
    ref_itae = quad(lambda t: t * abs(e(t)), 0, 10)[0]
    h = p.t_final / (p.n_samples - 1)
    assert F[0] == pytest.approx(ref_ise, rel=1e-8)  # Simpson: O(h^4)
    assert F[1] == pytest.approx(ref_itae, abs=h * h)  # trapezoid: O(h^2)


def test_margins_match_stability_margins(motor):
    F = motor.evaluate(DESIGNS)
    for i, x in enumerate(DESIGNS):
        gm, pm, *_ = control.stability_margins(_loop(x))
        assert F[i, ALL.index("gain_margin")] == pytest.approx(1 / gm, abs=1e-9)
        assert F[i, ALL.index("phase_margin")] == pytest.approx(-pm, abs=1e-6)
        w = np.logspace(-3, 5, 400_001)
        ms = np.max(np.abs(1 / (1 + _loop(x)(1j * w))))
        assert F[i, ALL.index("M_s")] == pytest.approx(ms, rel=1e-6)


def test_delay_margins_use_the_exact_delay():
    # PI on a first order plant with a 0.5 s delay: finite GM from the delay alone
    tau = 0.5
    p = pid_problem(control.tf([1.0], [1.0, 1.0]), [[0.1, 2], [0.1, 2]], (2, 2),
                    controller="pi", delay=tau, objectives=("gain_margin", "phase_margin",
                                                            "M_s"), t_final=30.0)
    X = np.array([[0.5, 0.5], [1.0, 0.4]])
    F = p.evaluate(X)
    w = np.logspace(-3, 2, 2_000_001)
    for i, (kp, ki) in enumerate(X):
        L = (kp + ki / (1j * w)) / (1j * w + 1) * np.exp(-1j * w * tau)
        ph = np.unwrap(np.angle(L))
        j = np.flatnonzero(np.diff(np.sign(ph + np.pi)))[0]
        assert F[i, 0] == pytest.approx(np.abs(L[j]), rel=1e-5)
        k = np.flatnonzero(np.diff(np.sign(np.abs(L) - 1)))[0]
        assert F[i, 1] == pytest.approx(-(180 + np.degrees(ph[k])), abs=1e-3)
        assert F[i, 2] == pytest.approx(np.max(1 / np.abs(1 + L)), rel=1e-6)


def test_lightly_damped_sensitivity_peak_is_found():
    # the paper's oscillator (zeta = 0.01) under a weak PI: a narrow resonance
    p = pid_problem(control.ss([[0, 1], [-25, -0.1]], [[0], [25]], [[1, 0]], 0),
                    [[0.01, 1], [0.01, 1]], (2, 2), controller="pi",
                    objectives=("M_s", "gain_margin"), t_final=20.0)
    x = np.array([[0.05, 0.05]])
    L = (0.05 + 0.05 / s) * control.tf([25], [1, 0.1, 25])
    w = np.linspace(4.5, 5.5, 2_000_001)
    ms = np.max(np.abs(1 / (1 + L(1j * w))))
    assert p.evaluate(x)[0, 0] == pytest.approx(ms, rel=1e-6)


def test_discrete_objectives_match_python_control():
    p = lqr_foptd(objectives=ALL)
    X = np.array([[3.10, 495.0, 0.012], [1.0, 200.0, 0.0134]])
    F = p.evaluate(X)
    loops = p.closed_loop(X)
    K = p.gains(X)
    for i in range(2):
        sys = loops.system(i)
        info = control.step_info(sys[0, 0], T=np.arange(p.n_steps + 1) * p.dt)
        col = dict(zip(ALL, F[i], strict=True))
        assert col["t_p"] == pytest.approx(info["PeakTime"])
        assert col["M_p"] == pytest.approx(info["Overshoot"] / 100, abs=1e-12)
        # interpolated between samples, step_info snaps up to the next sample
        assert info["RiseTime"] - p.dt <= col["t_r"] <= info["RiseTime"] + p.dt
        assert info["SettlingTime"] - p.dt <= col["t_s"] <= info["SettlingTime"]
        u = control.step_response(sys[1, 0], np.arange(p.n_steps + 1) * p.dt).outputs
        assert col["u_max"] == pytest.approx(np.abs(u).max(), rel=1e-12)
        L = control.ss(p.Az, p.Bz, K[i][None], 0, p.dt)
        gm, pm, _, wpc, *_ = control.stability_margins(L)
        # The loop has the integrator's pole at z = 1, so |L| -> inf at omega = 0; with some
        # BLAS builds python-control reports a phase crossover there (wpc = 0, gm ~ 1e-15),
        # which is no crossover: no gain reduction destabilises the loop at DC.
        assert col["gain_margin"] == pytest.approx(0.0 if wpc == 0 else 1 / gm, abs=1e-9)
        assert col["phase_margin"] == pytest.approx(-pm, abs=1e-6)
        tf = control.ss2tf(L)
        num, den = tf.num[0][0], tf.den[0][0]
        z = np.exp(1j * np.linspace(1e-4, np.pi / p.dt, 200_001) * p.dt)
        ms = np.max(np.abs(1 / (1 + np.polyval(num, z) / np.polyval(den, z))))
        assert col["M_s"] == pytest.approx(ms, rel=1e-6)


def test_default_objectives_are_the_paper_routines():
    from scmpaper.control import continuous, digital

    p = pid_oscillator()
    X = np.array([[40.0, 2.8796, 1.9792], [20.0, 10.0, 1.5]])
    L = p.closed_loop(X)
    np.testing.assert_array_equal(p.evaluate(X), continuous.step_objectives(
        L.A, L.B, L.C, L.D, t_final=p.t_final))
    # a subset in another order picks the same exact columns
    q = pid_oscillator(objectives=("e_IAE", "t_p"))
    np.testing.assert_array_equal(q.evaluate(X), p.evaluate(X)[:, [2, 0]])
    d = lqr_foptd(backend="numpy")
    Y = np.array([[3.1, 495.0, 0.012]])
    Ld = d.closed_loop(Y)
    F = digital.step_objectives(Ld.A, Ld.B, Ld.C, dt=d.dt, n_steps=d.n_steps)
    np.testing.assert_array_equal(d.evaluate(Y), F)
    # the compiled kernel (the default) steps the same loop: equal to rounding
    np.testing.assert_allclose(lqr_foptd().evaluate(Y), F, rtol=1e-12, atol=1e-14)


def test_unstable_designs_are_inf_everywhere(motor):
    p = pid_problem(control.tf([1.0], [1.0, -1.0, 4.0]), [[0.1, 1], [0.1, 1], [0.1, 1]],
                    (2, 2, 2), controller="pidf", objectives=ALL, t_final=5.0)
    F = p.evaluate(np.array([[0.1, 0.1, 0.1]]))  # open-loop unstable, weak gains
    assert np.all(np.isinf(F)) and not np.any(np.isnan(F))
    assert motor.evaluate(np.empty((0, 3))).shape == (0, len(ALL))


def test_bad_objective_names():
    with pytest.raises(ValueError, match=r"unknown objective\(s\) \['overshoot'\]; valid"):
        pid_oscillator(objectives=("t_p", "overshoot"))
    with pytest.raises(ValueError, match="at least 2"):
        lqr_foptd(objectives=("t_p",))
    with pytest.raises(ValueError, match="repeat"):
        O.check_objectives(("t_p", "t_p"))
    with pytest.raises(ValueError, match="not the string"):
        O.check_objectives("t_p")
    with pytest.raises(ValueError, match="u_max is infinite"):
        pid_problem(MOTOR, [[1, 2]] * 3, (2, 2, 2), controller="pid_error",
                    objectives=("u_max", "t_p"))


def test_delay_time_domain_cta_matches_pade():
    # PI on 1/(s + 1) e^{-0.5 s}: the Chebyshev CTA (16 nodes) against a 12th order Pade
    tau = 0.5
    p = pid_problem(control.tf([1.0], [1.0, 1.0]), [[0.1, 2], [0.1, 2]], (2, 2),
                    controller="pi", delay=tau, objectives=("e_IAE", "M_p", "t_p"),
                    t_final=30.0)
    F = p.evaluate(np.array([[1.0, 1.0]]))[0]
    num, den = control.pade(tau, 12)
    T = control.feedback((1 + 1 / s) * control.tf([1.0], [1.0, 1.0]) * control.tf(num, den), 1)
    t = np.linspace(0.0, 30.0, 300_001)
    y = control.step_response(T, t).outputs
    assert F[0] == pytest.approx(np.trapezoid(np.abs(1 - y), t), rel=1e-4)
    assert F[1] == pytest.approx(y.max() - 1, rel=1e-3)
    assert F[2] == pytest.approx(t[np.argmax(y)], abs=1e-3)
