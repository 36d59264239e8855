"""Input the engine must refuse, and failures it must count, before any long computation."""

from __future__ import annotations

import os

import control
import numpy as np
import pytest

from scmpaper import _files
from scmpaper.cellmapping.memory import MemoryBudgetError, round_bytes
from scmpaper.cellmapping.scm import solve
from scmpaper.control.continuous import modal
from scmpaper.evaluation.groundtruth import brute_force
from scmpaper.evaluation.testproblems import segment_problem
from scmpaper.paper import lqr_foptd, pid_oscillator
from scmpaper.problems import pid_problem
from scmpaper.show.views import copy_plotlyjs

BOX = [[0.0, 1.0], [0.0, 1.0]]


def never(X):
    raise AssertionError("the objectives must not be called")


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"divisions": 1e20}, "divisions must be a whole number"),
    ({"divisions": (2**31, 2**31, 2**31)}, "more than 2\\^62"),
    ({"max_step": "2"}, "max_step must be a number"),
    ({"max_step": True}, "max_step must be a number"),
    ({"bounds": [[-1e308, 1e308], [0.0, 1.0]]}, "too wide"),
    ({"refine": (7, 7)}, "flat sequence"),
    ({"refine": "22"}, "sequence of rounds"),
    ({"refine": [(2, 2)], "divisions": (1000, 1000), "max_memory": 2**20}, "memory"),
    ({"max_memory": -1}, "max_memory must be > 0"),
])
def test_bad_input_is_refused_before_any_evaluation(kwargs, match):
    args = {"bounds": BOX, "divisions": (4, 4), "progress": False, **kwargs}
    if len(np.shape(args["divisions"])) == 1 and len(args["divisions"]) == 3:
        args["bounds"] = [[0.0, 1.0]] * 3
    if match == "memory":  # the memory check comes after one probe of the shape
        calls = []
        with pytest.raises(MemoryBudgetError, match=match):
            solve(lambda X: calls.append(X) or X ** 2, **args)
        assert sum(len(x) for x in calls) == 1
        return
    with pytest.raises(ValueError, match=match):
        solve(never, **args)


def test_a_refinement_that_cannot_fit_is_refused_before_subdividing():
    # round 0 (400 cells) fits, and so would one kept cell's 100 subcells; the kept cells'
    # subcells (about 20 cells x 100) do not, which is known only after round 0
    p = segment_problem()
    budget = round_bytes(400, 2, 2) + 10**4
    with pytest.raises(MemoryBudgetError, match="round 1 of the cell mapping, [0-9,]+ cells"):
        solve(p, p.bounds, (20, 20), refine=[(10, 10)], progress=False, max_memory=budget)
    assert solve(p, p.bounds, (20, 20), refine=[(10, 10)], progress=False,
                 max_memory=100 * budget).n_pareto > 0


def test_brute_force_checks_its_memory_after_one_probe():
    calls = []
    with pytest.raises(MemoryBudgetError, match="brute force over 1,000,000 centres"):
        brute_force(lambda X: calls.append(len(X)) or X ** 2, BOX, (1000, 1000),
                    max_memory=2**20)
    assert calls == [1]


def test_minus_infinity_is_not_an_objective_value():
    def f(X):
        F = X ** 2
        F[X[:, 0] > 0.5, 1] = -np.inf
        return F

    with pytest.raises(ValueError, match="bounded below"):
        solve(f, BOX, (6, 6), progress=False)
    with pytest.raises(ValueError, match="bounded below"):
        brute_force(f, BOX, (6, 6))


def _failing(real, marker: float):
    """`real` (eig or eigvals), made to fail as LAPACK does on matrices with A[1, 0] = marker."""
    def wrapped(A):
        if np.any(np.isclose(np.asarray(A)[..., 1, 0], marker)):
            raise np.linalg.LinAlgError("Eigenvalues did not converge")
        return real(A)
    return wrapped


def test_failed_linear_algebra_is_counted_and_named(monkeypatch):
    # the closed loop of k_p = 30 for the oscillator has A[1, 0] = -25 - 25 k_p = -775
    for name in ("eig", "eigvals"):
        monkeypatch.setattr(np.linalg, name, _failing(getattr(np.linalg, name), -775.0))
    p = pid_oscillator(backend="numpy")  # the compiled kernel finds its roots in closed form
    F = p.evaluate([[30.0, 5.0, 1.5], [20.0, 5.0, 1.5]])
    assert np.all(np.isnan(F[0])) and np.all(np.isfinite(F[1]))  # one lost row, not the batch
    assert np.all(np.isnan(modal.eigenvalues(p.closed_loop(np.array([[30.0, 5.0, 1.5]])).A)))
    r = solve(p, bounds=[[29.0, 31.0], [4.0, 6.0], [1.4, 1.6]], divisions=(1, 1, 1),
              refine=[], progress=False)
    assert r.n_nan == 1 and np.allclose(r.nan_designs, [[30.0, 5.0, 1.5]])


def test_a_riccati_that_fails_gives_a_nan_design(monkeypatch):
    from scmpaper.control import lqr

    real = lqr.dlqr

    def dlqr(*args, **kwargs):
        K = real(*args, **kwargs)
        K[0] = np.nan  # the first design's iteration "did not converge"
        return K

    monkeypatch.setattr(lqr, "dlqr", dlqr)
    F = lqr_foptd(backend="numpy").evaluate([[2.0, 300.0, 0.012], [2.5, 300.0, 0.012]])
    assert np.all(np.isnan(F[0])) and np.all(np.isfinite(F[1]))


def test_a_zero_plant_is_named():
    with pytest.raises(ValueError, match="non-zero transfer function"):
        pid_problem(control.tf([0], [1, 1]), [[1, 2], [1, 2]], (3, 3), controller="pi",
                    t_final=5.0)


def test_too_few_samples_for_the_horizon():
    plant = control.tf([1], [1, 1])
    with pytest.raises(ValueError, match="n_samples must be at least 101"):
        pid_problem(plant, [[1, 2], [1, 2]], (3, 3), controller="pi", t_final=5.0,
                    objectives=("ITAE", "M_p"), n_samples=3)
    with pytest.raises(MemoryBudgetError, match="n_samples: evaluating one design .*1,000,000,"):
        pid_problem(plant, [[1, 2], [1, 2]], (3, 3), controller="pi", t_final=5.0,
                    objectives=("ITAE", "M_p"), n_samples=10**9)


@pytest.mark.parametrize("writer", ["write", "copy"])
def test_a_failed_write_leaves_no_temporary_file(tmp_path, monkeypatch, writer):
    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        if writer == "write":
            _files.atomic_write(tmp_path / "a.txt", "data")
        else:
            copy_plotlyjs(tmp_path / "plotly.min.js")
    assert os.listdir(tmp_path) == []
