"""Every objective of the registry, compiled against the numpy reference (and python-control).

The numpy path of each family is itself checked against python-control, scipy and closed
forms (tests/control/test_objectives.py, tests/control/test_continuous.py, ...). Here the
compiled kernels must give the same numbers: the same infinite and NaN verdicts, values to
1e-9 relative (M_p relative to the peak 1 + M_p), on random designs of every controller
structure and every objective family, on hard cases, for single designs as for batches;
and the compiled margins must match python-control's ``stability_margins``.

Sample sizes: the numpy reference of the sampled family costs about 0.3 ms a design and
that of the frequency family 0.2 ms, so these tests take 600 designs a structure for them
(and 20,000 for the exact family); ``bench/bench_agreement.py`` runs the same comparisons
on 100,000 designs of each structure and family.
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest
import scipy.linalg

from scmpaper.control import controllers_kernel, polyroots
from scmpaper.control.controllers import STRUCTURES
from scmpaper.control.objectives import REGISTRY
from scmpaper.control.sampled import SAMPLED, sampled_objectives
from scmpaper.paper import lqr_foptd, pid_oscillator
from scmpaper.problems import pid_problem
from scmpaper.testing import assert_same_objectives, box_designs

EXACT = ("t_p", "M_p", "e_IAE")
FREQUENCY = ("gain_margin", "phase_margin", "M_s")
OSCILLATOR = control.ss([[0, 1], [-25, -0.1]], [[0], [25]], [[1, 0]], 0)
MOTOR = control.tf([0.01], [0.005, 0.06, 0.1001])
LAG3 = control.tf([1.0], [1.0, 3.0, 3.0, 1.0])
GAINS = [[1, 50], [0.5, 30], [0.05, 3]]
BOXES = {"pid": GAINS, "pid_error": GAINS, "pidf": GAINS, "pi": [[0.1, 20], [0.1, 20]],
         "pd": [[1, 50], [0.05, 3]], "pidf_t": GAINS + [[0.01, 0.1]],
         "pidf_tb": GAINS + [[0.01, 0.1], [0, 1]],
         "pidf_tbc": GAINS + [[0.01, 0.1], [0, 1], [0, 1]]}


def both(problem, X):
    problem.backend = "compiled"
    F_compiled = problem.evaluate(X)
    problem.backend = "numpy"
    F_numpy = problem.evaluate(X)
    problem.backend = "compiled"
    return F_numpy, F_compiled


def problem(plant, structure, names, scale=1.0, **options):
    bounds = np.array(BOXES[structure], dtype=float)
    bounds[: min(3, len(bounds))] *= scale
    if structure == "pi":
        bounds *= scale
    if structure == "pid_error":
        names = tuple(n for n in names if n != "u_max")
    options.setdefault("n_samples", 4001)
    return pid_problem(plant, bounds, (2,) * len(bounds), controller=structure,
                       objectives=names, t_final=10.0, **options)


# ------------------------------------------------------------------ random designs

PLANTS = [("oscillator", OSCILLATOR, 1.0), ("motor", MOTOR, 1.0), ("lag3", LAG3, 0.05)]


@pytest.mark.slow
@pytest.mark.parametrize("structure", list(STRUCTURES))
@pytest.mark.parametrize("plant", PLANTS, ids=[p[0] for p in PLANTS])
def test_every_structure_and_family(plant, structure):
    _, sys, scale = plant
    for names, n in ((EXACT, 20_000), (SAMPLED, 600), (FREQUENCY, 600)):
        p = problem(sys, structure, names, scale)
        F_numpy, F_compiled = both(p, box_designs(p, n, seed=len(structure) + n))
        assert_same_objectives(F_numpy, F_compiled, p.objective_names)


def test_all_objectives_at_once_with_a_delay():
    # the CTA states make the loop larger than the kernel's order: LAPACK's modes, then
    # the compiled families
    p = pid_problem(control.tf([1.0], [1.0, 1.0]), [[0.1, 2], [0.1, 2]], (2, 2),
                    controller="pi", delay=0.5, objectives=tuple(REGISTRY), t_final=30.0,
                    n_samples=3001)
    assert p.loops.n_states > polyroots.S_MAX
    F_numpy, F_compiled = both(p, box_designs(p, 200, seed=5))
    assert np.isfinite(F_numpy).all(axis=1).mean() > 0.5
    assert_same_objectives(F_numpy, F_compiled, p.objective_names)


def test_sect42_every_objective():
    p = pid_oscillator(objectives=tuple(REGISTRY))
    F_numpy, F_compiled = both(p, box_designs(p, 1000, seed=42))
    assert_same_objectives(F_numpy, F_compiled, p.objective_names)


def test_sect41_every_objective():
    p = lqr_foptd(objectives=tuple(REGISTRY))
    F_numpy, F_compiled = both(p, box_designs(p, 2000, seed=41))
    assert np.isfinite(F_numpy).all(axis=1).mean() > 0.5
    assert_same_objectives(F_numpy, F_compiled, p.objective_names)


# ------------------------------------------------------------------ u(0+): exact ties

def test_initial_control_is_the_feedthrough_exactly():
    # notebook 05's DC motor with its filtered PID (N = 100): u(0+) = C(inf) = kp + N kd,
    # the loop at rest. Where the step response of u = C / (1 + P C) r (python-control's)
    # peaks at t = 0, u_max must be exactly that number in both backends, so that designs
    # sharing (kp, kd) tie exactly whatever their ki (the modal sums at t = 0 would differ
    # by rounding from one ki to the next and break the ties differently on each machine)
    N, T = 100.0, 3.0
    p = pid_problem(MOTOR, [[1.0, 200.0], [1.0, 300.0], [0.1, 10.0]], (2, 2, 2),
                    controller="pidf", filter_N=N, objectives=("u_max", "ITAE"), t_final=T)
    kp, ki, kd = (a.ravel() for a in np.meshgrid([1.0, 23.3, 150.7], [1.0, 77.7, 299.9],
                                                 [0.1, 1.3, 9.7], indexing="ij"))
    X = np.column_stack([kp, ki, kd])
    t = np.linspace(0.0, T, p.n_samples)
    s = control.tf("s")
    at_zero = np.zeros(len(X), dtype=bool)
    for i, (a, b, c) in enumerate(X):
        C = a + b / s + c * N * s / (s + N)
        u = control.step_response(control.feedback(C, MOTOR), T=t).outputs
        at_zero[i] = np.abs(u[1:]).max() < np.abs(u[0]) * (1.0 - 1e-6)
    F_numpy, F_compiled = both(p, X)
    settled = np.isfinite(F_numpy[:, 0])  # kp = 1 and a large ki: not settled by T, +inf
    np.testing.assert_array_equal(settled, np.isfinite(F_compiled[:, 0]))
    at_zero &= settled
    assert at_zero.sum() >= len(X) // 2
    for F in (F_numpy, F_compiled):
        np.testing.assert_array_equal(F[at_zero, 0], (kp + kd * N)[at_zero])



def _two_dof(structure, x, N):
    """(C_r, C_y, u(0+)): u = C_r r - C_y y of the structure, and C_r(inf) as the kernels
    form it (the same operations, so the same number)."""
    s = control.tf("s")
    kp, ki, kd = x[0], (0.0 if structure == "pd" else x[1]), (
        0.0 if structure == "pi" else x[1] if structure == "pd" else x[2])
    if structure.startswith("pidf_t"):
        tf_ = x[3]
        b = x[4] if len(x) > 4 else 1.0
        c = x[5] if len(x) > 5 else 0.0
        D = s / (tf_ * s + 1)
        return (kp * b + ki / s + kd * c * D, kp + ki / s + kd * D, kp * b + (kd / tf_) * c)
    if structure == "pidf":
        C = kp + ki / s + kd * N * s / (s + N)
        return C, C, kp + kd * N
    integral = ki / s if structure != "pd" else 0  # pid, pi, pd: the derivative acts on y
    return kp + integral, kp + integral + kd * s, kp


@pytest.mark.slow
@pytest.mark.parametrize("structure", ["pid", "pi", "pd", "pidf_t", "pidf_tb", "pidf_tbc"])
def test_initial_control_of_every_structure(structure):
    # u(0+) = C_r(inf) r with the loop at rest (kp b + kd c / T_f with set-point weights);
    # where python-control's u = C_r / (1 + P C_y) r peaks at 0, u_max is exactly that
    T = 3.0
    # notebook 05's box, with the integral gains and set-point weights that let u peak at 0
    gains = {"pi": [[1, 200], [1, 30]], "pd": [[1, 200], [0.1, 10]]}.get(
        structure, [[1, 200], [1, 300], [0.1, 10]])
    extra = {"pidf_t": [[0.005, 0.05]], "pidf_tb": [[0.005, 0.05], [0.5, 1]],
             "pidf_tbc": [[0.005, 0.05], [0.5, 1], [0.5, 1]]}.get(structure, [])
    p = pid_problem(MOTOR, gains + extra, (2,) * (len(gains) + len(extra)),
                    controller=structure, objectives=("u_max", "ITAE"), t_final=T,
                    n_samples=2401)
    X = box_designs(p, 60, seed=3)
    t = np.linspace(0.0, T, p.n_samples)
    at_zero = np.zeros(len(X), dtype=bool)
    u0 = np.empty(len(X))
    for i, x in enumerate(X):
        C_r, C_y, u0[i] = _two_dof(structure, x, p.filter_N)
        u = control.step_response(C_r * control.feedback(1, MOTOR * C_y), T=t).outputs
        at_zero[i] = np.abs(u[1:]).max() < np.abs(u[0]) * (1.0 - 1e-6)
        assert u[0] == pytest.approx(u0[i], rel=1e-9)  # python-control's u(0+) is u0
    F_numpy, F_compiled = both(p, X)
    at_zero &= np.isfinite(F_numpy[:, 0])
    assert at_zero.sum() >= 5
    for F in (F_numpy, F_compiled):
        np.testing.assert_array_equal(F[at_zero, 0], u0[at_zero])


# ------------------------------------------------------------------ hard cases

def companion_problem(names, **options):
    """A PI loop on an integrator: L = (kp + ki / s) / s, closed loop s^2 + kp s + ki."""
    return pid_problem(control.tf([1.0], [1.0, 0.0]), [[1e-3, 100], [1e-3, 100]], (2, 2),
                       controller="pi", objectives=names, t_final=20.0, **options)


@pytest.mark.slow
@pytest.mark.parametrize("names", [EXACT, SAMPLED, FREQUENCY], ids=["exact", "sampled",
                                                                     "frequency"])
def test_hard_time_responses(names):
    # s^2 + kp s + ki: marginal (kp ~ 0: an undamped ripple, unstable by the 1e-9 rule or
    # just stable), creeping (ki tiny: the response crawls to 1 and peaks at t_final),
    # never crossing (overdamped, and a zero that stops it below 1), double poles
    # (kp^2 = 4 ki: defective, the kernel hands it to the numpy path)
    X = np.array([[1e-10, 9.0], [1e-8, 9.0], [3e-8, 4.0], [0.05, 1e-3], [0.2, 1e-3],
                  [0.3, 0.02], [10.0, 1.0], [6.0, 9.0], [4.0, 4.0], [2.0, 1.0],
                  [100.0, 100.0], [1e-3, 100.0]])
    p = companion_problem(names)
    F_numpy, F_compiled = both(p, X)
    assert np.isinf(F_numpy[0]).all() and np.isfinite(F_numpy[6]).all()
    assert_same_objectives(F_numpy, F_compiled, p.objective_names)


def test_nearly_double_pole_against_the_closed_form():
    # s^2 + 2 s + c, c = 1 + 1e-7: poles -1 +- j w, w = sqrt(c - 1). y' = 0 where
    # tan(w t) = 2 w / (2 - c): t_p just below 2. The compiled residues are exact; the
    # numpy path's eigenvectors (condition ~ 1e4) cost it about 7e-8 in t_p here, which is
    # why this case is tested against the closed form and not against the numpy path
    c = 1.0 + 1e-7
    w = np.sqrt(c - 1.0)
    t_p = np.arctan(2 * w / (2 - c)) / w
    F = companion_problem(EXACT).evaluate([[2.0, c]])
    assert F[0, 0] == pytest.approx(t_p, rel=1e-12)


def expm_samples(loop, t):
    """``(y, y_ss)`` at the times t from ``y = y_ss + C expm(A t) A^-1 B``, one matrix
    exponential a sample: independent of both backends' modal forms, and its rounding
    decays with ``expm(A t)`` (what ITAE's weight t needs on the tail)."""
    A, B, C = loop.A[0], loop.B[0], loop.C[0]
    z = np.linalg.solve(A, B)
    yss = float(np.ravel(loop.D)[0] - C @ z)
    return np.array([yss + C @ scipy.linalg.expm(A * tk) @ z for tk in t]), yss


def test_slow_nearly_cancelled_pole_against_the_matrix_exponential():
    # Two pidf_t designs of the lightly damped oscillator (bench/bench_agreement.py's)
    # with a slow real pole nearly cancelled by the PID zero (-0.76 and -0.022). From the
    # characteristic polynomial, that mode's residue and the modal y_ss carry a rounding of
    # the size of the terms they cancel (y_ss came out 1.7e-14 below 1, the residue of
    # -0.022 2.9e-11 off), which ITAE weighs by t and t_s reads at a shallow crossing:
    # the compiled path was 2.2e-9 (ITAE) and 1.2e-9 (t_s) away. Now y_ss comes from a
    # solve and the slowest real mode from the identity y(0) = D, as accurate as LAPACK's
    # eigenvectors: both backends within 1e-10 of the rules applied to the matrix
    # exponential's samples.
    plant = control.ss([[0, 1], [-25, -0.25]], [[0], [25]], [[1, 0]], 0)
    X = np.array([[34.78829645258706, 26.313446048059546, 1.330187727251353,
                   0.011186306939566052],
                  [45.784621364772704, 1.0248261112476764, 1.9902153073996027,
                   0.014373138092952643]])
    bounds = [[10, 50], [1, 30], [1, 2], [0.01, 0.05]]
    p = pid_problem(plant, bounds, (2,) * 4, controller="pidf_t", objectives=("ITAE", "t_s"),
                    t_final=20.0, n_samples=8001)
    t = np.linspace(0.0, 20.0, 8001)
    F_numpy, F_compiled = both(p, X)
    for i, x in enumerate(X):
        loop = p.closed_loop(x[None])
        y, yss = expm_samples(loop, t)
        ref = sampled_objectives(t, y[None], np.zeros((1, t.size)), np.array([yss]),
                                 ("ITAE", "t_s"))[0]
        np.testing.assert_allclose(F_numpy[i], ref, rtol=1e-10)
        np.testing.assert_allclose(F_compiled[i], ref, rtol=1e-10)


def test_creeping_and_unsettled_sampled_objectives():
    p = companion_problem(SAMPLED)
    # t_s is +inf when the response is still outside the band at t_final; a response that
    # never reaches 90 % has t_r = +inf (the row is then +inf)
    X = np.array([[0.05, 2e-3], [0.5, 0.01], [0.9, 0.2], [1.0, 0.25]])
    F_numpy, F_compiled = both(p, X)
    assert_same_objectives(F_numpy, F_compiled, p.objective_names)


def test_several_and_no_crossovers():
    # a weak PI on the lightly damped oscillator: |L| crosses 1 at the integrator's
    # frequency and twice around the resonance (three gain crossovers, one chosen)
    p = pid_problem(OSCILLATOR, [[1e-3, 100], [1e-3, 100]], (2, 2), controller="pi",
                    objectives=FREQUENCY + ("t_p",), t_final=20.0)
    X = np.array([[0.05, 0.05], [0.03, 0.02], [3.0, 0.5], [30.0, 5.0], [0.2, 0.3]])
    F_numpy, F_compiled = both(p, X)
    assert_same_objectives(F_numpy, F_compiled, p.objective_names)
    L = p.loop_response(X[:1], p.omega)[0]
    assert np.count_nonzero(np.diff(np.abs(L) > 1)) == 3
    # a PD on the DC motor: |L| < 1 everywhere (no gain crossover: PM = 180) and the
    # phase never reaches -180 deg (GM infinite: 1/GM = 0)
    q = pid_problem(MOTOR, [[0.1, 1], [0.001, 0.1]], (2, 2), controller="pd",
                    objectives=FREQUENCY + ("t_p",), t_final=20.0)
    Y = np.array([[0.5, 0.01], [0.9, 0.05]])
    F_numpy, F_compiled = both(q, Y)
    np.testing.assert_array_equal(F_compiled[:, :2], [[0.0, -180.0]] * 2)
    assert_same_objectives(F_numpy, F_compiled, q.objective_names)
    for backend in ("numpy", "compiled"):
        mg = q.loops.margins(Y, backend=backend)
        assert np.all(mg["PM"] == np.inf) and np.all(mg["GM"] == np.inf)
    gm, pm, *_ = control.stability_margins((0.5 + 0.01 * control.tf("s")) * MOTOR)
    assert gm == np.inf and pm == np.inf


# ------------------------------------------------------------------ python-control

def test_margins_match_stability_margins():
    # random PID-type loops on three plants; python-control finds the crossovers from
    # the polynomials exactly, ours from the grid (so a crossing outside the grid, or a
    # pair closer than a grid step, is a known gap; these loops have neither)
    rng = np.random.default_rng(7)
    s = control.tf("s")
    checked = 0
    for plant, structure in ((MOTOR, "pidf"), (LAG3, "pi"), (OSCILLATOR, "pidf_t")):
        p = problem(plant, structure, FREQUENCY, scale=0.05 if plant is LAG3 else 1.0)
        X = box_designs(p, 40, seed=int(rng.integers(1000)))
        mg = p.loops.margins(X, backend="compiled")
        for i, x in enumerate(X):
            kp, ki, kd = x[0], x[1], (x[2] if x.size > 2 else 0.0)
            tf = 1.0 / p.filter_N if structure == "pidf" else (x[3] if x.size > 3 else 0)
            C = kp + ki / s + (kd * s / (1 + tf * s) if x.size > 2 else 0)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                gm, pm, _, wpc, wgc, _ = control.stability_margins(C * plant)
            if np.isfinite(pm) and wgc > p.omega[0]:
                assert mg["PM"][i] == pytest.approx(pm, abs=1e-7)
                assert mg["w_gc"][i] == pytest.approx(wgc, rel=1e-9)
                checked += 1
            if np.isfinite(gm) and p.omega[0] < wpc < p.omega[-1]:
                assert mg["GM"][i] == pytest.approx(gm, rel=1e-9)
                assert mg["w_pc"][i] == pytest.approx(wpc, rel=1e-9)
                checked += 1
    assert checked > 60


# ------------------------------------------------------------------ one design, a batch

@pytest.mark.parametrize("build", [
    lambda: pid_oscillator(objectives=tuple(REGISTRY)),
    lambda: lqr_foptd(objectives=tuple(REGISTRY)),
    lambda: problem(MOTOR, "pidf_tbc", tuple(REGISTRY)),
], ids=["sect42", "sect41", "motor-pidf_tbc"])
def test_a_single_design_is_its_row_of_a_batch(build):
    p = build()
    X = box_designs(p, 50, seed=3)
    F = p.evaluate(X)
    for i in range(0, 50, 7):
        np.testing.assert_array_equal(p.evaluate(X[i]), F[i:i + 1])
        np.testing.assert_array_equal(p.evaluate(list(X[i])), F[i:i + 1])


# ------------------------------------------------------------------ the building blocks

@pytest.mark.parametrize("structure", list(STRUCTURES))
def test_compiled_closed_loop_is_the_numpy_one(structure):
    p = problem(MOTOR, structure, EXACT)
    X = box_designs(p, 200, seed=11)
    ref = p.loops.closed_loop(X)  # controllers.controller_closed_loop
    Ab, Bb, Cb, _ = p.loops.loop_plant
    S = p.loops.n_states
    code = list(STRUCTURES).index(structure)
    for i in range(X.shape[0]):
        A, vec = np.zeros((S, S)), np.zeros((3, S))
        du = controllers_kernel.closed_loop(code, Ab, Bb, Cb, Cb @ Ab, p.filter_N, X[i], A,
                                            vec)
        np.testing.assert_allclose(A, ref.A[i], rtol=1e-15, atol=0)
        np.testing.assert_allclose(vec, np.stack([ref.B[i], ref.C[i], ref.Cu[i]]),
                                   rtol=1e-15, atol=1e-300)
        assert du == pytest.approx(ref.Du[i], rel=1e-15)


@pytest.mark.parametrize("order", [1, 2, 3, 4, 5, 6])
def test_polynomial_roots(order):
    rng = np.random.default_rng(order)
    re, im = np.zeros(8), np.zeros(8)
    work = np.zeros((3, 8))
    for _ in range(300):
        n_pairs = rng.integers(0, order // 2 + 1)
        a, b = -rng.uniform(0.01, 100, n_pairs), rng.uniform(0.01, 100, n_pairs)
        roots = np.r_[a + 1j * b, a - 1j * b, -rng.uniform(0.01, 100, order - 2 * n_pairs)]
        c = np.real(np.poly(roots))[::-1].copy()
        assert polyroots.roots(c, order, re, im, work)
        got = re[:order] + 1j * im[:order]
        # real roots exactly real, pairs exactly conjugate, + first
        pairs = np.flatnonzero(im[:order] > 0)
        np.testing.assert_array_equal(got[pairs + 1], np.conj(got[pairs]))
        # each root a root: small residual relative to the polynomial's scale there
        for z in got:
            scale = np.polyval(np.abs(c[::-1]), abs(z))
            assert abs(np.polyval(c[::-1], z)) <= 1e-12 * scale
        np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(roots), rtol=1e-6)
