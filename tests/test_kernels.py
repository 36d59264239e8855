"""The compiled kernels against the numpy reference path (and, through it, the oracles).

The numpy path of every kernel is itself checked against python-control, scipy and closed
forms (tests/test_continuous.py, tests/test_digital.py, tests/test_cellmap.py, ...); here
the two implementations must give the same numbers: t_p, M_p and e_IAE to 1e-9 relative
(M_p relative to the peak value 1 + M_p, the quantity the kernels compute), the same
infinite verdicts, identical cell maps and identical non-dominance masks.
"""

import numpy as np
import pytest
from test_compiled_objectives import assert_same

from scmpaper.cellmapping.cellmap import descent_map
from scmpaper.cellmapping.grid import CellGrid
from scmpaper.cellmapping.pareto import nondominated
from scmpaper.control import continuous, kernels
from scmpaper.control.controllers import pid_closed_loop
from scmpaper.control.objectives import REGISTRY
from scmpaper.control.plants import oscillator
from scmpaper.evaluation.testproblems import triangle_problem
from scmpaper.paper import lqr_foptd, pid_oscillator


def assert_same_objectives(F_numpy, F_compiled, names=("t_p", "M_p", "e_IAE")):
    """test_compiled_objectives.assert_same with the exact family's names by default."""
    assert_same(F_numpy, F_compiled, names)


def box_designs(problem, n, seed):
    lo, hi = problem.bounds.T
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, problem.n_var))


# ------------------------------------------------------------------ the paper's problems

def test_sect42_pid_100k_random_designs():
    p = pid_oscillator()
    X = box_designs(p, 100_000, seed=42)
    loops = p.closed_loop(X)
    args = (loops.A, loops.B, loops.C, loops.D)
    F_numpy = continuous.step_objectives(*args, t_final=p.t_final, backend="numpy")
    F_compiled = continuous.step_objectives(*args, t_final=p.t_final, backend="compiled")
    assert_same_objectives(F_numpy, F_compiled)
    # and through the problem, whose default is the compiled backend
    np.testing.assert_array_equal(p.evaluate(X[:2000]), F_compiled[:2000])


def test_sect41_lqr_100k_random_designs():
    p = lqr_foptd()
    X = box_designs(p, 100_000, seed=41)
    p.backend = "numpy"
    F_numpy = p.evaluate(X)
    p.backend = "compiled"
    F_compiled = p.evaluate(X)
    assert_same_objectives(F_numpy, F_compiled)
    # the kernel's gains are the numpy path's (the predictor of lqr.dlqr)
    _, K, ok = p.loops.compiled(X[:500], p.objective_names)
    assert ok.all()
    np.testing.assert_allclose(K, p.gains(X[:500]), rtol=1e-12, atol=1e-12)


def test_lqr_every_objective_compiled_as_numpy():
    p = lqr_foptd(objectives=tuple(REGISTRY))
    X = box_designs(p, 400, seed=3)
    F = p.evaluate(X)
    p.backend = "numpy"
    assert_same_objectives(p.evaluate(X), F, p.objective_names)


# ------------------------------------------------------------------------ hard cases

class Batch:
    def __init__(self, A, B, C, D):
        self.A, self.B, self.C, self.D = (np.asarray(M, dtype=float) for M in (A, B, C, D))


def both(batch, t_final=20.0, reference=1.0):
    args = (batch.A, batch.B, batch.C, batch.D)
    return [continuous.step_objectives(*args, t_final=t_final, reference=reference,
                                       backend=b) for b in ("numpy", "compiled")]


def companion(poles, zero_gain=1.0):
    """Loops with the given poles (rows), unit DC gain: y = p(0) / p(s) r."""
    A, B, C = [], [], []
    for row in poles:
        c = np.real(np.poly(row))
        s = len(row)
        M = np.zeros((s, s))
        M[:-1, 1:] = np.eye(s - 1)
        M[-1] = -c[1:][::-1]
        A.append(M)
        B.append(np.r_[np.zeros(s - 1), 1.0])
        C.append(np.r_[c[-1] * zero_gain, np.zeros(s - 1)])
    return Batch(A, B, C, np.zeros(len(poles)))


def test_nearly_defective_loops():
    # repeated and nearly repeated poles, from cond ~1e2 (the kernel's) to exactly defective
    # (the numpy path's matrix exponential, reached by the kernel's hand-over)
    rows = [[-1.0, -1.0 + d, -3.0] for d in (1e-1, 1e-3, 1e-5, 1e-7, 0.0)]
    rows += [[-2.0 + 3j, -2.0 - 3j, -2.0 + d] for d in (1e-2, 1e-6, 0.0)]
    Fn, Fc = both(companion(rows))
    assert np.all(np.isfinite(Fn))
    assert_same_objectives(Fn, Fc)


def test_marginally_stable_loops_get_the_same_verdict():
    # Re lambda at -2e-9 (unstable by the 1e-9 rule: |lambda| ~ 3), at -5e-9 (stable by the
    # rule, an undamped ripple of small amplitude), at 0 and +1e-3; a slow pole at -0.04
    # settles just within T = 20 s
    rows = [[-2e-9 + 3j, -2e-9 - 3j, -1.0], [-5e-9 + 3j, -5e-9 - 3j, -1.0],
            [0.0, -1.0, -2.0], [1e-3, -1.0, -2.0], [-0.04, -1.0 + 2j, -1.0 - 2j]]
    Fn, Fc = both(companion(rows))
    assert np.all(np.isinf(Fn[[0, 2, 3]])) and np.all(np.isfinite(Fn[[1, 4]]))
    assert_same_objectives(Fn, Fc)


def test_creeping_responses_peak_at_t_final():
    # slow real poles: the response creeps up and is largest at T_ss itself
    rows = [[-0.1, -5.0, -8.0], [-0.2, -0.3, -9.0], [-0.05, -4.0 + 1j, -4.0 - 1j]]
    Fn, Fc = both(companion(rows))
    assert np.all(Fn[:, 0] == 20.0) and np.all(Fc[:, 0] == 20.0)
    assert np.all(Fn[:, 1] == 0.0) and np.all(Fc[:, 1] == 0.0)
    assert_same_objectives(Fn, Fc)


def test_responses_that_never_cross_the_reference():
    # overdamped: y < r throughout, no zero crossing of the error; and a gain of 0.9
    rows = [[-1.0, -2.0, -3.0], [-0.5, -6.0, -7.0], [-0.5, -4.0 + 1j, -4.0 - 1j]]
    Fn, Fc = both(companion(rows))
    assert np.all(Fn[:, 1] == 0.0)
    assert_same_objectives(Fn, Fc)
    Fn, Fc = both(companion(rows, zero_gain=0.9))
    assert_same_objectives(Fn, Fc)


def test_fourth_to_sixth_order_and_negative_reference():
    rng = np.random.default_rng(6)
    rows = []
    for s in (4, 5, 6):
        for _ in range(30):
            re = -rng.uniform(0.2, 6.0, s // 2)
            im = rng.uniform(0.0, 8.0, s // 2)
            r = [x for a, b in zip(re, im, strict=True) for x in (a + 1j * b, a - 1j * b)]
            rows.append(r + ([-rng.uniform(0.3, 5.0)] if s % 2 else []))
    for s in (4, 5, 6):
        batch = companion([r for r in rows if len(r) == s])
        Fn, Fc = both(batch, reference=-2.0)
        assert np.isfinite(Fn).all(axis=1).mean() > 0.8
        assert_same_objectives(Fn, Fc)


def test_larger_loops_use_the_numpy_path():
    rows = [list(-np.arange(1.0, 9.0))]  # order 8 > S_MAX
    Fn, Fc = both(companion(rows))
    np.testing.assert_array_equal(Fn, Fc)


def test_threads_do_not_change_the_numbers():
    loops = pid_closed_loop(oscillator(), box_designs(pid_oscillator(), 20_000, seed=7))
    args = (loops.A, loops.B, loops.C, loops.D)
    try:
        kernels.set_threads(1)
        one = continuous.step_objectives(*args, t_final=20.0)
        kernels.set_threads(2)
        assert kernels.threads() == 2
        two = continuous.step_objectives(*args, t_final=20.0)
    finally:
        kernels.set_threads(None)
    np.testing.assert_array_equal(one, two)


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True])
def test_set_threads_rejects_bad_counts(bad):
    with pytest.raises(ValueError, match="n must be"):
        kernels.set_threads(bad)


def test_bad_backend_is_named():
    loops = pid_closed_loop(oscillator(), np.array([[30.0, 10.0, 1.5]]))
    with pytest.raises(ValueError, match="backend must be one of"):
        continuous.step_objectives(loops.A, loops.B, loops.C, loops.D, t_final=20.0,
                                   backend="gpu")
    with pytest.raises(ValueError, match="backend must be one of"):
        pid_oscillator(backend="fortran")


def test_warm_up_reports_each_kernel():
    times = kernels.warm_up()
    assert set(times) == {"continuous.step_objectives", "continuous.sampled_step_objectives",
                          "pid_loops.objectives", "lqr_delay.objectives"}
    assert all(t >= 0 for t in times.values())


# ------------------------------------------------------------------------ the cell map

@pytest.fixture(scope="module")
def triangle():
    p = triangle_problem()
    g = CellGrid(p.bounds, (30, 30, 30))
    cells = g.all_cells()
    return p, g, cells, p(g.centres(cells))


@pytest.mark.parametrize("opts", [{}, {"metric": "physical"}, {"boundary": "sink"},
                                  {"max_step": 4.0}, {"max_step": 3.0, "boundary": "sink"}])
def test_descent_map_is_the_same_map(triangle, opts):
    _, g, cells, F = triangle
    a = descent_map(g, cells, F, backend="numpy", **opts)
    b = descent_map(g, cells, F, backend="compiled", **opts)
    np.testing.assert_array_equal(a, b)


def test_descent_map_on_a_subset_with_values_outside_and_infinite_cells(triangle):
    p, g, cells, F = triangle
    rng = np.random.default_rng(0)
    sub = np.sort(rng.choice(cells, cells.size // 3, replace=False))
    Fs = F[sub].copy()
    Fs[rng.random(sub.size) < 0.05] = np.inf  # failed evaluations map to the sink

    class Outside:
        def centres(self, c):
            return p(g.centres(c))

    for opts in ({}, {"values": Outside()}, {"values": Outside(), "max_step": 4.0}):
        a = descent_map(g, sub, Fs, backend="numpy", **opts)
        b = descent_map(g, sub, Fs, backend="compiled", **opts)
        np.testing.assert_array_equal(a, b)


def test_descent_map_two_objectives_in_the_plane():
    a, b = np.array([0.2, 0.3]), np.array([0.8, 0.7])
    g = CellGrid([[0.0, 1.0], [0.0, 1.0]], (40, 40))
    X = g.centres(g.all_cells())
    F = np.column_stack([((X - a) ** 2).sum(1), ((X - b) ** 2).sum(1)])
    np.testing.assert_array_equal(descent_map(g, g.all_cells(), F, backend="numpy"),
                                  descent_map(g, g.all_cells(), F, backend="compiled"))


def test_nondominated_masks_are_identical():
    rng = np.random.default_rng(1)
    for k in (2, 3):
        F = rng.random((30_000, k))
        F[::5] = np.round(F[::5], 2)  # ties in every objective
        F[::11] = F[1::11][: F[::11].shape[0]]  # duplicates
        F[rng.random(F.shape[0]) < 0.01, 0] = np.inf
        np.testing.assert_array_equal(nondominated(F, backend="numpy"),
                                      nondominated(F, backend="compiled"))
    # a front that is entirely non-dominated (the sphere octant)
    X = np.abs(rng.normal(size=(20_000, 3)))
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    assert nondominated(X, backend="compiled").all()


def test_bad_method_backend_is_named(triangle):
    _, g, cells, F = triangle
    with pytest.raises(ValueError, match="backend must be one of"):
        descent_map(g, cells, F, backend="gpu")
    with pytest.raises(ValueError, match="backend must be one of"):
        nondominated(F, backend="cuda")
    with pytest.raises(ValueError, match="backend must be one of"):
        nondominated(F[:0], backend="cuda")  # before any early return
