"""Robust objectives over a plant family: the semantics, against python-control."""

import pickle

import control
import numpy as np
import pytest

import scmpaper as scm
from scmpaper.control.plants import oscillator
from scmpaper.paper.printed import SECT42
from scmpaper.problems import FamilyProblem, builders, family_problem, plant_family

BOUNDS, DIVISIONS = SECT42["bounds"], SECT42["divisions"]


def _designs(n, seed=0):
    rng = np.random.default_rng(seed)
    b = np.asarray(BOUNDS)
    return rng.uniform(b[:, 0], b[:, 1], (n, 3))


@pytest.fixture(scope="module")
def family():
    return plant_family(oscillator, {"omega_n": (4.5, 5.5), "zeta": (0.005, 0.02)}, 3,
                        nominal={"omega_n": 5.0, "zeta": 0.01})


# ------------------------------------------------------------------- plant_family

def test_plant_family_grid_puts_the_nominal_first(family):
    assert len(family) == 10 and family.parameter_names == ("omega_n", "zeta")
    assert family.parameters[0].tolist() == [5.0, 0.01]
    grid = {tuple(r) for r in family.parameters[1:]}
    assert grid == {(w, z) for w in (4.5, 5.0, 5.5) for z in (0.005, 0.0125, 0.02)}
    A = np.asarray(control.ss(family.plants[3]).A)
    w, z = family.parameters[3]
    assert np.allclose(A, [[0, 1], [-w * w, -2 * z * w]])
    on_grid = plant_family(oscillator, {"zeta": (0.005, 0.02)}, 3)  # nominal = middle
    assert on_grid.parameters[:, 0].tolist() == [0.0125, 0.005, 0.02]


def test_plant_family_samplings_and_delays():
    def delayed(tau):
        return control.tf([1.0], [1.0, 1.0]), tau

    for sampling in ("random", "lhs"):
        f = plant_family(delayed, {"tau": (0.4, 0.6)}, 8, sampling=sampling, seed=3)
        assert len(f) == 9 and np.all((f.delays >= 0.4) & (f.delays <= 0.6))
        assert np.array_equal(f.delays, f.parameters[:, 0])
    lhs = plant_family(delayed, {"tau": (0.4, 0.6)}, 8, sampling="lhs", seed=3)
    bins = np.floor((lhs.parameters[1:, 0] - 0.4) / 0.2 * 8).astype(int)
    assert sorted(bins.tolist()) == list(range(8))  # one sample per stratum


@pytest.mark.parametrize("kwargs, match", [
    (dict(ranges={}, n=3), "at least one uncertain parameter"),
    (dict(ranges={"zeta": (0.02, 0.005)}, n=3), "lo <= hi"),
    (dict(ranges={"zeta": (0.005, 0.02)}, n=3, nominal={"zeta": 0.5}), "outside"),
    (dict(ranges={"zeta": (0.005, 0.02)}, n=3, nominal={"wn": 5}), "unknown parameter"),
    (dict(ranges={"zeta": (0.005, 0.02)}, n=3, sampling="sobol"), "sampling"),
    (dict(ranges={"zeta": (0.005, 0.02)}, n=0), "n"),
])
def test_plant_family_refuses_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        plant_family(oscillator, **kwargs)


def test_plant_family_names_a_bad_member():
    def builder(k):
        return control.tf([1.0, 0.0, 0.0], [1.0, k]) if k > 1.5 else control.tf([1.0], [1, k])

    with pytest.raises(ValueError, match=r"member 1 \(k=2\): must be strictly proper"):
        plant_family(builder, {"k": (1.0, 2.0)}, 2, nominal={"k": 1.0})


# ------------------------------------------------------------------- semantics

def test_a_family_of_one_is_the_nominal_problem():
    X = _designs(2000)
    for objectives in (("t_p", "M_p", "e_IAE"), ("ISE", "u_max", "phase_margin", "M_s")):
        nominal = scm.pid_problem(oscillator(), BOUNDS, DIVISIONS, objectives=objectives)
        one = scm.pid_problem(plants=[oscillator()], bounds=BOUNDS, divisions=DIVISIONS,
                              objectives=objectives)
        assert isinstance(one, FamilyProblem)
        assert np.array_equal(one.evaluate(X), nominal.evaluate(X), equal_nan=True)
    # with a delay (CTA states) and another controller structure
    plant = control.tf([1.0], [1.0, 1.0])
    nominal = scm.pid_problem(plant, [[0.1, 3], [0.1, 3]], (5, 5), controller="pi",
                              delay=0.5, objectives=("e_IAE", "M_s"))
    one = family_problem([(plant, 0.5)], [[0.1, 3], [0.1, 3]], (5, 5), controller="pi",
                         objectives=("e_IAE", "M_s"))
    Y = np.random.default_rng(1).uniform(0.1, 3, (300, 2))
    assert np.array_equal(one.evaluate(Y), nominal.evaluate(Y), equal_nan=True)


@pytest.mark.parametrize("objectives", [("t_p", "M_p", "e_IAE"),
                                        ("ITAE", "phase_margin", "gain_margin", "M_s")])
def test_stacked_members_equal_each_member_alone(family, objectives):
    X = _designs(600, seed=2)
    p = family_problem(family, BOUNDS, DIVISIONS, objectives=objectives)
    F = p.evaluate_members(X).F
    for j, plant in enumerate(family.plants):
        alone = scm.pid_problem(plant, BOUNDS, DIVISIONS, objectives=objectives).evaluate(X)
        assert np.array_equal(F[:, j], alone, equal_nan=True)


def test_adding_a_member_never_improves_a_worst_case_objective(family):
    X = _designs(800, seed=3)
    names = ("t_p", "M_p", "e_IAE", "phase_margin")
    Fs = family_problem(family.plants[:4], BOUNDS, DIVISIONS, objectives=names).evaluate(X)
    for j in range(4, len(family)):
        Fl = family_problem(family.plants[:j + 1], BOUNDS, DIVISIONS,
                            objectives=names).evaluate(X)
        assert np.all(Fl >= Fs)
        Fs = Fl


def _python_control_objectives(plant, x, t):
    """e_IAE and M_p of law (24) on `plant` from python-control's closed loop, sampled."""
    kp, ki, kd = x
    P = control.ss2tf(plant)
    s = control.tf("s")
    # y / r = P (kp s + ki) / (s + P (kd s^2 + kp s + ki)), the derivative on the output
    T = control.minreal(P * (kp * s + ki) / (s + P * (kd * s * s + kp * s + ki)),
                        verbose=False)
    y = control.step_response(T, t).outputs
    return np.array([np.trapezoid(np.abs(1 - y), t), max(0.0, y.max() - 1.0)])


def test_worst_member_is_the_one_python_control_finds_worst(family):
    p = family_problem(family, BOUNDS, DIVISIONS)
    t = np.linspace(0.0, SECT42["t_final"], 10001)  # python-control steps in Python
    X = _designs(10, seed=4)
    M = p.evaluate_members(X)
    tol = 3e-5  # python-control's sampled e_IAE and M_p agree with the exact ones to this
    decided = 0
    for i, x in enumerate(X):
        pc = np.array([_python_control_objectives(pl, x, t) for pl in family.plants])
        for c, col in ((0, 2), (1, 1)):  # e_IAE, M_p
            ours = M.worst[i, col]
            # by python-control's numbers, the member we report is the worst one ...
            assert pc[ours, c] >= pc[:, c].max() - tol
            assert M.aggregate[i, col] == pytest.approx(pc[:, c].max(), abs=tol)
            # ... and exactly its argmax where the two worst members are apart
            second, first = np.sort(pc[:, c])[-2:]
            if first - second > 4 * tol:
                assert ours == int(np.argmax(pc[:, c]))
                decided += 1
    assert decided >= 10


def test_an_unstable_member_makes_the_design_infeasible():
    # the nominal oscillator and one with an unmodelled input delay of 50 ms (CTA states:
    # a closed loop of another size, so the members go in two stacked batches)
    nominal = scm.pid_problem(oscillator(), BOUNDS, DIVISIONS)
    p = family_problem([oscillator(), (oscillator(), 0.05)], BOUNDS, DIVISIONS)
    X = _designs(400, seed=5)
    F_nom, M = nominal.evaluate(X), p.evaluate_members(X)
    unstable = np.isinf(M.F[:, 1]).all(axis=1)
    assert unstable.any() and np.isfinite(F_nom[unstable]).all()
    assert np.all(np.isinf(M.aggregate[unstable]))
    assert np.all(M.worst[unstable] == 1)
    # python-control agrees: with the delay as a Pade approximant of order 8, the closed
    # loop's characteristic polynomial s den + num (kd s^2 + kp s + ki) has a root with
    # Re > 0 exactly for the designs found unstable
    G = control.ss2tf(oscillator()) * control.tf(*control.pade(0.05, 8))
    num, den = G.num[0][0], G.den[0][0]
    for rows, sign in ((X[unstable][:5], 1), (X[~unstable][:5], -1)):
        for kp, ki, kd in rows:
            char = np.polyadd(np.polymul(den, [1.0, 0.0]), np.polymul(num, [kd, kp, ki]))
            assert sign * np.max(np.roots(char).real) > 0
    res = scm.solve(p, refine=[], progress=False)
    assert np.all(np.isfinite(p.evaluate_members(res.pareto_set).F))


def test_mean_and_quantile_aggregates(family):
    X = _designs(500, seed=6)
    worst = family_problem(family, BOUNDS, DIVISIONS)
    F = worst.evaluate_members(X).F
    finite = np.isfinite(F).all(axis=(1, 2))
    mean = family_problem(family, BOUNDS, DIVISIONS, aggregate="mean").evaluate(X)
    assert np.allclose(mean[finite], F[finite].mean(axis=1))
    q = family_problem(family, BOUNDS, DIVISIONS, aggregate="quantile", level=0.8)
    Q = q.evaluate(X)
    # a chance constraint: at least 80 % of the members meet the value, not fewer
    frac = (F[finite] <= Q[finite][:, None, :]).mean(axis=1)
    assert np.all(frac >= 0.8)
    below = (F[finite] < Q[finite][:, None, :]).mean(axis=1)
    assert np.all(below < 0.8)
    assert np.all(np.isinf(Q[~finite])) and np.all(np.isinf(mean[~finite]))


# ------------------------------------------------------------------- bad input

@pytest.mark.parametrize("bad, match", [
    (control.tf([1.0, 0.0, 0.0], [1.0, 1.0]), r"plants\[2\]: must be strictly proper"),
    (control.tf([[[1.0]], [[1.0]]], [[[1.0, 1.0]], [[1.0, 2.0]]]), r"plants\[2\]: must be SISO"),
    (control.tf([1.0], [1.0, 0.5], 0.1), r"plants\[2\]: must be continuous-time"),
    (control.ss([[0.0]], [[1.0]], [[1.0]], [[1.0]]), r"plants\[2\]: must be strictly proper"),
    ("not a plant", r"plants\[2\]: must be a python-control"),
])
def test_a_bad_member_is_refused_before_any_evaluation(monkeypatch, bad, match):
    built = []
    real = builders.pid_problem
    monkeypatch.setattr(builders, "pid_problem", lambda *a, **k: built.append(1) or real(*a, **k))
    with pytest.raises(ValueError, match=match):
        scm.pid_problem(plants=[oscillator(), oscillator(2.0), bad], bounds=BOUNDS,
                        divisions=DIVISIONS)
    assert built == []  # not one member's problem was made, let alone evaluated


def test_family_problem_refuses_bad_options():
    with pytest.raises(ValueError, match="aggregate"):
        family_problem([oscillator()], BOUNDS, DIVISIONS, aggregate="max")
    with pytest.raises(ValueError, match="level must be in"):
        family_problem([oscillator()], BOUNDS, DIVISIONS, aggregate="quantile", level=1.5)
    with pytest.raises(ValueError, match="at least one plant"):
        family_problem([], BOUNDS, DIVISIONS)
    with pytest.raises(ValueError, match="plant or plants, not both"):
        scm.pid_problem(oscillator(), BOUNDS, DIVISIONS, plants=[oscillator()])
    with pytest.raises(ValueError, match=r"plants\[0\]: .*relative degree >= 2"):
        family_problem([control.tf([1.0], [1.0, 1.0])], BOUNDS, DIVISIONS)


def test_family_problem_pickles_and_reads_as_its_nominal(family):
    p = family_problem(family, BOUNDS, DIVISIONS, refine=(SECT42["refine"],))
    q = pickle.loads(pickle.dumps(p))
    X = _designs(50, seed=7)
    assert np.array_equal(q.evaluate(X), p.evaluate(X))
    assert (q.controller, q.t_final, q.refine) == ("pid", SECT42["t_final"],
                                                   (SECT42["refine"],))
    r = p.member_responses(X[0])
    assert r.y.shape[0] == len(family) and np.allclose(r.y[0], p.response(X[0]).y)


def test_a_family_evaluates_in_chunks_within_its_memory_budget(family, monkeypatch):
    """Chunks of designs (members stacked in each) give the values of one call."""
    X = _designs(60, seed=3)
    whole = family_problem(family, BOUNDS, DIVISIONS, max_memory=float("inf"))
    small = family_problem(family, BOUNDS, DIVISIONS, max_memory=float("inf"))
    sizes = []
    real = FamilyProblem._stacked

    def spy(self, group, Xc):
        sizes.append(Xc.shape[0])
        return real(self, group, Xc)

    monkeypatch.setattr(FamilyProblem, "_stacked", spy)
    for m in small.members:  # a member's budget of 25 designs: 2 designs a stacked chunk
        monkeypatch.setattr(m, "chunk_rows", lambda: 25)
    F = small.evaluate_members(X)
    assert max(sizes) == 25 // len(family) and sum(sizes) == 60 * len(small._groups)
    sizes.clear()
    G = whole.evaluate_members(X)
    assert sizes == [60] * len(whole._groups)
    np.testing.assert_array_equal(F.aggregate, G.aggregate)
    np.testing.assert_array_equal(F.worst, G.worst)
