"""The campaign of evolutionary runs: outcomes in submission order, each run reported once."""

from __future__ import annotations

import numpy as np
import pytest

from scmpaper._progress import ENV
from scmpaper.evaluation.baseline import run_moea_built
from scmpaper.evaluation.campaign import Campaign
from scmpaper.evaluation.testproblems import triangle_problem

pytestmark = pytest.mark.slow  # each test runs evolutionary campaigns (20-60 s)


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


def test_scores_in_both_scales_match_a_direct_score(tmp_path):
    from scmpaper.evaluation.campaign import summary
    from scmpaper.evaluation.reference import Archive, Sobol, held_out_reference

    ref = held_out_reference(triangle_problem(), (Sobol(10), Archive("nsga2", 3000, 60, 10_000)),
                             use_cache=False)
    ys = ref.yardstick(eps=0.05)
    with Campaign(workers=1) as runs:
        for seed in (0, 1):
            runs.submit("t", triangle_problem, "nsga2", 400, seed, pop_size=20, n_history=3)
        scores = runs.quality({"t": ys})
        outcomes = runs.outcomes()
    for k, o in outcomes.items():
        assert len(scores[k]) == len(o.history) == 3
        assert scores[k][-1] == ys.score(o.F)  # the workers' IGD+ is moocore's, as here
    s = summary(outcomes, scores, "t", "nsga2", "full range")
    finals = sorted(scores[k][-1].full.shortfall for k in outcomes)
    assert s.shortfall == np.median(finals) and s.n_seeds == 2 and s.scale == "full range"


def test_a_stored_campaign_resumes_without_running_again(tmp_path, monkeypatch):
    log = tmp_path / "progress.log"
    monkeypatch.setenv(ENV, str(log))
    with Campaign(workers=1, store=tmp_path / "runs") as runs:
        runs.submit("a", triangle_problem, "nsga2", 200, 0, pop_size=20)
        first = runs.outcomes()
    with Campaign(workers=1, store=tmp_path / "runs") as runs:
        runs.submit("a", triangle_problem, "nsga2", 200, 0, pop_size=20)  # stored
        runs.submit("a", triangle_problem, "nsga2", 200, 0 + 1, pop_size=20)  # new
        again = runs.outcomes()
    assert len(log.read_text().splitlines()) == 2  # seed 0 ran once, seed 1 once
    a, b = first["a", "nsga2", 0], again["a", "nsga2", 0]
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.F, b.F)
    assert [n for n, _ in a.history] == [n for n, _ in b.history] and a.seconds == b.seconds
    for (_, Fa), (_, Fb) in zip(a.history, b.history, strict=True):
        np.testing.assert_array_equal(Fa, Fb)
