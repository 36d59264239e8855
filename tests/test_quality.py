"""Front quality against a reference: moocore's numbers against our own indicators."""

import numpy as np
import pytest

from scmpaper.evaluation import indicators
from scmpaper.evaluation.quality import REF_POINT, ReferenceFront, median_iqr


def _front(n, rng):
    x = rng.uniform(size=(n, 2))
    return np.column_stack([x[:, 0], x[:, 1], 2 - x.sum(axis=1)])  # a plane, all trade-offs


def test_reference_front_against_indicators():
    rng = np.random.default_rng(3)
    ref = ReferenceFront(_front(300, rng) * [1, 10, 100])
    A = _front(80, rng) * [1, 10, 100] + 0.01
    scaled = ref.scale(A)
    hv_ratio, igdp = ref.quality(np.vstack([A, [[np.inf, 0, 0]]]))  # inf rows are dropped
    assert hv_ratio == pytest.approx(indicators.hypervolume(scaled, REF_POINT)
                                     / indicators.hypervolume(ref.front, REF_POINT), rel=1e-9)
    assert igdp == pytest.approx(indicators.igd_plus(scaled, ref.front), rel=1e-9)
    assert ref.quality(ref.front * (ref.nadir - ref.ideal) + ref.ideal) == pytest.approx((1, 0))


def test_median_iqr():
    assert median_iqr([1, 2, 3, 4, 5]) == (3.0, 2.0)


def test_bad_reference():
    with pytest.raises(ValueError, match="front"):
        ReferenceFront(np.empty((0, 3)))


def test_igd_over_a_subset_estimates_the_mean():
    rng = np.random.default_rng(5)
    full = ReferenceFront(_front(20_000, rng))
    sub = ReferenceFront(full.front * (full.nadir - full.ideal) + full.ideal, igd_points=4000)
    assert sub.igd_front.shape == (4000, 3)
    A = _front(300, rng) + 0.02
    exact = indicators.igd_plus(full.scale(A), full.front)
    assert sub.quality(A)[1] == pytest.approx(exact, rel=0.03)  # a mean over 4,000 of 20,000
    assert sub.quality(A)[0] == full.quality(A)[0]  # the hypervolume uses every point


def test_a_curve_is_the_quality_at_each_checkpoint():
    rng = np.random.default_rng(6)
    ref = ReferenceFront(_front(500, rng))
    history = [(10, _front(20, rng) + 0.1), (30, _front(60, rng) + 0.05)]
    n, hv, igd = ref.curve(history)
    assert n.tolist() == [10, 30] and hv.shape == igd.shape == (1, 2)
    assert (hv[0, 1], igd[0, 1]) == ref.quality(history[1][1])


def test_the_goal_compares_with_the_best_baseline():
    from scmpaper.paper.comparison_tables import QualityRow, format_goal

    rows = [QualityRow("ours", 100, 10, 0.9990, 1.0e-5),
            QualityRow("A (10 seeds)", 100, 10, 0.9995, 2.0e-5, 1e-4, 1e-6),
            QualityRow("B (10 seeds)", 100, 10, 0.9980, 1.5e-4, 1e-4, 1e-6)]
    hv_line, igd_line = format_goal(rows, "ours").splitlines()
    assert "best baseline A" in hv_line and hv_line.endswith("not met (-0.00050)")
    assert "best baseline A" in igd_line and "ratio 0.50, not met" in igd_line
    rows[0] = QualityRow("ours", 100, 10, 0.9996, 2.0e-6)
    hv_line, igd_line = format_goal(rows, "ours").splitlines()
    assert "met (+0.00010)" in hv_line and "ratio 0.10, met" in igd_line
