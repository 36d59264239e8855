"""Held-out references: built from no judged run, rebuilt bit for bit from their seeds, with
face lattices exactly on the faces the data show."""

from __future__ import annotations

import numpy as np
import pytest

from scmpaper.cellmapping.scm import solve
from scmpaper.evaluation.baseline import run_moea
from scmpaper.evaluation.campaign import Campaign
from scmpaper.evaluation.reference import (
    HELD_OUT_SEEDS,
    Archive,
    FaceGrids,
    Sobol,
    held_out_reference,
)
from scmpaper.evaluation.testproblems import AnchorProblem, triangle_problem
from scmpaper.testing import brute_nondominated


class Recording:
    """A problem that records every design its objectives are evaluated at, by phase."""

    def __init__(self, problem):
        self.problem, self.bounds = problem, problem.bounds
        self.n_obj = problem.n_obj
        self.divisions, self.refine = (12, 12, 12), ()
        self.seen: dict[str, list[np.ndarray]] = {}
        self.phase = "reference"

    def evaluate(self, X):
        X = np.asarray(X, dtype=float).reshape(-1, self.bounds.shape[0])
        self.seen.setdefault(self.phase, []).append(X.copy())
        return self.problem.evaluate(X)

    __call__ = evaluate

    def designs(self, phase):
        return np.vstack(self.seen[phase])


def _on_face():
    """Anchors below the box in x3: the Pareto set lies on the face x3 = -2, nowhere else."""
    return AnchorProblem([[-1.0, -0.8, -3.0], [1.2, -0.3, -3.0], [-0.2, 1.1, -3.0]],
                         [[-2.0, 2.0]] * 3)


def _rows_in(A, B):
    row = np.dtype([("", float)] * A.shape[1])
    return np.isin(np.ascontiguousarray(A).view(row).ravel(),
                   np.ascontiguousarray(B).view(row).ravel())


PARTS = (Sobol(10, seed=1), Archive("nsga2", 2000, 40, HELD_OUT_SEEDS), FaceGrids(900))


def test_a_held_out_reference_holds_no_point_of_the_judged_runs():
    p = Recording(triangle_problem())
    ref = held_out_reference(p, PARTS, use_cache=False)
    built = ref.front.copy()
    assert np.all(brute_nondominated(ref.front))
    assert np.all(_rows_in(ref.designs, p.designs("reference")))  # its own designs only
    p.phase = "judged"
    scm = solve(p, progress=False)
    runs = [run_moea(p, "nsga2", 1000, seed, pop_size=40) for seed in (0, 1)]
    yardstick = ref.yardstick()
    scores = [yardstick.score(F) for F in [scm.pareto_front] + [F for _, F, _ in runs]]
    judged = p.designs("judged")
    assert judged.shape[0] == scm.n_evaluations + 2000  # scoring evaluated nothing
    assert not np.any(_rows_in(ref.designs, judged))
    np.testing.assert_array_equal(ref.front, built)  # and added nothing
    assert all(s.region.n_points > 0 for s in scores)


def test_judged_and_held_out_seeds_do_not_mix():
    with pytest.raises(ValueError, match="held out"):
        Archive("nsga2", 1000, 40, seed=3)
    with Campaign(workers=1) as runs, pytest.raises(ValueError, match="held out"):
        runs.submit("a", triangle_problem, "nsga2", 200, HELD_OUT_SEEDS, pop_size=20)


def test_the_same_seeds_rebuild_it_bit_for_bit():
    p = triangle_problem()
    a = held_out_reference(p, PARTS, use_cache=False)
    b = held_out_reference(p, PARTS, use_cache=False)
    for name in ("front", "designs", "origin"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert [c.n_front for c in a.costs] == [c.n_front for c in b.costs]
    c = held_out_reference(p, (Sobol(10, seed=2),) + PARTS[1:], use_cache=False)
    assert not np.array_equal(c.front, a.front)


def test_face_lattices_go_exactly_on_the_faces_the_data_show():
    p = _on_face()
    ref = held_out_reference(p, (Sobol(10), FaceGrids(2500)), use_cache=False)
    assert ref.faces == ["x3 = -2"]
    face = ref.origin == "face x3 = -2"
    assert np.all(ref.designs[face, 2] == -2.0) and face.sum() > 0.9 * face.size
    assert ref.sources == {"Sobol 2^10": int((~face).sum()), "face x3 = -2": int(face.sum())}
    assert ref.n_evaluations == 2**10 + 50**2
    # the true Pareto set is the anchors' triangle projected onto the face: most lattice
    # points of the front lie on it exactly (the others are next to its edges), no sample's
    flat = AnchorProblem(np.where(p.anchors == -3.0, -2.0, p.anchors), p.bounds)
    exact = flat.pareto_distance(ref.designs) < 1e-12
    assert exact[face].mean() > 0.5 and not exact[~face].any()
    with pytest.raises(ValueError, match="part before it"):
        held_out_reference(p, (FaceGrids(100),), use_cache=False)
