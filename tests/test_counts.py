"""Where the paper's counts may come from: each ingredient checked on its own.

* the signed overshoot against python-control's sampled step responses;
* the count table's brute-force entries against an independent filter, and its SCM entries
  (read from the table) against SCM runs that evaluate the problem itself;
* what the cell map contributes: no map keeps the same cells as the dominance map always,
  and as the descent map in the first round; later the descent map keeps a subset whose
  extra cells are truly dominated on the fine grid.
"""

from __future__ import annotations

import control
import moocore
import numpy as np
import pytest
from conftest import brute_weakly_nondominated

from scmpaper.cellmapping.grid import CellGrid
from scmpaper.cellmapping.scm import solve
from scmpaper.paper import counts, lqr_foptd, pid_oscillator


def test_signed_overshoot_is_the_peak_of_a_fine_python_control_response():
    p = pid_oscillator(overshoot="signed")
    rng = np.random.default_rng(3)
    X = p.bounds[:, 0] + (p.bounds[:, 1] - p.bounds[:, 0]) * rng.random((40, 3))
    X[:20, 1] = 1.0 + 4.0 * rng.random(20)  # small k_i: many stay below the reference
    F = p.evaluate(X)
    clipped = pid_oscillator().evaluate(X)
    dt = 1e-3
    checked = 0
    for x, f, c in zip(X, F, clipped, strict=True):
        if not np.isfinite(f[1]):
            continue
        sys = p.closed_loop(x[None]).system(0)[0, 0]
        t = np.arange(0.0, p.t_final + dt / 2, dt)  # the whole horizon [0, T_ss]
        y = control.step_response(sys, t).outputs
        d2 = np.abs(np.diff(y, 2)).max() / dt**2
        sampled = y.max() - 1.0
        assert sampled - 1e-9 <= f[1] <= sampled + d2 * dt**2 / 8 + 1e-9
        assert c[1] == max(0.0, f[1])  # the clipped convention is the clip of the signed
        checked += int(f[1] < 0)
    assert checked >= 5  # the test saw designs that stay below the reference


def test_signed_overshoot_of_the_digital_loop_is_exact_at_the_samples():
    p = lqr_foptd(overshoot="signed")
    X = np.array([[1.0, 200.0, 0.0134], [3.0, 500.0, 0.011], [2.0, 300.0, 0.012]])
    F = p.evaluate(X)
    for x, f in zip(X, F, strict=True):
        loops = p.closed_loop(x[None])
        sys = control.ss(loops.A[0], loops.B[0][:, None], loops.C[0][None], 0.0, p.dt)
        y = control.step_response(sys, p.n_steps * p.dt).outputs
        np.testing.assert_allclose(f[1], y.max() - 1.0, atol=1e-12)


def weak_count_independently(F):
    """Weakly non-dominated count from moocore's Pareto filter and a strict comparison."""
    F = F[np.all(np.isfinite(F), axis=1)]
    P = F[moocore.is_nondominated(F, keep_weakly=True)]
    beaten = np.zeros(F.shape[0], dtype=bool)
    for lo in range(0, P.shape[0], 64):
        block = P[lo:lo + 64]
        beaten |= np.any(np.all(F[:, None, :] > block[None], axis=2), axis=1)
    return int(np.count_nonzero(~beaten))


def test_sect42_weak_signed_count_on_the_3x3x3_split():
    signed = pid_oscillator(overshoot="signed")
    tab = counts.tabulate(signed, (3, 3, 3))
    grid = CellGrid(signed.bounds, np.array(signed.divisions) * 3)
    F = signed.evaluate(grid.centres(grid.all_cells()))  # evaluated again, independently
    row, = counts.count_table(signed, {(3, 3, 3): tab}, dominances=("weak",),
                              overshoots=("signed",))
    assert row.brute_force == weak_count_independently(F)
    direct = solve(signed, refine=[(3, 3, 3)], dominance="weak", progress=False)
    assert row.scm == direct.n_pareto  # reading the table is evaluating the problem


def test_sect41_weak_clipped_count():
    signed = lqr_foptd(overshoot="signed")
    tab = counts.tabulate(signed)
    F = lqr_foptd().evaluate(tab.grid.centres(tab.grid.all_cells()))  # clipped, directly
    rows = counts.count_table(signed, {None: tab}, dominances=("weak",),
                              overshoots=("clipped",),
                              maps=(("descent", "centre"), ("descent", "trial")))
    assert {r.brute_force for r in rows} == {int(brute_weakly_nondominated(F).sum())}
    for r in rows:
        direct = solve(lqr_foptd(), cell_map=r.cell_map, step_rule=r.step_rule,
                       dominance="weak", progress=False)
        assert r.scm == direct.n_pareto


def test_count_table_needs_the_signed_problem_and_odd_splits():
    with pytest.raises(ValueError, match="signed"):
        counts.tabulate(lqr_foptd())
    with pytest.raises(ValueError, match="odd"):
        counts.tabulate(pid_oscillator(overshoot="signed"), (2, 2, 2))


def _random_problem(q: int, k: int, seed: int):
    r = np.random.default_rng(seed)
    A, c = r.normal(size=(k, q)), r.normal(size=(k, q))

    def f(X):
        return np.column_stack([np.sum((X - c[i]) ** 2, 1) + 0.3 * np.sin(3 * X @ A[i])
                                for i in range(k)])
    return f


@pytest.mark.parametrize("seed", range(12))
def test_what_the_cell_map_contributes(seed):
    q, k = 2 + seed % 2, 2 + seed % 3
    f, box = _random_problem(q, k, seed), [[-1.0, 1.0]] * q
    refine = [(3,) * q, (2,) * q]
    none = solve(f, box, (7,) * q, refine=refine, cell_map="none", progress=False)
    dominance = solve(f, box, (7,) * q, refine=refine, cell_map="dominance", progress=False)
    assert np.array_equal(dominance.cells, none.cells)  # the dominance map decides nothing
    first = solve(f, box, (7,) * q, cell_map="descent", progress=False)
    assert np.array_equal(first.cells, solve(f, box, (7,) * q, cell_map="none",
                                             progress=False).cells)
    descent = solve(f, box, (7,) * q, refine=refine, cell_map="descent", progress=False)
    assert np.all(np.isin(descent.cells, none.cells))
    extra = np.setdiff1d(none.cells, descent.cells)
    if extra.size:  # each was dropped for a dominating centre outside the refined set
        grid = none.grid
        F_all = f(grid.centres(grid.all_cells()))
        for cell in extra:
            fc = f(grid.centres([cell]))[0]
            assert np.any(np.all(F_all <= fc, axis=1) & np.any(F_all < fc, axis=1))
