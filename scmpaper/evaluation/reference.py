"""A reference front that favours no method: grid centres, designs off the grid, every output.

Measured against the brute-force front of its own grid, SCM looks best by construction: its
answers are that grid's centres, and designs off the lattice can beat them. A fair reference
is the non-dominated union of

* every centre of a fine grid (:func:`fair_reference`'s ``divisions``);
* a large sample off any lattice: a scrambled Sobol sequence in the box, plus a share near
  every face of the box that the grid's front lies on (the Pareto sets of these problems lie
  largely on faces, where a uniform sample puts few points);
* the output of every method compared (:meth:`FairReference.including`).

The first two parts are reproducible from a seed and cost one evaluation a design; they are
cached on disk (outside git, in ``$SCMPAPER_CACHE`` or ``~/.cache/scmpaper``) under a key
made of the problem's description, the parameters and the objective values at a few probe
points, so that a change of the objectives' code makes a new reference.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import qmc

from .. import __version__
from .._files import atomic_write
from ..cellmapping.pareto import nondominated
from .groundtruth import brute_force


@dataclass
class FairReference:
    """A reference front and where its points came from.

    Attributes
    ----------
    front : ndarray, shape (m, k)
        The non-dominated objective vectors.
    designs : ndarray, shape (m, q)
        Their designs.
    origin : ndarray of str, shape (m,)
        Where each point came from: ``"grid"``, ``"sample"``, or the name of a method added
        by :meth:`including` (see :attr:`sources` for the counts).
    n_evaluations : int
        Objective evaluations of the grid and the sample.
    seconds : float
        Wall time of building the grid and sample parts (0 when read from the cache).
    description : str
        How it was built, in one line.
    faces : list of (int, str)
        The faces of the box the sample was concentrated near.
    parts : tuple of str
        Sources counted in :attr:`sources` even when none of their points is left (the grid
        and the sample of a reference as built; an :meth:`including` result lists only the
        sources that kept points).
    """

    front: np.ndarray
    designs: np.ndarray
    origin: np.ndarray
    n_evaluations: int
    seconds: float
    description: str
    faces: list[tuple[int, str]] = field(default_factory=list)
    parts: tuple[str, ...] = ()

    def including(self, **fronts: tuple[np.ndarray, np.ndarray]) -> FairReference:
        """The reference with the outputs of some methods added, filtered again.

        Parameters
        ----------
        **fronts : (ndarray, ndarray)
            Per method name, its designs (n, q) and objective values (n, k); rows that are
            not finite are left out.

        Returns
        -------
        FairReference
        """
        parts = [(self.designs, self.front, self.origin)]
        for name, (X, F) in fronts.items():
            X, F = np.asarray(X, dtype=float), np.asarray(F, dtype=float)
            ok = np.all(np.isfinite(F), axis=1)
            parts.append((X[ok], F[ok], np.full(int(ok.sum()), name)))
        X, F, origin = (np.concatenate([p[i] for p in parts]) for i in range(3))
        keep = nondominated(F)
        return FairReference(F[keep], X[keep], origin[keep], self.n_evaluations, self.seconds,
                             self.description + f"; with {', '.join(fronts)}", self.faces)

    @property
    def sources(self) -> dict[str, int]:
        """How many points of the front each part contributed, by name (sorted)."""
        names, counts = np.unique(self.origin, return_counts=True)
        found = dict(zip(names.tolist(), counts.tolist(), strict=True))
        return {name: found.get(name, 0) for name in sorted(set(found) | set(self.parts))}


#: The parts of a reference as :func:`fair_reference` builds it.
PARTS = ("grid", "sample")


def front_faces(problem: Any, X: np.ndarray, *, within: float = 0.02,
                share: float = 0.05) -> list[tuple[int, str]]:
    """Faces of the box that at least `share` of the designs `X` lie near.

    Parameters
    ----------
    problem : Problem
        Gives the box.
    X : ndarray, shape (m, q)
        Designs (a front's).
    within : float
        "Near": within this fraction of the box's extent.
    share : float
        Smallest share of the designs that makes a face count.

    Returns
    -------
    list of (axis, "lo" | "hi")
    """
    lo, hi = problem.bounds[:, 0], problem.bounds[:, 1]
    margin = within * (hi - lo)
    faces = []
    for axis in range(problem.bounds.shape[0]):
        if np.mean(X[:, axis] <= lo[axis] + margin[axis]) >= share:
            faces.append((axis, "lo"))
        if np.mean(X[:, axis] >= hi[axis] - margin[axis]) >= share:
            faces.append((axis, "hi"))
    return faces


def sobol_sample(bounds: np.ndarray, log2_n: int, faces: list[tuple[int, str]], *,
                 face_share: float = 0.5, within: float = 0.02, seed: int = 0) -> np.ndarray:
    """``2^log2_n`` designs: a scrambled Sobol sequence in the box, a share of it near faces.

    Parameters
    ----------
    bounds : ndarray, shape (q, 2)
        The box.
    log2_n : int
        The sample has ``2^log2_n`` designs (Sobol sequences are balanced at powers of 2).
    faces : list of (axis, "lo" | "hi")
        Faces to concentrate a share of the sample near.
    face_share : float
        Share of the sample near the faces, split evenly between them.
    within : float
        "Near" a face: within this fraction of the box's extent of it.
    seed : int
        Seed of the scrambling.

    Returns
    -------
    ndarray, shape (2^log2_n, q)
    """
    lo, hi = bounds[:, 0], bounds[:, 1]
    U = qmc.Sobol(d=bounds.shape[0], scramble=True, seed=seed).random_base2(int(log2_n))
    for axis, side, rows in face_rows(U.shape[0], faces, face_share):
        depth = within * U[rows, axis]
        U[rows, axis] = 1.0 - depth if side == "hi" else depth
    return lo + (hi - lo) * U


def face_rows(n: int, faces: Sequence[tuple[int, str]], face_share: float
              ) -> list[tuple[int, str, np.ndarray]]:
    """Which rows of an `n`-design sample to move near each face: `face_share` split evenly.

    Parameters
    ----------
    n : int
        Designs in the sample.
    faces : sequence of (axis, "lo" | "hi")
        The faces.
    face_share : float
        Share of the sample near the faces together.

    Returns
    -------
    list of (axis, side, rows)
        One entry per face, its rows consecutive and disjoint from the others'.
    """
    n_face = int(round(face_share * n)) if faces else 0
    return [(axis, side, np.arange(i * n_face // len(faces), (i + 1) * n_face // len(faces)))
            for i, (axis, side) in enumerate(faces)]


def _cache_dir() -> Path:
    return Path(os.environ.get("SCMPAPER_CACHE", Path.home() / ".cache" / "scmpaper"))


def _key(problem: Any, params: dict[str, Any]) -> str:
    probes = sobol_sample(problem.bounds, 3, [], seed=12345)
    values = np.asarray(problem.evaluate(probes), dtype=float)
    desc = {"version": __version__, "format": 2, "params": params,  # 2: a per-point origin
            "problem": [getattr(problem, a, None) for a in ("name", "objective_names",
                                                             "overshoot")],
            "bounds": np.asarray(problem.bounds).tolist(),
            "probe": [float(f"{v:.12g}") for v in values.ravel()]}
    return hashlib.sha1(json.dumps(desc, sort_keys=True, default=str).encode()).hexdigest()[:16]


def fair_reference(problem: Any, divisions: tuple[int, ...], *, log2_sample: int = 20,
                   faces: list[tuple[int, str]] | None = None, face_share: float = 0.5,
                   within: float = 0.02, seed: int = 0, cache: bool = True,
                   progress: bool = False) -> FairReference:
    """The grid and sample parts of a fair reference front, from a seed (cached on disk).

    Parameters
    ----------
    problem : Problem
        The problem (``evaluate``, ``bounds``).
    divisions : tuple of int
        The fine grid whose every centre is part of the reference (e.g. SCM's finest grid).
    log2_sample : int
        The off-lattice sample has ``2^log2_sample`` designs (20: 1,048,576).
    faces : list of (int, str), optional
        Faces to concentrate half the sample near; default: the faces the grid's front lies
        on (:func:`front_faces`).
    face_share, within, seed
        See :func:`sobol_sample`.
    cache : bool
        Read and write the cache (``$SCMPAPER_CACHE`` or ``~/.cache/scmpaper``).
    progress : bool
        Progress bar of the grid's brute force.

    Returns
    -------
    FairReference
        Add the methods' outputs with :meth:`FairReference.including`.
    """
    params = {"divisions": [int(d) for d in divisions], "log2_sample": int(log2_sample),
              "faces": faces, "face_share": face_share, "within": within, "seed": seed}
    path = _cache_dir() / f"reference-{_key(problem, params)}.npz" if cache else None
    if path is not None and path.is_file():
        with np.load(path, allow_pickle=False) as z:
            return FairReference(z["front"], z["designs"], z["origin"], int(z["n_evaluations"]),
                                 0.0, str(z["description"]),
                                 [(int(a), str(s)) for a, s in z["faces"]], PARTS)
    t0 = time.perf_counter()
    truth = brute_force(problem.evaluate, problem.bounds, divisions, progress=progress)
    grid_X = truth.grid.centres(truth.cells)
    if faces is None:
        faces = front_faces(problem, grid_X, within=within)
    X = sobol_sample(problem.bounds, log2_sample, faces, face_share=face_share, within=within,
                     seed=seed)
    F = np.vstack([problem.evaluate(X[i:i + 200_000]) for i in range(0, len(X), 200_000)])
    F = np.where(np.isnan(F), np.inf, F)
    keep = nondominated(F)
    designs = np.vstack([grid_X, X[keep]])
    front = np.vstack([truth.front, F[keep]])
    origin = np.repeat(PARTS, [truth.cells.size, int(keep.sum())])
    nd = nondominated(front)
    grid_name = "x".join(map(str, truth.grid.divisions.tolist()))
    face_text = ", ".join(f"axis {a} {s}" for a, s in faces) or "none"
    ref = FairReference(front[nd], designs[nd], origin[nd], truth.n_evaluations + X.shape[0],
                        time.perf_counter() - t0,
                        f"every centre of the {grid_name} grid ({truth.n_evaluations:,}) and "
                        f"{X.shape[0]:,} scrambled-Sobol designs (seed {seed}), half near the "
                        f"faces {face_text}", faces, PARTS)
    if path is not None:
        buf = io.BytesIO()
        np.savez(buf, front=ref.front, designs=ref.designs, origin=ref.origin,
                 n_evaluations=ref.n_evaluations, description=ref.description,
                 faces=np.array([[a, s] for a, s in faces], dtype=str).reshape(-1, 2))
        atomic_write(path, buf.getvalue())
    return ref
