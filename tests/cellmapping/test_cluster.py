"""solve_blocked on a dask.distributed LocalCluster of worker processes: the same answer as
solve(), through faults (a worker killed by its pid), errors, Ctrl-C, and within the memory
budget of each worker (its peak resident memory, measured by the kernel)."""

import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from scmpaper.cellmapping.blocked import solve_blocked
from scmpaper.cellmapping.memory import process_memory, reset_peak_memory, round_bytes
from scmpaper.cellmapping.scm import solve
from scmpaper.evaluation.testproblems import triangle_problem

distributed = pytest.importorskip("distributed")
cloudpickle = pytest.importorskip("cloudpickle")
cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests/

# every test shares the module's LocalCluster (10 s to start) and runs blocks on it
pytestmark = pytest.mark.slow

TRIANGLE = triangle_problem()


class Slow:
    """The triangle problem, `pause` seconds per call: rounds that last long enough to hit."""

    def __init__(self, pause):
        self.pause = pause

    def __call__(self, X):
        time.sleep(self.pause)
        return TRIANGLE.evaluate(X)


class FailsAbove:
    """The triangle problem, raising for designs with x1 > 1.2."""

    def __call__(self, X):
        if np.any(X[:, 0] > 1.2):  # cells 16-19 of 20 on [-2, 2]
            raise FloatingPointError(f"cannot evaluate x1 = {X[:, 0].max():.3f}")
        return TRIANGLE.evaluate(X)


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  memory_limit="4GiB") as cluster, \
            distributed.Client(cluster) as c:
        yield c


def _executing(dask_worker):
    return len(dask_worker.state.executing | dask_worker.state.long_running)


def _tasks(dask_scheduler):
    return [str(k) for k in dask_scheduler.tasks]


def _idle(client):
    """Nothing executing on any worker now, and the scheduler forgets the run's tasks (its
    client's releases arrive asynchronously, within moments)."""
    if any(client.run(_executing).values()):
        return False
    deadline = time.monotonic() + 5.0
    while client.run_on_scheduler(_tasks) and time.monotonic() < deadline:
        time.sleep(0.05)
    return not client.run_on_scheduler(_tasks)


def _same(a, b):
    np.testing.assert_array_equal(b.cells, a.cells)
    np.testing.assert_array_equal(b.pareto_front, a.pareto_front)
    np.testing.assert_array_equal(b.pareto_set, a.pareto_set)
    assert [(r.n_cells, r.n_candidates, r.n_pareto) for r in b.rounds] == \
        [(r.n_cells, r.n_candidates, r.n_pareto) for r in a.rounds]


def test_the_cluster_gives_the_in_memory_result(client):
    whole = solve(TRIANGLE, TRIANGLE.bounds, (20, 18, 16), refine=[(3, 3, 3)], progress=False)
    parts = solve_blocked(TRIANGLE, TRIANGLE.bounds, (20, 18, 16), refine=[(3, 3, 3)],
                          client=client, progress=False, max_memory=2e6, min_blocks=8)
    _same(whole, parts)
    serial = solve_blocked(TRIANGLE, TRIANGLE.bounds, (20, 18, 16), refine=[(3, 3, 3)],
                           progress=False, max_memory=2e6, min_blocks=8)
    assert parts.n_evaluations == serial.n_evaluations  # the same blocks, each counted once
    assert _idle(client)


def test_a_scheduler_address_is_a_cluster_too(client):
    address = client.scheduler.address
    parts = solve_blocked(TRIANGLE, TRIANGLE.bounds, (9, 9, 9), client=address, progress=False)
    whole = solve(TRIANGLE, TRIANGLE.bounds, (9, 9, 9), progress=False)
    _same(whole, parts)


def test_a_failing_block_fails_the_run_naming_it_and_leaves_nothing(client, tmp_path):
    out = tmp_path / "result.json"
    with pytest.raises(FloatingPointError, match="cannot evaluate x1") as err:
        solve_blocked(FailsAbove(), TRIANGLE.bounds, (20, 20, 20), client=client,
                      block_shape=(5, 20, 20), progress=False, out=out)
    notes = err.value.__notes__
    assert any("round 0, block 3 (cells 15:20 x 0:20 x 0:20" in n for n in notes), notes
    assert list(tmp_path.iterdir()) == []
    assert _idle(client)


def test_ctrl_c_cancels_the_clusters_tasks(client):
    # 32 blocks of about 2 s each on 2 workers: the run would take half a minute.
    timer = threading.Timer(2.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            solve_blocked(Slow(0.1), TRIANGLE.bounds, (32, 32, 32), client=client,
                          block_shape=(8, 8, 16), chunk_size=100, progress=False)
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 10  # the running blocks stopped at their next chunk
    assert _idle(client)


def test_a_worker_killed_mid_round_changes_nothing(client):
    args = (TRIANGLE.bounds, (24, 24, 24))
    kw = {"refine": [(2, 2, 2)], "block_shape": (6, 12, 24), "chunk_size": 200,
          "progress": False, "max_memory": 1e8, "min_blocks": 8}
    clean = solve_blocked(Slow(0.05), *args, **kw)  # in this process: the reference
    pids = client.run(os.getpid)
    killed = []

    def kill():  # a worker in the middle of a block, by its process id
        busy = [w for w, n in client.run(_executing).items() if n]
        os.kill(pids[busy[0]], signal.SIGKILL)
        killed.append((time.perf_counter(), pids[busy[0]]))

    timer = threading.Timer(1.0, kill)  # round 0: 4 blocks of about 0.7 s on each worker
    t0 = time.perf_counter()
    timer.start()
    try:
        faulty = solve_blocked(Slow(0.05), *args, client=client, **kw)
    finally:
        timer.cancel()
    (when, victim), = killed
    assert when - t0 < faulty.rounds[0].seconds  # killed during round 0
    assert victim not in client.run(os.getpid).values()
    assert client.run_on_scheduler(_run_twice), "no block was recomputed"
    _same(clean, faulty)
    assert faulty.n_evaluations == clean.n_evaluations  # lost blocks are not counted twice
    assert [r.n_evaluations for r in faulty.rounds] == [r.n_evaluations for r in clean.rounds]
    client.wait_for_workers(2, timeout=60)


def _run_twice(dask_scheduler):
    """Blocks of a run that went to a worker more than once (the scheduler's transitions)."""
    starts = {}
    for key, _start, finish, *_ in dask_scheduler.transition_log:
        if str(key).startswith("scmpaper-") and "-b" in str(key) and finish == "processing":
            starts[key] = starts.get(key, 0) + 1
    return [k for k, n in starts.items() if n > 1]


@pytest.mark.skipif(not Path("/proc/self/clear_refs").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("backend", ["compiled", "numpy"])
def test_each_workers_peak_memory_stays_within_its_budget(client, backend):
    budget = 48 * 2**20
    div = (96, 96, 96)  # the whole round needs about 550 MiB (numpy) or 125 MiB (compiled)
    assert round_bytes(96**3, 3, 3) > 10 * budget
    client.wait_for_workers(2, timeout=60)
    solve_blocked(TRIANGLE, TRIANGLE.bounds, (12, 12, 12), client=client, progress=False,
                  backend=backend)
    base = client.run(reset_peak_memory)
    res = solve_blocked(TRIANGLE, TRIANGLE.bounds, div, client=client, progress=False,
                        max_memory=budget, backend=backend)
    peak = {w: s["VmHWM"] - base[w] for w, s in client.run(process_memory).items()}
    assert all(0 < p <= budget for p in peak.values()), (peak, budget)
    # the control: the same round in one piece, measured the same way, exceeds it
    whole = client.submit(_whole_round_peak, div, backend, pure=False).result()
    assert whole > budget, (whole, budget)
    assert res.rounds[0].n_cells == 96**3


def _whole_round_peak(div, backend):
    base = reset_peak_memory()
    solve(TRIANGLE, TRIANGLE.bounds, div, progress=False, backend=backend)
    return process_memory()["VmHWM"] - base

