"""Scale-out: solve() through a dask.distributed cluster on loopback gives the same answer."""

import numpy as np
import pytest

from scmpaper.cellmapping.scm import solve
from scmpaper.evaluation.testproblems import triangle_problem

distributed = pytest.importorskip("distributed")


@pytest.mark.slow
@pytest.mark.parametrize("processes", [False, True])
def test_dask_executor_gives_the_in_process_result(processes):
    problem = triangle_problem()  # a module-level class: picklable for process workers
    local = solve(problem, problem.bounds, (8, 8, 8), refine=[3], progress=False)
    # Worker processes talk TCP on loopback; threaded workers use the in-process transport.
    where = {"host": "127.0.0.1"} if processes else {}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=processes,
                                  dashboard_address=None, **where) as cluster, \
            distributed.Client(cluster) as client:
        remote = solve(problem, problem.bounds, (8, 8, 8), refine=[3], progress=False,
                       executor=client.get_executor(), chunk_size=200)
    np.testing.assert_array_equal(remote.cells, local.cells)
    np.testing.assert_array_equal(remote.pareto_set, local.pareto_set)
    np.testing.assert_array_equal(remote.pareto_front, local.pareto_front)
    assert remote.n_evaluations == local.n_evaluations
