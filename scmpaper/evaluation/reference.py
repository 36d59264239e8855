"""Held-out reference fronts: built only from designs that no judged run produced.

A comparison of methods is judged against a reference front. If the judged runs' own points
are in it, IGD+ partly measures how many reference points a method put there itself. A
**held-out** reference is built before, and apart from, every run it judges, from parts
that are reproducible from a seed and pick their designs without looking at any judged
output (:mod:`scmpaper.evaluation.samples`):

* :class:`Sobol` -- a scrambled Sobol sample of the box;
* :class:`Archive` -- the archive (every evaluated design's non-dominated set) of a long
  evolutionary run whose seed no judged run uses: seeds from :data:`HELD_OUT_SEEDS` on are
  reserved for references (:class:`scmpaper.evaluation.campaign.Campaign` refuses them);
* :class:`FaceGrids` -- dense lattices exactly on the faces of the box that the front so far
  lies near, found from the data (:func:`~scmpaper.evaluation.samples.front_faces`), and
  on the edges (and lower-dimensional faces) where they meet;
* :class:`ScaleQuotient` -- for objectives invariant under ``x -> c x``, a grid of the
  ratios ``x_i / x_q`` (:func:`~scmpaper.evaluation.samples.scale_quotient`).

:func:`held_out_reference` builds the non-dominated union of the parts, in order (a
:class:`FaceGrids` part finds its faces from the parts before it), records where each point
came from and what each part cost, and caches the result on disk, verified
(:mod:`scmpaper.evaluation.cache`). Judged runs are measured against it **without being
added**: a method that beats it somewhere gets an HV ratio above 1. Its region of interest
is the problem's (:meth:`scmpaper.evaluation.normalisation.Region.of`), and
:meth:`HeldOutReference.yardstick` scores fronts against it.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from .._arithmetic import code_paths
from .._checks import one_of, whole_number
from ..cellmapping.pareto import nondominated
from . import cache
from .baseline import ALGORITHMS, run_moea
from .normalisation import Region
from .quality import EPSILON, Yardstick
from .samples import face_lattice, front_faces, scale_quotient, sobol_sample

#: Seeds from this one on are held out for references; judged runs use smaller ones.
HELD_OUT_SEEDS = 10_000

#: Designs per call of ``problem.evaluate`` while a reference is built (bounds its memory).
CHUNK = 8192


@dataclass(frozen=True)
class Sobol:
    """A scrambled Sobol sample of ``2^log2_n`` designs in the whole box.

    Attributes
    ----------
    log2_n : int
        log2 of the sample size.
    seed : int
        Seed of the scrambling.
    """

    log2_n: int
    seed: int = 0

    def label(self) -> str:
        """Short name of the part's points."""
        return f"Sobol 2^{self.log2_n}"


@dataclass(frozen=True)
class Archive:
    """The archive of one evolutionary run with a held-out seed.

    Attributes
    ----------
    algorithm : str
        See :func:`scmpaper.evaluation.baseline.make_algorithm`.
    n_evaluations : int
        Budget of the run.
    pop_size : int
        Population size.
    seed : int
        At least :data:`HELD_OUT_SEEDS`.
    """

    algorithm: str
    n_evaluations: int
    pop_size: int
    seed: int

    def __post_init__(self) -> None:
        one_of(self.algorithm, ALGORITHMS, "algorithm")
        whole_number(self.n_evaluations, "n_evaluations")
        if not isinstance(self.seed, int) or self.seed < HELD_OUT_SEEDS:
            raise ValueError(f"seed of a reference's run must be a whole number >= "
                             f"{HELD_OUT_SEEDS} (held out from judged runs); got {self.seed!r}")

    def label(self) -> str:
        """Short name of the part's points."""
        return f"{self.algorithm} seed {self.seed}"


@dataclass(frozen=True)
class FaceGrids:
    """Lattices exactly on the faces of the box that the front built so far lies near.

    Attributes
    ----------
    points : int
        Designs per face (about; see :func:`~scmpaper.evaluation.samples.face_lattice`).
    within : float
        "Near" a face: within this fraction of the box's extent.
    share : float
        A face counts when at least this share of the front's designs is near it.
    depth : int, optional
        Also a lattice of `points` designs where up to `depth` of those faces (on different
        axes) meet: two faces meet in an edge with q - 2 free axes, three in one with
        q - 3, ... (default: every such intersection with at least one free axis).
    """

    points: int
    within: float = 0.02
    share: float = 0.05
    depth: int | None = None

    def label(self) -> str:
        """Short name of the part's points (each face adds its own)."""
        return "face"


@dataclass(frozen=True)
class ScaleQuotient:
    """A grid of the ratios ``x_i / x_axis`` for objectives invariant under ``x -> c x``.

    Attributes
    ----------
    points : int
        Ratio vectors (about; those no scale fits in the box are skipped and not counted).
    axis : int
        The variable the others are divided by.
    """

    points: int
    axis: int = -1

    def label(self) -> str:
        """Short name of the part's points."""
        return "quotient"


Part = Sobol | Archive | FaceGrids | ScaleQuotient


@dataclass
class PartCost:
    """What one part of a reference evaluated, cost and found on its own.

    Attributes
    ----------
    label : str
        The name of its points in :attr:`HeldOutReference.origin`.
    what : str
        The part in words.
    n_evaluations : int
        Objective evaluations.
    seconds : float
        Wall time of building it.
    n_front : int
        Non-dominated designs of the part alone.
    """

    label: str
    what: str
    n_evaluations: int
    seconds: float
    n_front: int


@dataclass
class HeldOutReference:
    """A reference front built from no judged run, with where each point came from.

    Attributes
    ----------
    front : ndarray, shape (m, k)
        The non-dominated objective vectors.
    designs : ndarray, shape (m, q)
        Their designs.
    origin : ndarray of str, shape (m,)
        The label of the part each point came from (:attr:`PartCost.label`).
    costs : list of PartCost
        Every part, in the order built.
    region : Region
        The problem's region of interest.
    faces : list of str
        The faces the face lattices were put on (e.g. ``"k_p = 50"``).
    from_cache : bool
        Read from the cache (the costs are those of the original build).
    """

    front: np.ndarray
    designs: np.ndarray
    origin: np.ndarray
    costs: list[PartCost]
    region: Region
    faces: list[str] = field(default_factory=list)
    from_cache: bool = False

    @property
    def n_evaluations(self) -> int:
        """Objective evaluations of every part together."""
        return sum(c.n_evaluations for c in self.costs)

    @property
    def seconds(self) -> float:
        """Wall time of the build (of the original build when read from the cache)."""
        return sum(c.seconds for c in self.costs)

    @property
    def sources(self) -> dict[str, int]:
        """Points of the front from each part, by label, in the order built."""
        names, counts = np.unique(self.origin, return_counts=True)
        found = dict(zip(names.tolist(), counts.tolist(), strict=True))
        return {c.label: found.get(c.label, 0) for c in self.costs}

    def describe(self) -> str:
        """How it was built, in one line."""
        parts = "; ".join(c.what for c in self.costs)
        return (f"held-out reference of {self.front.shape[0]:,} non-dominated designs from "
                f"{self.n_evaluations:,} evaluations: {parts}")

    def yardstick(self, eps: float = EPSILON, igd_points: int | None = 20_000) -> Yardstick:
        """The yardstick of this reference: its region and the full range.

        Parameters
        ----------
        eps : float
            Box side of the thinned reference (normalised).
        igd_points : int, optional
            Subset size of the unthinned cross-check (see
            :class:`scmpaper.evaluation.quality.ReferenceFront`).

        Returns
        -------
        Yardstick
        """
        return Yardstick(self.front, self.region, eps=eps, igd_points=igd_points)


def _evaluate(problem: Any, X: np.ndarray, bar: tqdm) -> np.ndarray:
    """Objectives of many designs, CHUNK at a time (the memory of one call stays bounded)."""
    out = []
    for lo in range(0, X.shape[0], CHUNK):
        out.append(np.asarray(problem.evaluate(X[lo:lo + CHUNK]), dtype=float))
        bar.update(min(CHUNK, X.shape[0] - lo))
    return np.vstack(out)


def _face_name(problem: Any, face: tuple[int, str]) -> str:
    axis, side = face
    names = getattr(problem, "variable_names", None) or [f"x{j + 1}"
                                                         for j in range(problem.bounds.shape[0])]
    return f"{names[axis]} = {problem.bounds[axis, 1 if side == 'hi' else 0]:g}"


class _Builder:
    """The running non-dominated union of a reference's parts, and their costs."""

    def __init__(self, problem: Any, progress: bool) -> None:
        self.problem, self.progress = problem, progress
        q = problem.bounds.shape[0]
        self.X, self.F, self.origin = np.empty((0, q)), None, np.empty(0, dtype="U64")
        self.costs: list[PartCost] = []
        self.faces: list[str] = []

    def add(self, label: str, what: str, X: np.ndarray, F: np.ndarray, n: int,
            t0: float) -> None:
        own = nondominated(F)
        X, F = X[own], F[own]
        self.costs.append(PartCost(label, what, int(n), time.perf_counter() - t0,
                                   int(own.sum())))
        if self.F is None:
            self.F = np.empty((0, F.shape[1]))
        X = np.vstack([self.X, X])
        F = np.vstack([self.F, F])
        origin = np.concatenate([self.origin, np.full(F.shape[0] - self.F.shape[0], label)])
        keep = nondominated(F)
        self.X, self.F, self.origin = X[keep], F[keep], origin[keep]

    def sample(self, label: str, what: str, X: np.ndarray) -> None:
        t0 = time.perf_counter()
        if X.shape[0] == 0:
            self.costs.append(PartCost(label, what, 0, 0.0, 0))
            return
        with tqdm(total=X.shape[0], desc=label, unit="design", disable=not self.progress,
                  leave=False) as bar:
            F = _evaluate(self.problem, X, bar)
        self.add(label, what, X, F, X.shape[0], t0)

    def build(self, part: Part) -> None:
        p = self.problem
        if isinstance(part, Sobol):
            X = sobol_sample(p.bounds, part.log2_n, seed=part.seed)
            self.sample(part.label(), f"{X.shape[0]:,} scrambled-Sobol designs in the box "
                                      f"(seed {part.seed})", X)
        elif isinstance(part, Archive):
            t0 = time.perf_counter()
            X, F, _ = run_moea(p, part.algorithm, part.n_evaluations, part.seed,
                               pop_size=part.pop_size, n_history=1)
            self.add(part.label(), f"the archive of {part.algorithm} (population "
                                   f"{part.pop_size}, {part.n_evaluations:,} evaluations, "
                                   f"held-out seed {part.seed})", X, F,
                     part.n_evaluations, t0)
        elif isinstance(part, FaceGrids):
            if self.F is None:
                raise ValueError("a FaceGrids part needs a part before it to find the faces")
            faces = front_faces(p, self.X, within=part.within, share=part.share)
            self.faces += [_face_name(p, f) for f in faces]
            q = p.bounds.shape[0]
            deepest = min(q - 1, len(faces), part.depth or q)
            for r in range(1, deepest + 1):
                for fixed in itertools.combinations(faces, r):
                    if len({axis for axis, _ in fixed}) < r:
                        continue  # two sides of one axis never meet
                    X = face_lattice(p.bounds, fixed, part.points)
                    name = ", ".join(_face_name(p, f) for f in fixed)
                    self.sample(f"face {name}", f"a lattice of {X.shape[0]:,} designs exactly "
                                                f"on {name}", X)
        elif isinstance(part, ScaleQuotient):
            X = scale_quotient(p.bounds, part.points, part.axis)
            self.sample(part.label(), f"{X.shape[0]:,} designs on a grid of the ratios to "
                                      f"variable {part.axis % p.bounds.shape[0] + 1} "
                                      "(a scale invariance)", X)
        else:
            raise TypeError(f"parts must be Sobol, Archive, FaceGrids or ScaleQuotient; "
                            f"got {part!r}")


def fingerprint(problem: Any, parts: tuple[Part, ...]) -> str:
    """What a reference is built from: the problem, its values at probe points, the parts.

    Parameters
    ----------
    problem : Problem
        Its name, variable and objective names, overshoot convention, box and objective
        values at 8 fixed Sobol designs (a change of the objectives' code changes them).
    parts : tuple of Part
        The recipe. The key also holds the arithmetic's code paths
        (:func:`scmpaper._arithmetic.code_paths`): an evolutionary part's archive depends
        on them.

    Returns
    -------
    str
        Hex digest.
    """
    probes = sobol_sample(problem.bounds, 3, seed=12345)
    values = np.asarray(problem.evaluate(probes), dtype=float)
    desc = {"problem": [str(getattr(problem, a, None)) for a in
                        ("name", "variable_names", "objective_names", "overshoot")],
            "bounds": np.asarray(problem.bounds).tolist(),
            "probe": [float(f"{v:.12g}") for v in values.ravel()],
            "parts": [[type(p).__name__, asdict(p)] for p in parts],
            "code_paths": code_paths()}
    return hashlib.sha256(json.dumps(desc, sort_keys=True).encode()).hexdigest()


def held_out_reference(problem: Any, parts: tuple[Part, ...], *, use_cache: bool = True,
                       progress: bool = False) -> HeldOutReference:
    """Build (or read from the verified cache) a reference from `parts`, in order.

    Parameters
    ----------
    problem : Problem
        The problem (``evaluate``, ``bounds``, ``objective_names``, optionally ``region``).
    parts : tuple of Part
        The recipe; a :class:`FaceGrids` part finds its faces from the parts before it.
    use_cache : bool
        Read and write the cache (:func:`scmpaper.evaluation.cache.cache_dir`). A file that
        fails its check is rebuilt (one line on stderr); an unwritable folder leaves the
        reference uncached (one line).
    progress : bool
        Progress bars of the sampled parts.

    Returns
    -------
    HeldOutReference
    """
    parts = tuple(parts)
    if not parts:
        raise ValueError("parts must hold at least one part")
    key = fingerprint(problem, parts)
    path = cache.cache_dir() / f"heldout-{key[:20]}.npz"
    region = Region.of(problem)
    if use_cache:
        found = cache.load(path, key, rows=("front", "designs", "origin"))
        if found is not None:
            arrays, meta = found
            return HeldOutReference(arrays["front"], arrays["designs"], arrays["origin"],
                                    [PartCost(**c) for c in meta["costs"]], region,
                                    meta["faces"], from_cache=True)
    b = _Builder(problem, progress)
    for part in parts:
        b.build(part)
    ref = HeldOutReference(b.F, b.X, b.origin, b.costs, region, b.faces)
    if use_cache:
        cache.save(path, {"front": ref.front, "designs": ref.designs, "origin": ref.origin},
                   {"costs": [asdict(c) for c in ref.costs], "faces": ref.faces}, key)
    return ref


__all__ = ["CHUNK", "HELD_OUT_SEEDS", "Archive", "FaceGrids", "HeldOutReference", "Part",
           "PartCost", "ScaleQuotient", "Sobol", "fingerprint", "held_out_reference"]
