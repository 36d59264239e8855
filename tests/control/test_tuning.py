"""The tuning rules against their published examples, analytic answers and python-control.

Sources of the numbers:

* Skogestad S (2003) "Simple analytic rules for model reduction and PID controller tuning",
  J Process Control 13:291-309: the example plant
  g0 = (-0.3s+1)(0.08s+1) / ((2s+1)(s+1)(0.4s+1)(0.2s+1)(0.05s+1)^3); the half rule gives
  tau1 = 2.5, theta = 1.47 (first order) and tau1 = 2, tau2 = 1.2, theta = 0.77 (second
  order); SIMC with tau_c = theta gives the PI Kc = 0.85, tau_I = 2.5 and the (series) PID
  Kc = 1.30, tau_I = 2, tau_D = 1.2, as printed to two decimals.
* Ziegler JG, Nichols NB (1942), the ultimate-sensitivity table, on 1/(s+1)^3 whose
  ultimate point is known in closed form: the phase -3 atan(w) is -180 deg at w = sqrt(3),
  where |P| = 1/8, so K_u = 8 and P_u = 2 pi / sqrt(3); and the step-response table on a
  first order lag with delay, whose reaction curve is known exactly.
* Astrom KJ, Hagglund T (2004) "Revisiting the Ziegler-Nichols step response method for
  PID control", J Process Control 14:635-650: the AMIGO PID rule was obtained for a
  robustness M_s of 1.4 over the test batch, which the rule's designs on first order plants
  with delay must keep (computed here with the package's M_s, checked against
  python-control's stability margins elsewhere).
"""

import control
import numpy as np
import pytest

from scmpaper.control import tuning as tu
from scmpaper.control.controllers import STRUCTURES, controller_closed_loop
from scmpaper.control.reduction import (
    NotApplicable,
    half_rule,
    reaction_curve,
    ultimate_point,
)
from scmpaper.problems import pid_problem

s = control.tf("s")
SKOGESTAD = ((-0.3 * s + 1) * (0.08 * s + 1)
             / ((2 * s + 1) * (s + 1) * (0.4 * s + 1) * (0.2 * s + 1) * (0.05 * s + 1) ** 3))
OSCILLATOR = control.tf([25.0], [1.0, 0.1, 25.0])  # (23): omega_n = 5, zeta = 0.01
MOTOR = control.tf([0.01], [0.005, 0.06, 0.1001])  # notebook 05's DC motor
THIRD = control.tf([1.0], [1.0, 3.0, 3.0, 1.0])  # 1 / (s + 1)^3


# ------------------------------------------------------------------- SIMC, half rule

def test_half_rule_reproduces_skogestads_example():
    first, second = half_rule(SKOGESTAD, order=1), half_rule(SKOGESTAD, order=2)
    assert (round(first.K, 6), round(first.T1, 6), round(first.L, 6)) == (1.0, 2.5, 1.47)
    assert (round(second.T1, 6), round(second.T2, 6), round(second.L, 6)) == (2.0, 1.2, 0.77)
    # a state-space realisation of the same plant reduces the same way
    assert half_rule(control.ss(SKOGESTAD), order=1).L == pytest.approx(1.47, abs=1e-8)


def test_simc_reproduces_skogestads_printed_settings():
    pi, pid = tu.simc(SKOGESTAD, "pi"), tu.simc(SKOGESTAD, "pid")
    assert round(pi.settings["K_c"], 2) == 0.85 and round(pi.settings["tau_I"], 2) == 2.5
    assert (round(pid.settings["K_c"], 2), round(pid.settings["tau_I"], 2),
            round(pid.settings["tau_D"], 2)) == (1.30, 2.0, 1.2)
    # the series PID Kc (1 + 1/(tau_I s))(1 + tau_D s) as the parallel gains
    Kc, ti, td = pid.settings["K_c"], pid.settings["tau_I"], pid.settings["tau_D"]
    series = Kc * (1 + 1 / (ti * s)) * (1 + td * s)
    kp, ki, kd = pid.gains
    for w in (0.1, 1.0, 10.0):
        assert complex(control.evalfr(series, 1j * w)) == pytest.approx(kp + ki / (1j * w)
                                                                        + kd * 1j * w)


def test_simc_integrating_plant_uses_skogestads_integrating_rule():
    # k e^{-theta s} / s: Kc = 1 / (k (tau_c + theta)), tau_I = 4 (tau_c + theta)
    t = tu.simc(control.tf([2.0], [1.0, 0.0]), "pi", delay=0.5)
    assert t.settings["K_c"] == pytest.approx(1 / (2.0 * 1.0))
    assert t.settings["tau_I"] == pytest.approx(4.0)


# ------------------------------------------------------------------- Ziegler-Nichols

def test_ultimate_point_of_a_third_order_lag_is_the_analytic_one():
    Ku, Pu = ultimate_point(THIRD)
    assert Ku == pytest.approx(8.0, rel=1e-10)
    assert Pu == pytest.approx(2 * np.pi / np.sqrt(3), rel=1e-10)


def test_ziegler_nichols_ultimate_table():
    Ku, Pu = 8.0, 2 * np.pi / np.sqrt(3)
    pid = tu.ziegler_nichols_ultimate(THIRD, "pid").settings
    pi = tu.ziegler_nichols_ultimate(THIRD, "pi").settings
    assert (pid["K_c"], pid["T_i"], pid["T_d"]) == pytest.approx((0.6 * Ku, Pu / 2, Pu / 8))
    assert (pi["K_c"], pi["T_i"]) == pytest.approx((0.45 * Ku, Pu / 1.2))
    assert (round(pid["K_c"], 2), round(pid["T_i"], 2), round(pid["T_d"], 3)) == \
        (4.8, 1.81, 0.453)


def test_ultimate_point_with_a_delay_solves_the_phase_condition():
    # e^{-0.5 s} / (s + 1): atan(w) + 0.5 w = pi at the crossover, K_u = sqrt(1 + w^2)
    Ku, Pu = ultimate_point(control.tf([1.0], [1.0, 1.0]), 0.5)
    w = 2 * np.pi / Pu
    assert np.arctan(w) + 0.5 * w == pytest.approx(np.pi, abs=1e-12)
    assert Ku == pytest.approx(np.sqrt(1 + w * w), rel=1e-12)


def test_reaction_curve_of_a_lag_with_delay_is_exact():
    rc = reaction_curve(control.tf([2.0], [3.0, 1.0]), 0.5)
    assert (rc.K, rc.L, rc.tangent_model().T1) == pytest.approx((2.0, 0.5, 3.0), abs=1e-9)
    assert rc.t63_model().T1 == pytest.approx(3.0, abs=1e-9)


def test_reaction_curve_of_four_lags_has_the_analytic_tangent():
    # y = 1 - e^{-t}(1 + t + t^2/2 + t^3/6): steepest at t = 3, slope 27 e^{-3} / 6
    rc = reaction_curve(control.tf([1.0], [1.0, 4.0, 6.0, 4.0, 1.0]))
    assert rc.t_inflection == pytest.approx(3.0, abs=1e-6)
    assert rc.R == pytest.approx(4.5 * np.exp(-3), rel=1e-10)
    assert rc.L == pytest.approx(3 - (np.exp(3) - 13) / 4.5, abs=1e-8)


def test_ziegler_nichols_step_table():
    # 2 e^{-0.5 s} / (3 s + 1): a = K L / T = 1/3
    plant = control.tf([2.0], [3.0, 1.0])
    pid = tu.ziegler_nichols_step(plant, "pid", delay=0.5).settings
    pi = tu.ziegler_nichols_step(plant, "pi", delay=0.5).settings
    assert pid["a"] == pytest.approx(1 / 3)
    assert (pid["K_c"], pid["T_i"], pid["T_d"]) == pytest.approx((3.6, 1.0, 0.25))
    assert (pi["K_c"], pi["T_i"]) == pytest.approx((2.7, 1.5))


# ------------------------------------------------------------------- the other rules

def test_cohen_coon_formulas_on_an_exact_first_order_model():
    K, T, L = 2.0, 3.0, 0.5
    t = tu.cohen_coon(control.tf([K], [T, 1.0]), "pid", delay=L).settings
    r = L / T
    assert t["K_c"] == pytest.approx(T / (K * L) * (4 / 3 + r / 4))
    assert t["T_i"] == pytest.approx(L * (32 + 6 * r) / (13 + 8 * r))
    assert t["T_d"] == pytest.approx(4 * L / (11 + 2 * r))
    pd = tu.cohen_coon(control.tf([K], [T, 1.0]), "pd", delay=L)
    assert pd.variable_names == ("k_p", "k_d")


def test_amigo_formulas_and_its_robustness_target():
    K, T, L = 1.0, 1.0, 0.5
    t = tu.amigo(control.tf([K], [T, 1.0]), "pid", delay=L).settings
    assert t["K_c"] == pytest.approx((0.2 + 0.45 * T / L) / K)
    assert t["T_i"] == pytest.approx((0.4 * L + 0.8 * T) * L / (L + 0.1 * T))
    assert t["T_d"] == pytest.approx(0.5 * L * T / (0.3 * L + T))
    # designed for M_s = 1.4: kept on lag- and delay-dominated plants alike
    for tau in (0.1, 0.3, 0.5, 0.7, 0.9):
        delay = tau / (1 - tau)
        tuning = tu.amigo(control.tf([1.0], [1.0, 1.0]), "pid", delay=delay)
        p = pid_problem(control.tf([1.0], [1.0, 1.0]), [[0, 10]] * 3, (2, 2, 2), delay=delay,
                        objectives=("M_s", "phase_margin"), t_final=30.0, controller="pid")
        assert 1.3 < p.evaluate(tuning.gains)[0, 0] < 1.5


def test_imc_rows_and_cancellation_of_the_oscillators_poles():
    t = tu.imc(OSCILLATOR, "pid", lam=0.1).settings
    tau, zeta = 0.2, 0.01
    assert (t["K_c"], t["T_i"], t["T_d"]) == pytest.approx((2 * zeta * tau / 0.1,
                                                            2 * zeta * tau, tau / (2 * zeta)))
    # the PID's zeros are the plant's poles: C(s) P(s) = 1 / (lambda s)
    kp, ki, kd = tu.imc(OSCILLATOR, "pid", lam=0.1).gains
    for w in (0.5, 5.0, 50.0):
        loop = (kp + ki / (1j * w) + kd * 1j * w) * complex(control.evalfr(OSCILLATOR, 1j * w))
        assert loop == pytest.approx(1 / (0.1j * w))
    fo = tu.imc(control.tf([2.0], [3.0, 1.0]), "pi", delay=0.5, lam=1.0).settings
    assert (fo["K_c"], fo["T_i"]) == pytest.approx((3.0 / (2.0 * 1.5), 3.0))


def test_loop_shaping_places_the_crossover_checked_by_python_control():
    for structure, pm in (("pid", 60.0), ("pidf", 45.0), ("pi", 30.0), ("pd", 60.0)):
        t = tu.loop_shaping(MOTOR, structure, crossover=20.0, phase_margin=pm,
                            filter_N=100.0)
        g = dict(zip(STRUCTURES[structure][0], t.gains, strict=True))
        kp, ki, kd = g["k_p"], g.get("k_i", 0.0), g.get("k_d", 0.0)
        C = kp + ki / s + (kd * s / (1 + s / 100.0) if structure == "pidf" else kd * s)
        gm, pm_pc, _, _, wgc, _ = control.stability_margins(C * MOTOR)
        assert wgc == pytest.approx(20.0, rel=1e-6)
        assert pm_pc == pytest.approx(pm, abs=1e-6)


def test_loop_shaping_with_a_filter_time_constant_and_a_delay():
    plant = control.tf([1.0], [1.0, 1.0])
    t = tu.loop_shaping(plant, "pidf_t", delay=0.5, crossover=1.0, phase_margin=50.0)
    kp, ki, kd, tf = t.gains
    assert tf == pytest.approx(kd / kp / tu.FILTER_RATIO)
    w = 1.0
    L = ((kp + ki / (1j * w) + kd * 1j * w / (1 + tf * 1j * w))
         * complex(control.evalfr(plant, 1j * w)) * np.exp(-0.5j * w))
    assert abs(L) == pytest.approx(1.0, rel=1e-9)
    assert np.degrees(np.angle(L)) + 180 == pytest.approx(50.0, abs=1e-7)


# ------------------------------------------------------------------- the conversion

def _closed_loop_from_settings(plant, structure, Kc, Ti, Td, b, Tf, N):
    """y/r and u/r of the rule's controller built from its settings, from scratch."""
    ki = 0.0 if np.isinf(Ti) else Kc / Ti
    integral = ki / s if ki else 0
    if structure in ("pid", "pd"):  # derivative on the output, unfiltered
        Cr, Cy = Kc + integral, Kc + integral + Kc * Td * s
    elif structure == "pid_error":
        Cr = Cy = Kc + integral + Kc * Td * s
    elif structure == "pidf":
        Cr = Cy = Kc + integral + Kc * Td * s / (1 + s / N)
    elif structure == "pi":
        Cr = Cy = Kc + integral
    else:  # the T_f structures: derivative on the output, set-point weight b, c = 0
        Cr = b * Kc + integral
        Cy = Kc + integral + Kc * Td * s / (1 + Tf * s)
    den = 1 + plant * Cy
    return (control.minreal(plant * Cr / den, verbose=False),
            control.minreal(Cr / den, verbose=False))


@pytest.mark.parametrize("structure", list(STRUCTURES))
def test_structure_conversion_matches_python_control(structure):
    rule = tu.simc if structure in ("pid", "pid_error", "pi") else tu.amigo
    kwargs = {"tau_c": 0.05} if rule is tu.simc else {}
    if structure == "pd":
        rule, kwargs = tu.cohen_coon, {}
    t = rule(MOTOR, structure, **kwargs)
    st = t.settings
    # ideal-form settings (SIMC's series form converted by the rule; checked above)
    g = dict(zip(STRUCTURES[structure][0], t.gains, strict=True))
    Kc = g["k_p"]
    Ti = Kc / g["k_i"] if g.get("k_i", 0) > 0 else np.inf
    Td = g.get("k_d", 0.0) / Kc
    b = st.get("b", 1.0) if structure in ("pidf_tb", "pidf_tbc") else 1.0
    Tf = g.get("T_f", 0.0)
    if structure in ("pidf_tb", "pidf_tbc"):
        assert g["b"] == st["b"]
    if structure == "pidf_tbc":
        assert g["c"] == 0.0
    if structure in ("pidf_t", "pidf_tb", "pidf_tbc"):
        assert Tf == pytest.approx(Td / tu.FILTER_RATIO)
    T_y, T_u = _closed_loop_from_settings(MOTOR, structure, Kc, Ti, Td, b, Tf, 10.0)
    t_grid = np.linspace(0, 2.0, 801)
    loops = controller_closed_loop(MOTOR, t.gains[None], structure, filter_N=10.0)
    sys = loops.system(0)
    ours = control.step_response(sys, t_grid).outputs
    y_pc = control.step_response(T_y, t_grid).outputs
    assert np.max(np.abs(ours[0] - y_pc)) < 1e-6 * max(1.0, np.abs(y_pc).max())
    if structure != "pid_error":  # its u has an impulse at t = 0 (not in the loop's u)
        u_pc = control.step_response(T_u, t_grid).outputs
        assert np.max(np.abs(ours[1] - u_pc)) < 1e-6 * max(1.0, np.abs(u_pc).max())


# ------------------------------------------------------------------- does not apply

@pytest.mark.parametrize("rule, plant, structure, kwargs, reason", [
    (tu.ziegler_nichols_step, OSCILLATOR, "pid", {}, "overshoots its final value by 96 %"),
    (tu.cohen_coon, OSCILLATOR, "pid", {}, "no first order plus delay fit"),
    (tu.amigo, OSCILLATOR, "pi", {}, "oscillating response"),
    (tu.ziegler_nichols_ultimate, OSCILLATOR, "pid", {}, "never reaches -180 deg"),
    (tu.ziegler_nichols_ultimate, MOTOR, "pid", {}, "never reaches -180 deg"),
    (tu.simc, OSCILLATOR, "pid", {}, "complex poles"),
    (tu.simc, MOTOR, "pid", {}, "effective delay is 0"),
    (tu.simc, MOTOR, "pd", {"tau_c": 0.1}, "for integrating plants"),
    (tu.ziegler_nichols_step, control.tf([1.0], [1.0, 0.0, 0.0]), "pid", {}, "integrating"),
    (tu.amigo, control.tf([1.0], [1.0, -1.0]), "pid", {}, "unstable"),
    (tu.ziegler_nichols_ultimate, control.tf([1.0], [1.0, -1.0]), "pid", {}, "unstable"),
    (tu.imc, THIRD, "pid", {"lam": 0.1}, "first and second order plants"),
    (tu.imc, MOTOR, "pi", {"lam": 0.1}, "PI row is for a first order plant"),
    (tu.imc, OSCILLATOR, "pid", {}, "give lam"),
    (tu.ziegler_nichols_step, MOTOR, "pd", {}, "no PD formulas"),
    (tu.amigo, MOTOR, "pd", {}, "no PD formulas"),
    (tu.cohen_coon, control.tf([1.0], [1.0, 1.0]), "pi", {}, "apparent delay is 0"),
    (tu.loop_shaping, MOTOR, "pi", {"crossover": 20.0, "phase_margin": 70.0}, "a PI gives"),
    (tu.loop_shaping, OSCILLATOR, "pid", {"crossover": 4.0, "phase_margin": 89.0},
     "leave the closed loop unstable"),
])
def test_a_rule_that_does_not_apply_names_itself_and_the_reason(rule, plant, structure,
                                                                kwargs, reason):
    with pytest.raises(NotApplicable, match=reason) as info:
        rule(plant, structure, **kwargs)
    assert str(info.value).startswith(f"{info.value.rule} does not apply: ")
    assert info.value.rule in tu.RULES


def test_apply_rules_collects_tunings_and_reasons():
    tunings, refused = tu.apply_rules(
        OSCILLATOR, "pid", options={"IMC": [{"lam": 0.05}, {"lam": 0.2}],
                                    "loop shaping": {"crossover": 20.0}})
    assert set(tunings) == {"IMC (lam=0.05)", "IMC (lam=0.2)", "loop shaping"}
    assert set(refused) == {"Ziegler-Nichols step", "Ziegler-Nichols ultimate", "Cohen-Coon",
                            "SIMC", "AMIGO"}
    assert all(t.structure == "pid" and t.gains.shape == (3,) for t in tunings.values())
    with pytest.raises(ValueError, match="unknown rule"):
        tu.apply_rules(OSCILLATOR, options={"Chien-Hrones-Reswick": {}})


def test_bad_arguments_are_value_errors_naming_them():
    with pytest.raises(ValueError, match="controller structure must be one of"):
        tu.simc(SKOGESTAD, "pidd")
    with pytest.raises(ValueError, match="tau_c must be finite and > 0"):
        tu.simc(SKOGESTAD, tau_c=-1.0)
    with pytest.raises(ValueError, match="phase_margin must be in"):
        tu.loop_shaping(MOTOR, crossover=1.0, phase_margin=200.0)
    two_outputs = control.tf([[[1.0]], [[1.0]]], [[[1.0, 1.0]], [[1.0, 2.0]]])
    for rule in (tu.amigo, tu.ziegler_nichols_ultimate, tu.simc, tu.imc):
        with pytest.raises(ValueError, match="plant must be SISO"):
            rule(two_outputs, lam=1.0) if rule is tu.imc else rule(two_outputs)
