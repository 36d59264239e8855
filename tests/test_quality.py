"""The yardstick: shortfall and thinned IGD+ against moocore and our own indicators, the
region that no outlier moves, and the epsilon-box thinning."""

import control
import moocore
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scmpaper.evaluation import indicators
from scmpaper.evaluation.normalisation import Region
from scmpaper.evaluation.quality import ReferenceFront, Yardstick, median_iqr, thin
from scmpaper.paper import pid_oscillator
from scmpaper.problems import pid_problem


def _front(n, rng):
    x = rng.uniform(size=(n, 2))
    return np.column_stack([x[:, 0], x[:, 1], 2 - x.sum(axis=1)])  # a plane, all trade-offs


@pytest.mark.parametrize("seed", range(5))
def test_shortfall_and_ratio_agree_with_moocore_and_our_hypervolume(seed):
    rng = np.random.default_rng(seed)
    ref = ReferenceFront(_front(300, rng) * [1, 10, 100])
    A = _front(80, rng) * [1, 10, 100] + rng.uniform(-0.02, 0.05, size=(80, 3))
    q = ref.quality(np.vstack([A, [[np.inf, 0, 0]]]))  # inf rows are not scored
    scaled = ref.scale(A)
    kept = scaled[np.all(A <= ref.upper, axis=1)]
    ours = indicators.hypervolume(kept, ref.ref_point) / indicators.hypervolume(ref.front,
                                                                                ref.ref_point)
    assert q.hv_ratio == pytest.approx(ours, rel=1e-9)
    assert q.shortfall == pytest.approx(1 - q.hv_ratio, abs=1e-15)
    relative = moocore.RelativeHypervolume(ref=ref.ref_point, ref_set=ref.front)
    assert q.shortfall == pytest.approx(relative(kept), abs=1e-12)
    assert q.igd_plus == pytest.approx(indicators.igd_plus(kept, ref.igd_front), rel=1e-9)
    assert q.n_points == kept.shape[0] == 80


def test_a_front_that_beats_the_reference_has_a_ratio_above_one():
    rng = np.random.default_rng(1)
    ref = ReferenceFront(_front(200, rng) + 0.1)
    better = ref.quality(_front(2000, rng))
    assert better.hv_ratio > 1 and better.shortfall < 0 and better.igd_plus == 0
    assert ref.quality(ref.front * (ref.nadir - ref.ideal) + ref.ideal)[:3] == pytest.approx(
        (1, 0, 0))


def _oscillator_reference():
    p = pid_oscillator()
    X = p.bounds[:, 0] + np.random.default_rng(0).random((3000, 3)) * np.ptp(p.bounds, axis=1)
    F = p.evaluate(X)
    return p, F


def test_one_creeping_response_moves_the_full_range_but_not_the_region():
    p, F = _oscillator_reference()
    slow = p.evaluate([[10.0, 1.0, 2.0]])  # the slowest corner: it creeps up to the horizon
    assert slow[0, 0] == p.t_final and slow[0, 1] == 0  # t_p = T_ss, M_p = 0
    region = Region.of(p)
    assert region.describe() == "t_p <= 1, e_IAE <= 1"
    before, after = Yardstick(F, region), Yardstick(np.vstack([F, slow]), region)
    A = F[::7] * 1.01
    for name in ("region", "full range"):
        b, a = before.scales[name], after.scales[name]
        same = np.array_equal(b.nadir, a.nadir) and np.array_equal(b.igd_front, a.igd_front)
        assert same == (name == "region")
        assert (before.score(A).of(name) == after.score(A).of(name)) == (name == "region")
    assert after.full.nadir[0] == p.t_final and before.region.nadir[0] < 1


def test_the_percentile_rule_moves_by_one_rank_at_most():
    rng = np.random.default_rng(2)
    F = _front(4000, rng)
    rule = Region(percentile=99.5)
    far = np.vstack([F, [[1e3, 1e3, 1e3]]])
    lo, hi = np.sort(F, axis=0)[[-21, -20]]  # the 99.5th percentile's neighbours
    assert np.all(rule.bounds(far) >= lo) and np.all(rule.bounds(far) <= hi + 1e-12)
    assert ReferenceFront(far, rule).nadir == pytest.approx(ReferenceFront(F, rule).nadir,
                                                            abs=2e-3)
    assert ReferenceFront(far).nadir[0] == 1e3


def test_a_problem_without_a_region_gets_the_rule():
    region = Region.of(pid_oscillator(objectives=("ISE", "u_max")))
    assert region.percentile == 99.5 and region.upper is None
    with pytest.raises(ValueError, match="region names objectives"):
        pid_problem(control.tf([1], [1, 1]), [[0.1, 5]] * 3, (4, 4, 4), region={"ITAE": 1.0})


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([0.05, 0.1, 0.25]))
def test_thinning_keeps_one_point_per_occupied_box(seed, eps):
    F = np.random.default_rng(seed).random((300, 3))
    keep = thin(F, eps)
    boxes = np.floor(F / eps)
    kept = boxes[keep]
    assert np.unique(kept, axis=0).shape[0] == keep.size  # one per box ...
    assert np.unique(boxes, axis=0).shape[0] == keep.size  # ... for every occupied box
    corner = np.linalg.norm(F - boxes * eps, axis=1)  # the one nearest the lower corner
    for i in keep:
        same = np.all(boxes == boxes[i], axis=1)
        assert corner[i] == corner[same].min()


def test_duplicating_a_region_ten_times_leaves_the_thinned_igd_unchanged():
    rng = np.random.default_rng(4)
    F = _front(3000, rng)
    corner = F[(F[:, 0] < 0.3) & (F[:, 1] < 0.3)]
    dense = np.vstack([F] + [corner] * 9)  # that region ten times over
    A = _front(200, rng) + 0.03
    A[(A[:, 0] < 0.3) & (A[:, 1] < 0.3)] += 0.2  # a poor approximation of that region
    original, duplicated = ReferenceFront(F), ReferenceFront(dense)
    np.testing.assert_array_equal(original.igd_front, duplicated.igd_front)
    assert original.quality(A) == duplicated.quality(A)
    # without the thinning the duplicated region weighs ten times
    plain = indicators.igd_plus(original.scale(A), original.front)
    weighted = indicators.igd_plus(duplicated.scale(A), duplicated.front)
    assert abs(plain - weighted) > 0.05 * plain


def test_median_iqr():
    assert median_iqr([1, 2, 3, 4, 5]) == (3.0, 2.0)


def test_bad_reference():
    with pytest.raises(ValueError, match="front"):
        ReferenceFront(np.empty((0, 3)))
    with pytest.raises(ValueError, match="no point of the front lies in the region"):
        ReferenceFront(np.ones((3, 2)), Region(upper=(0.5, 0.5)))
    with pytest.raises(ValueError, match="eps"):
        thin(np.ones((3, 2)), 0.0)


def test_the_unthinned_cross_check_over_a_subset_estimates_the_mean():
    rng = np.random.default_rng(5)
    full = ReferenceFront(_front(20_000, rng))
    sub = ReferenceFront(full.front * (full.nadir - full.ideal) + full.ideal, igd_points=4000)
    A = _front(300, rng) + 0.02
    exact = indicators.igd_plus(full.scale(A), full.front)
    assert sub.igd_unthinned(A) == pytest.approx(exact, rel=0.03)  # 4,000 of 20,000
    assert sub.quality(A) == full.quality(A)  # the scored indicators use every point


def test_a_curve_is_the_quality_at_each_checkpoint():
    rng = np.random.default_rng(6)
    ref = ReferenceFront(_front(500, rng))
    history = [(10, _front(20, rng) + 0.1), (30, _front(60, rng) + 0.05)]
    n, shortfall, igd = ref.curve(history)
    assert n.tolist() == [10, 30] and shortfall.shape == igd.shape == (1, 2)
    assert (shortfall[0, 1], igd[0, 1]) == ref.quality(history[1][1])[1:3]
