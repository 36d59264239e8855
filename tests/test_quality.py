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
