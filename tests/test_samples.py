"""Designs for held-out references: Sobol samples, face lattices and the LQR weights' quotient."""

from __future__ import annotations

import numpy as np

from scmpaper.evaluation.samples import face_lattice, front_faces, scale_quotient, sobol_sample
from scmpaper.evaluation.testproblems import segment_problem
from scmpaper.paper import lqr_foptd


def test_the_sample_goes_near_the_faces_it_is_told():
    bounds = np.array([[0.0, 10.0], [0.0, 1.0]])
    X = sobol_sample(bounds, 12, [(0, "hi")], face_share=0.5, within=0.02, seed=0)
    assert X.shape == (4096, 2)
    assert np.mean(X[:, 0] >= 9.8) >= 0.5
    p = segment_problem()
    faces = front_faces(p, np.array([[2.0, -2.0], [2.0, 1.0], [0.0, -2.0]]))
    assert (0, "hi") in faces and (1, "lo") in faces


def test_a_face_lattice_is_on_the_face_with_its_edges():
    bounds = np.array([[10.0, 50.0], [1.0, 30.0], [1.0, 2.0]])
    X = face_lattice(bounds, [(0, "hi")], 100)
    assert X.shape == (100, 3) and np.all(X[:, 0] == 50.0)
    for j in (1, 2):  # both ends of the free axes: the face's edges and corners
        assert set(np.unique(X[:, j])[[0, -1]]) == set(bounds[j])
        assert np.unique(X[:, j]).size == 10
    edge = face_lattice(bounds, [(0, "hi"), (2, "lo")], 100)
    assert edge.shape == (100, 3) and np.all(edge[:, [0, 2]] == [50.0, 1.0])
    assert np.array_equal(np.unique(edge[:, 1]), np.linspace(1.0, 30.0, 100))


def test_the_lqr_objectives_depend_only_on_the_weights_ratios():
    """The invariance the quotient sample relies on: (Q1, Q2, R) and c (Q1, Q2, R) give the
    same gain, hence the same objectives."""
    p = lqr_foptd()
    X = scale_quotient(p.bounds, 400)
    scaled = X * np.random.default_rng(0).uniform(0.5, 2.0, size=(X.shape[0], 1))
    np.testing.assert_allclose(p.evaluate(scaled), p.evaluate(X), rtol=1e-9, atol=1e-12)


def test_the_quotient_covers_every_ratio_the_box_holds():
    p = lqr_foptd()
    lo, hi = p.bounds[:, 0], p.bounds[:, 1]
    X = scale_quotient(p.bounds, 900)
    assert np.all((X >= lo) & (X <= hi))
    r = X[:, :2] / X[:, 2:]
    # the grid's corners that fit: the extreme ratios Q1 / R and Q2 / R of the box
    assert np.isclose(r[:, 0].min(), lo[0] / hi[2]) and np.isclose(r[:, 0].max(), hi[0] / lo[2])
    assert np.isclose(r[:, 1].min(), lo[1] / hi[2]) and np.isclose(r[:, 1].max(), hi[1] / lo[2])
    # a ratio vector is skipped only when no R keeps the design in the box (brute force)
    n = 30
    grid = np.stack(np.meshgrid(np.geomspace(lo[0] / hi[2], hi[0] / lo[2], n),
                                np.geomspace(lo[1] / hi[2], hi[1] / lo[2], n),
                                indexing="ij"), -1).reshape(-1, 2)
    R = np.linspace(lo[2], hi[2], 20_001)
    fits = np.array([np.any((a * R >= lo[0]) & (a * R <= hi[0]) & (b * R >= lo[1])
                            & (b * R <= hi[1])) for a, b in grid])
    assert X.shape[0] == fits.sum()
