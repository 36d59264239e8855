"""The campaign of evolutionary runs: outcomes in submission order, each run reported once."""

from __future__ import annotations

import numpy as np

from scmpaper._progress import ENV
from scmpaper.evaluation.baseline import run_moea_built
from scmpaper.evaluation.campaign import Campaign
from scmpaper.evaluation.testproblems import triangle_problem


def test_two_batches_give_every_outcome_and_report_each_run_once(tmp_path, monkeypatch):
    log = tmp_path / "progress.log"
    monkeypatch.setenv(ENV, str(log))
    with Campaign(workers=1) as runs:
        runs.submit("a", triangle_problem, "nsga2", 200, 0, pop_size=20)
        first = runs.outcomes()
        runs.submit("b", triangle_problem, "nsga2", 200, 1, pop_size=20)
        runs.submit("a", triangle_problem, "nsga2", 200, 2, pop_size=20)
        both = runs.outcomes()
    assert list(first) == [("a", "nsga2", 0)]
    assert list(both) == [("a", "nsga2", 0), ("b", "nsga2", 1), ("a", "nsga2", 2)]
    assert both["a", "nsga2", 0] is first["a", "nsga2", 0]  # not run again
    lines = log.read_text().splitlines()
    assert sorted(line.split(" (")[0] for line in lines) == [
        "nsga2, seed 0, budget 200", "nsga2, seed 1, budget 200", "nsga2, seed 2, budget 200"]
    # the worker ran what a direct call runs (same seed, same archive)
    _, F, _ = run_moea_built(triangle_problem, "nsga2", 200, 1, pop_size=20)
    np.testing.assert_array_equal(both["b", "nsga2", 1].F, F)
