"""Quality of approximation fronts against a reference front, as the comparisons report it.

Notebook 04 and ``bench/bench_moea_full_budget.py`` measure every front the same way: in
objectives normalised by the reference front's ideal and nadir points, the hypervolume as
a ratio to the reference front's (reference point 1.1 in every normalised objective) and
IGD+ to the reference front, both with moocore (exact, in C; cross-checked against
:mod:`scmpaper.evaluation.indicators` in the tests), and a set of runs as median and interquartile
range.
"""

from __future__ import annotations

import moocore
import numpy as np

from .normalisation import ideal_nadir, normalise

#: Hypervolume reference point, in normalised objectives.
REF_POINT = np.full(3, 1.1)


class ReferenceFront:
    """A reference front with its normalisation and its hypervolume.

    Parameters
    ----------
    front : ndarray, shape (m, k)
        The reference front (finite rows), e.g. a brute-force ground truth.
    ref_point : ndarray, shape (k,)
        Hypervolume reference point in normalised objectives.
    igd_points : int, optional
        IGD+ is a mean over the reference points: for a reference front larger than this it
        is taken over a fixed random subset of this many of them (seed 0, the same for every
        front measured), an unbiased estimate that keeps IGD+ of fronts of 10^5 points
        against 10^6 reference points affordable. The hypervolume always uses the whole
        front. None: every point.

    Attributes
    ----------
    igd_front : ndarray
        The normalised reference points IGD+ is measured against.
    """

    def __init__(self, front: np.ndarray, ref_point: np.ndarray = REF_POINT,
                 igd_points: int | None = None) -> None:
        front = np.asarray(front, dtype=float)
        if front.ndim != 2 or front.shape[0] == 0 or not np.all(np.isfinite(front)):
            raise ValueError(f"front must be a non-empty finite (m, k) array; got {front.shape}")
        self.ref_point = np.asarray(ref_point, dtype=float)
        self.ideal, self.nadir = ideal_nadir(front)
        self.front = self.scale(front)
        self.hv = moocore.hypervolume(self.front, ref=self.ref_point)
        self.igd_front = self.front
        if igd_points is not None and self.front.shape[0] > igd_points:
            pick = np.random.default_rng(0).choice(self.front.shape[0], int(igd_points),
                                                   replace=False)
            self.igd_front = self.front[np.sort(pick)]

    def scale(self, F: np.ndarray) -> np.ndarray:
        """Objectives normalised so that the ideal maps to 0 and the nadir to 1.

        Parameters
        ----------
        F : array_like, shape (n, k)
            Objective values; NaN and inf pass through unchanged.

        Returns
        -------
        ndarray, shape (n, k)
            See :func:`scmpaper.evaluation.normalisation.normalise`.
        """
        return normalise(F, self.ideal, self.nadir)

    def scale_finite(self, F: np.ndarray) -> np.ndarray:
        """The finite rows of a front, normalised.

        Parameters
        ----------
        F : array_like, shape (n, k)
            Objective values; rows holding NaN or inf are dropped.

        Returns
        -------
        ndarray, shape (m, k)
            The m finite rows, normalised as by :meth:`scale`.
        """
        F = np.asarray(F, dtype=float)
        return self.scale(F[np.all(np.isfinite(F), axis=1)])

    def hv_ratio(self, A: np.ndarray) -> float:
        """Hypervolume of a normalised front as a ratio to the reference front's.

        Parameters
        ----------
        A : ndarray, shape (m, k)
            A front already normalised (e.g. by :meth:`scale_finite`).

        Returns
        -------
        float
            ``HV(A) / HV(reference)``, both with reference point :attr:`ref_point`.
        """
        return float(moocore.hypervolume(A, ref=self.ref_point) / self.hv)

    def quality(self, F: np.ndarray) -> tuple[float, float]:
        """(HV ratio, IGD+) of a front in the normalised objectives.

        Parameters
        ----------
        F : array_like, shape (n, k)
            A front in the problem's own objectives; rows that are not finite are dropped.

        Returns
        -------
        hv_ratio, igd_plus : float
            See :meth:`hv_ratio`; IGD+ to the normalised reference front (its subset
            :attr:`igd_front`).
        """
        A = self.scale_finite(F)
        return self.hv_ratio(A), float(moocore.igd_plus(A, ref=self.igd_front))

    def curve(self, history: list[tuple[int, np.ndarray]]
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The quality of one run at its checkpoints, as a curve of one seed.

        Parameters
        ----------
        history : list of (int, ndarray)
            ``(evaluations so far, front then)`` per checkpoint.

        Returns
        -------
        n : ndarray, shape (c,)
            Evaluations at the checkpoints.
        hv, igd : ndarray, shape (1, c)
            HV ratio and IGD+ at each checkpoint.
        """
        q = np.array([self.quality(F) for _, F in history])
        return np.array([n for n, _ in history]), q[None, :, 0], q[None, :, 1]


def median_iqr(values: np.ndarray) -> tuple[float, float]:
    """Median and interquartile range of a list of numbers (a set of seeds).

    Parameters
    ----------
    values : array_like, shape (n,)
        One number per run.

    Returns
    -------
    median, iqr : float
        The median and ``q3 - q1`` (25th and 75th percentiles, linear interpolation).
    """
    q1, med, q3 = np.percentile(np.asarray(values, dtype=float), [25, 50, 75])
    return float(med), float(q3 - q1)
