"""Memory for every working set (issue 23): evaluate in chunks, settings within the budget.

``Problem.evaluate`` held the responses of a whole batch at once: 262,144 designs of the DC
motor of ``examples/dc_motor.toml`` grew past 23 GB. It now works through any batch in
chunks sized from its budget (:meth:`scmpaper.problems.Problem.evaluation_memory`), with
the values of one call; the problem file's limits of ``n_samples`` and ``cta_order`` are
what one design may hold within the budget. Peaks are measured in fresh subprocesses
(``VmHWM`` above the baseline after a warm-up) under an address-space limit, so that a
regression fails the test instead of pushing the shared machine to the OOM killer.
"""

from __future__ import annotations

import copy
import json
import resource
import subprocess
import sys

import numpy as np
import pytest

from scmpaper.app.problem_files import load_spec, spec_from_dict
from scmpaper.cellmapping.memory import MemoryBudgetError
from tests.app.test_cli import EXAMPLES

pytestmark = pytest.mark.skipif(not __import__("pathlib").Path("/proc/self/status").exists(),
                                reason="needs Linux /proc")
MiB = 2**20
#: The DC motor of examples/dc_motor.toml, as a dict to vary.
MOTOR = {"plant": {"num": [0.01], "den": [0.005, 0.06, 0.1001]},
         "controller": {"structure": "pidf", "filter_N": 100.0},
         "design": {"bounds": [[1.0, 200.0], [1.0, 300.0], [0.1, 10.0]],
                    "divisions": [10, 10, 8]},
         "objectives": {"names": ["ITAE", "M_p", "u_max", "phase_margin"], "t_final": 3.0}}

CHILD = r"""
import json, sys
import numpy as np
from scmpaper.app.problem_files import spec_from_dict
from scmpaper.cellmapping.memory import process_memory, reset_peak_memory
d, n, budget, backend = json.loads(sys.argv[1])
p = spec_from_dict(d, max_memory=budget).problem
p.backend = backend
X = p.bounds[:, 0] + np.random.default_rng(0).random((n, 3)) * np.ptp(p.bounds, axis=1)
p.evaluate(X[:1])
base = reset_peak_memory()
F = p.evaluate(X)
print(json.dumps({"peak": process_memory()["VmHWM"] - base, "rows": p.chunk_rows(),
                  "finite": int(np.isfinite(F).all(axis=1).sum())}))
"""


def _limit() -> None:  # the address space of the child: a regression fails, never the machine
    resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))


def measure(d: dict, n: int, budget: float, backend: str = "compiled") -> dict:
    """Evaluate `n` random designs of the box of `d` in a subprocess; its peak and chunk."""
    r = subprocess.run([sys.executable, "-c", CHILD, json.dumps([d, n, budget, backend])],
                       capture_output=True, text=True, preexec_fn=_limit, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_chunks_give_the_values_of_one_call():
    p = load_spec(EXAMPLES / "dc_motor.toml").problem
    X = p.bounds[:, 0] + np.random.default_rng(3).random((600, 3)) * np.ptp(p.bounds, axis=1)
    for backend in ("compiled", "numpy"):
        p.backend, p.max_memory = backend, float("inf")
        whole = p.evaluate(X)
        p.max_memory = 16 * MiB  # chunks of a few tens of designs
        assert 1 < p.chunk_rows() < 100
        assert np.array_equal(p.evaluate(X), whole, equal_nan=True), backend


@pytest.mark.slow
def test_a_million_designs_of_the_dc_motor_stay_within_the_budget():
    """10^6 designs in one call within 64 MiB (285 MiB in one piece before); the exact step
    objectives keep it to seconds (the file's own objectives, 1 ms a design: below)."""
    d = copy.deepcopy(MOTOR)
    d["objectives"]["names"] = ["t_p", "M_p", "e_IAE"]
    got = measure(d, 10**6, 64 * MiB)
    # the output (n, k) and the designs (n, q) are the call's own result and input
    result = 10**6 * 8 * (3 + 3)
    assert got["peak"] <= 64 * MiB + result, got["peak"] / MiB
    assert got["finite"] > 0.99 * 10**6


@pytest.mark.slow
def test_the_files_objectives_stay_within_the_budget():
    """The sampled responses (ITAE, u_max) of 3000 designs: 326 MiB before, 64 MiB here."""
    got = measure(MOTOR, 3000, 64 * MiB)
    assert got["peak"] <= 64 * MiB + 3000 * 8 * 7, got["peak"] / MiB
    assert got["rows"] < 3000


def test_the_issues_settings_are_chunked_or_refused_before_allocating():
    """n_samples = 10^6 tried 59.6 GiB on a 20^3 grid; cta_order = 200 tried 54.7 GiB."""
    d = copy.deepcopy(MOTOR)
    d["objectives"]["n_samples"] = 10**6
    p = spec_from_dict(d).problem  # one design: 72 MB; 1 GiB holds a chunk of 14
    need = p.evaluation_memory()
    assert need.fixed + p.chunk_rows() * need.per_design <= 2**30
    d = copy.deepcopy(MOTOR)
    d["plant"]["delay"], d["controller"]["cta_order"] = 0.05, 200
    d["objectives"]["names"] = ["t_p", "M_p", "e_IAE"]
    with pytest.raises(ValueError, match="controller.cta_order: evaluating one design .*204 "
                                         "states .* more than the budget"):
        spec_from_dict(d)
    # refused as fast as it is read: the CTA matrices were never built
    d["controller"]["cta_order"] = 10**7
    with pytest.raises(ValueError, match="controller.cta_order: .*10,000,00"):
        spec_from_dict(d)


def _largest(build, budget: float, start: int) -> int:
    """The largest value that `build(value)` turns into a file accepted within `budget`."""
    def ok(v: int) -> bool:
        try:
            spec_from_dict(build(v), max_memory=budget)
            return True
        except ValueError as exc:
            assert "memory" in str(exc), exc  # refused for its memory, nothing else
            return False

    lo, hi = start, start
    while ok(hi):
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


@pytest.mark.slow
def test_the_largest_n_samples_the_file_accepts_runs_within_the_budget():
    budget = 32 * MiB

    def with_samples(n):
        d = copy.deepcopy(MOTOR)
        d["objectives"]["names"] = ["ITAE", "M_p"]
        d["objectives"]["n_samples"] = n
        return d

    largest = _largest(with_samples, budget, 2401)
    assert largest > 10**4
    got = measure(with_samples(largest), 6, budget)
    assert got["rows"] >= 1 and got["peak"] <= budget, got["peak"] / MiB
    with pytest.raises(ValueError, match="objectives.n_samples: .* more than the budget"):
        spec_from_dict(with_samples(largest + 1), max_memory=budget)  # one more: refused


@pytest.mark.slow
def test_the_largest_cta_order_the_file_accepts_runs_within_the_budget():
    budget = 10 * MiB

    def with_order(n):
        d = copy.deepcopy(MOTOR)
        d["plant"]["delay"], d["controller"]["cta_order"] = 0.05, n
        d["objectives"].update(names=["t_p", "M_p", "e_IAE"], t_final=0.2)
        return d

    largest = _largest(with_order, budget, 1)
    assert 4 <= largest < 200
    got = measure(with_order(largest), 1, budget, backend="numpy")
    assert got["peak"] <= budget, got["peak"] / MiB


def test_a_dask_worker_without_room_for_a_block_is_refused_at_once():
    """Workers with memory_limit = 300 MB were killed by their nanny: KilledWorker."""
    from distributed import Client, LocalCluster

    from scmpaper.cellmapping.blocked import solve_blocked
    from scmpaper.evaluation.testproblems import segment_problem

    p = segment_problem()
    calls = []

    def fun(X):
        calls.append(X.shape[0])
        return p(X)

    # threads in this process: the worker's resident memory is pytest's, beyond 180 MB
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      memory_limit="300MB", dashboard_address=None) as cluster, \
            Client(cluster) as client:
        with pytest.raises(MemoryBudgetError, match="memory limit of 286 MiB, which its "
                                                    "baseline .* leaves no room"):
            solve_blocked(fun, p.bounds, (8, 8), client=client, progress=False)
    assert calls == [1]  # the probe only: no block ran


def test_on_workers_the_objectives_get_a_share_of_the_block_budget():
    """A problem's evaluation budget (1 GiB by default) did not count against a worker's
    memory limit: a block and its objectives could hold both."""
    from scmpaper.cellmapping import blocked

    p = load_spec(EXAMPLES / "dc_motor.toml").problem
    fun, rest = blocked._share_with_objectives(p.evaluate, 400 * MiB, 100_000)
    assert fun.__self__ is not p and fun.__self__.max_memory == 100 * MiB  # a copy
    assert rest == 300 * MiB and p.max_memory is None
    assert blocked._share_with_objectives(np.sin, 400 * MiB, 1000) == (np.sin, 400 * MiB)
    p.max_memory = 500 * MiB  # its own: kept, and larger than a worker's budget
    with pytest.raises(MemoryBudgetError, match="leaves no room for a block"):
        blocked._share_with_objectives(p.evaluate, 400 * MiB, 100_000)
    p.max_memory = None
    with pytest.raises(MemoryBudgetError, match="client: a worker's block budget"):
        blocked._share_with_objectives(p.evaluate, 1 * MiB, 1000)
