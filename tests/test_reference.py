"""The fair reference front: non-dominated, beats no method's output, rebuilt from a seed."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import brute_nondominated, dominates_rows

from scmpaper.cellmapping.scm import solve
from scmpaper.evaluation.reference import (
    PARTS,
    FairReference,
    fair_reference,
    front_faces,
    sobol_sample,
)
from scmpaper.evaluation.testproblems import segment_problem
from scmpaper.problems import lqr_foptd


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SCMPAPER_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_a_reference_is_nondominated_and_covers_every_method(cache):
    p = lqr_foptd()
    ref = fair_reference(p, (20, 30, 10), log2_sample=12)
    scm = solve(p, progress=False)
    noise = np.random.default_rng(0)
    X = p.bounds[:, 0] + (p.bounds[:, 1] - p.bounds[:, 0]) * noise.random((500, 3))
    full = ref.including(scm=(scm.pareto_set, scm.pareto_front), random=(X, p.evaluate(X)))
    assert np.all(brute_nondominated(full.front))
    for F in (scm.pareto_front, p.evaluate(X), ref.front):  # nothing it holds is beaten ...
        for row in full.front:
            assert not np.any(dominates_rows(F, row))
    for F in (scm.pareto_front, ref.front):  # ... and every method point is covered
        for f in F:
            assert np.any(np.all(full.front <= f, axis=1))
    assert sum(full.sources.values()) == full.front.shape[0]
    assert ref.n_evaluations == 6000 + 2**12


def test_rebuilt_from_the_same_seed_is_identical(cache):
    p = segment_problem()
    p.evaluate = p.__call__  # the fair reference needs evaluate and bounds
    a = fair_reference(p, (40, 40), log2_sample=10, seed=3, cache=False)
    b = fair_reference(p, (40, 40), log2_sample=10, seed=3, cache=False)
    np.testing.assert_array_equal(a.front, b.front)
    c = fair_reference(p, (40, 40), log2_sample=10, seed=3)  # written to the cache ...
    d = fair_reference(p, (40, 40), log2_sample=10, seed=3)  # ... and read back
    np.testing.assert_array_equal(c.front, a.front)
    np.testing.assert_array_equal(d.front, a.front)
    assert d.seconds == 0.0 and len(list(cache.glob("reference-*.npz"))) == 1
    e = fair_reference(p, (40, 40), log2_sample=10, seed=4)
    assert not np.array_equal(e.front, a.front)


def test_the_sample_goes_near_the_faces_of_the_front():
    bounds = np.array([[0.0, 10.0], [0.0, 1.0]])
    X = sobol_sample(bounds, 12, [(0, "hi")], face_share=0.5, within=0.02, seed=0)
    assert X.shape == (4096, 2)
    assert np.mean(X[:, 0] >= 9.8) >= 0.5
    p = segment_problem()
    faces = front_faces(p, np.array([[2.0, -2.0], [2.0, 1.0], [0.0, -2.0]]))
    assert (0, "hi") in faces and (1, "lo") in faces


def test_origins_follow_their_points_through_two_inclusions():
    base = FairReference(np.array([[0.0, 2.0], [2.0, 0.0]]), np.zeros((2, 1)),
                         np.array(["grid", "sample"]), 2, 0.0, "two points")
    once = base.including(A=(np.zeros((1, 1)), np.array([[1.0, 1.0]])))
    twice = once.including(B=(np.ones((1, 1)), np.array([[0.5, 0.5]])))  # beats A's point
    assert twice.sources == {"B": 1, "grid": 1, "sample": 1}
    assert dict(zip(map(tuple, twice.front.tolist()), twice.origin.tolist(), strict=True)) == {
        (0.0, 2.0): "grid", (2.0, 0.0): "sample", (0.5, 0.5): "B"}
    # a reference as built names its grid and sample even when one of them kept nothing
    built = FairReference(base.front[1:], base.designs[1:], base.origin[1:], 2, 0.0, "x",
                          parts=PARTS)
    assert built.sources == {"grid": 0, "sample": 1}
