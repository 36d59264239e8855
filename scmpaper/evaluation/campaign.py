"""Many runs of the evolutionary baselines in worker processes, and their quality.

A comparison at equal cost runs each algorithm over several seeds and budgets. A
:class:`Campaign` sends those runs to a pool of worker processes (``spawn``: each worker
builds its own problem, since a python-control system does not pickle), so that the main
process can build the held-out reference fronts meanwhile; :meth:`Campaign.quality` then
scores every checkpoint of every run against its yardstick, in both scales (hypervolume in
the main process, IGD+ in the workers, largest fronts first). A judged run's seed is below
:data:`scmpaper.evaluation.reference.HELD_OUT_SEEDS`: the seeds above are the references'.
:func:`summary` and :func:`curves` reduce the runs of one algorithm to the numbers and
curves a table or a figure shows.
"""

from __future__ import annotations

import functools
import hashlib
import json
import multiprocessing
import os
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import moocore
import numpy as np

from .._arithmetic import code_paths
from .._progress import report
from . import cache
from .baseline import History, run_moea_built
from .quality import Quality, Score, Yardstick, median_iqr
from .reference import HELD_OUT_SEEDS

#: A run's name: (campaign key, algorithm, seed).
RunKey = tuple[str, str, int]
#: Quality against evaluations: evaluations (c,), HV shortfalls (seeds, c) and IGD+
#: (seeds, c), as :func:`curves` returns them.
Curve = tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass
class Outcome:
    """One finished run: its archive (X, F), its history and its wall time in the worker.

    Attributes
    ----------
    X : ndarray, shape (m, q)
        Non-dominated designs the run returned.
    F : ndarray, shape (m, k)
        Their objective values.
    history : History
        ``(evaluations so far, non-dominated objective vectors so far)`` per checkpoint, as
        :func:`scmpaper.evaluation.baseline.run_moea` records it.
    seconds : float
        Wall time of the run in the worker.
    n_evaluations : int
        Evaluations the run used (its last checkpoint).
    """

    X: np.ndarray
    F: np.ndarray
    history: History
    seconds: float

    @property
    def n_evaluations(self) -> int:
        """Evaluations the run used (its last checkpoint)."""
        return int(self.history[-1][0])


@dataclass
class Summary:
    """Median and interquartile range over the seeds of one algorithm at one budget, one scale.

    Attributes
    ----------
    scale : str
        ``"region"`` or ``"full range"`` (:data:`scmpaper.evaluation.quality.SCALES`).
    n_seeds : int
        Runs (seeds) summarised.
    n_evaluations : int
        Evaluations of each run.
    n_points : float
        Median number of points of the final fronts (their archives).
    n_scored : float
        Median number of those points scored (finite, in the scale's region).
    hv, hv_iqr : float
        Median and IQR of the final HV ratio.
    shortfall, shortfall_iqr : float
        Median and IQR of the final HV shortfall ``1 - HV / HV_ref``.
    igd, igd_iqr : float
        Median and IQR of the final IGD+ (to the thinned reference).
    seconds : float
        Median wall time of a run in its worker.
    """

    scale: str
    n_seeds: int
    n_evaluations: int
    n_points: float
    n_scored: float
    hv: float
    hv_iqr: float
    shortfall: float
    shortfall_iqr: float
    igd: float
    igd_iqr: float
    seconds: float


def _describe(build: Callable[[], Any]) -> str:
    """A builder by name (and a partial's arguments): the same in every process."""
    if isinstance(build, functools.partial):
        return f"{_describe(build.func)}{build.args!r}{sorted(build.keywords.items())!r}"
    return f"{getattr(build, '__module__', '')}.{getattr(build, '__qualname__', repr(build))}"


def _save(path: Path, fingerprint: str, o: Outcome) -> None:
    arrays = {"X": o.X, "F": o.F, "history_n": np.array([n for n, _ in o.history]),
              "history_rows": np.array([F.shape[0] for _, F in o.history]),
              "history_F": np.vstack([F for _, F in o.history])}
    cache.save(path, arrays, {"seconds": o.seconds}, fingerprint)


def _load(path: Path, fingerprint: str) -> Outcome | None:
    found = cache.load(path, fingerprint, rows=("X", "F"))
    if found is None:
        return None
    a, meta = found
    cuts = np.cumsum(a["history_rows"])[:-1]
    history = list(zip(a["history_n"].tolist(), np.split(a["history_F"], cuts), strict=True))
    return Outcome(a["X"], a["F"], history, float(meta["seconds"]))


def _timed_run(build: Callable[[], Any], algorithm: str, budget: int, seed: int,
               options: dict[str, Any]) -> Outcome:
    t0 = time.perf_counter()
    X, F, history = run_moea_built(build, algorithm, budget, seed, **options)
    return Outcome(X, F, history, time.perf_counter() - t0)


class Campaign:
    """A pool of worker processes running :func:`scmpaper.evaluation.baseline.run_moea`.

    Parameters
    ----------
    workers : int
        Worker processes (``spawn`` context).
    store : path-like, optional
        A folder keeping every finished run (verified, :mod:`scmpaper.evaluation.cache`):
        a run submitted again with the same builder, algorithm, budget, seed and options is
        read from it instead of run, so that a long campaign can be interrupted and resumed
        (and on the same arithmetic's code paths, :func:`scmpaper._arithmetic.code_paths`:
        a run on other paths can come out different).

    Examples
    --------
    ``with Campaign(2) as c: c.submit("42", pid_oscillator, "nsga2", 4320, seed=0)``, then
    ``c.outcomes()`` and ``c.quality({"42": reference.yardstick()})`` with a held-out
    reference (:func:`scmpaper.evaluation.reference.held_out_reference`).
    """

    def __init__(self, workers: int = 2, store: str | os.PathLike | None = None) -> None:
        self._pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))
        self._jobs: dict[RunKey, tuple[Future | None, int]] = {}  # the run and its budget
        self._outcomes: dict[RunKey, Outcome] = {}
        self._store = None if store is None else Path(store)
        self._stored: dict[RunKey, tuple[Path, str]] = {}

    def __enter__(self) -> Campaign:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop the workers (queued runs are cancelled)."""
        self._pool.shutdown(cancel_futures=True)

    def submit(self, key: str, build: Callable[[], Any], algorithm: str, budget: int,
               seed: int, **options: Any) -> None:
        """Queue one run; submit the longest runs first, they start first.

        Parameters
        ----------
        key : str
            Name of the comparison the run belongs to (a problem and budget).
        build : callable
            Module-level builder of the problem (it runs in the worker).
        algorithm : str
            See :func:`scmpaper.evaluation.baseline.make_algorithm`.
        budget : int
            Objective evaluations of the run.
        seed : int
            Seed of the run.
        **options
            Further arguments of :func:`scmpaper.evaluation.baseline.run_moea`
            (``pop_size``, ``n_history``, ``constraint``, ...).
        """
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not (
                0 <= seed < HELD_OUT_SEEDS):
            raise ValueError(f"seed of a judged run must be a whole number in [0, "
                             f"{HELD_OUT_SEEDS}); seeds from {HELD_OUT_SEEDS} on are held out "
                             f"for reference fronts; got {seed!r}")
        k = (key, algorithm, seed)
        self._outcomes.pop(k, None)  # a run submitted again runs again (or is read again)
        if self._store is not None:
            what = json.dumps([key, _describe(build), algorithm, int(budget), int(seed),
                               sorted(options.items()), code_paths()], default=str)
            fingerprint = hashlib.sha256(what.encode()).hexdigest()
            path = self._store / f"run-{fingerprint[:20]}.npz"
            self._stored[k] = (path, fingerprint)
            found = _load(path, fingerprint)
            if found is not None:
                self._outcomes[k] = found
                self._jobs[k] = (None, int(budget))
                return
        self._jobs[k] = (self._pool.submit(_timed_run, build, algorithm, budget, seed, options),
                         int(budget))

    def outcomes(self) -> dict[RunKey, Outcome]:
        """Wait for every run and return its outcome, keyed by (key, algorithm, seed).

        Each run is reported once, as it finishes, to a book build's terminal
        (:func:`scmpaper._progress.report`: algorithm, seed, budget, time).
        """
        pending = {f: (k, budget) for k, (f, budget) in self._jobs.items()
                   if k not in self._outcomes}
        for n, f in enumerate(as_completed(pending), 1):
            ((key, algorithm, seed), budget), o = pending[f], f.result()
            report(f"{algorithm}, seed {seed}, budget {budget} ({key}): "
                   f"{o.seconds:.1f} s [{n}/{len(pending)} runs]")
            self._outcomes[key, algorithm, seed] = o
            if (key, algorithm, seed) in self._stored:
                _save(*self._stored[key, algorithm, seed], o)
        return {k: self._outcomes[k] for k in self._jobs}  # in the order of submission

    def quality(self, yardsticks: Mapping[str, Yardstick]) -> dict[RunKey, list[Score]]:
        """The score of every checkpoint of every run, against its key's yardstick.

        Parameters
        ----------
        yardsticks : mapping of str to Yardstick
            The yardstick of each campaign key (a held-out reference's).

        Returns
        -------
        dict
            Per run a list of :class:`scmpaper.evaluation.quality.Score`, one per checkpoint,
            the last one the run's final archive. IGD+ is computed in the workers, largest
            fronts first; the hypervolume here.
        """
        outcomes = self.outcomes()
        jobs = {}  # (run, checkpoint, scale) -> normalised front
        for k, o in outcomes.items():
            for j, (_, F) in enumerate(o.history):
                for name, ref in yardsticks[k[0]].scales.items():
                    jobs[k, j, name] = ref.scale_finite(F)
        igd = {job: self._pool.submit(moocore.igd_plus, A,
                                      ref=yardsticks[job[0][0]].scales[job[2]].igd_front)
               for job, A in sorted(jobs.items(), key=lambda kv: -kv[1].shape[0])
               if A.shape[0]}

        def measure(k: RunKey, j: int, name: str) -> Quality:
            A = jobs[k, j, name]
            return yardsticks[k[0]].scales[name].measure(
                A, igd[k, j, name].result() if A.shape[0] else np.inf)

        return {k: [Score(measure(k, j, "region"), measure(k, j, "full range"))
                    for j in range(len(o.history))] for k, o in outcomes.items()}


def _keys(outcomes: Mapping[RunKey, Outcome], key: str, algorithm: str) -> list[RunKey]:
    keys = [k for k in outcomes if k[0] == key and k[1] == algorithm]
    if not keys:
        raise ValueError(f"no run of {algorithm!r} under key {key!r}")
    return keys


def summary(outcomes: Mapping[RunKey, Outcome], quality: Mapping[RunKey, list[Score]],
            key: str, algorithm: str, scale: str = "region") -> Summary:
    """Final quality of one algorithm's runs under `key`, as median and IQR over the seeds.

    Parameters
    ----------
    outcomes : mapping
        From :meth:`Campaign.outcomes`.
    quality : mapping
        From :meth:`Campaign.quality`.
    key : str
        Campaign key.
    algorithm : str
        Algorithm name.
    scale : {"region", "full range"}
        Which scale of the yardstick.

    Returns
    -------
    Summary
    """
    keys = _keys(outcomes, key, algorithm)
    q = np.array([quality[k][-1].of(scale) for k in keys])
    (hv, hv_iqr), (sf, sf_iqr), (igd, igd_iqr) = (median_iqr(q[:, j]) for j in range(3))
    return Summary(scale, len(keys), outcomes[keys[0]].n_evaluations,
                   float(np.median([outcomes[k].F.shape[0] for k in keys])),
                   float(np.median(q[:, 3])), hv, hv_iqr, sf, sf_iqr, igd, igd_iqr,
                   float(np.median([outcomes[k].seconds for k in keys])))


def curves(outcomes: Mapping[RunKey, Outcome], quality: Mapping[RunKey, list[Score]],
           key: str, algorithm: str, scale: str = "region") -> Curve:
    """Shortfall and IGD+ against evaluations of one algorithm's runs under `key`.

    Parameters
    ----------
    outcomes : mapping
        From :meth:`Campaign.outcomes`.
    quality : mapping
        From :meth:`Campaign.quality`.
    key : str
        Campaign key.
    algorithm : str
        Algorithm name.
    scale : {"region", "full range"}
        Which scale of the yardstick.

    Returns
    -------
    n : ndarray, shape (c,)
        Evaluations at the checkpoints.
    shortfall, igd : ndarray, shape (seeds, c)
        HV shortfall and IGD+ of every seed at every checkpoint.
    """
    keys = _keys(outcomes, key, algorithm)
    n = np.array([c for c, _ in outcomes[keys[0]].history])
    q = np.array([[s.of(scale)[1:3] for s in quality[k]] for k in keys])
    return n, q[:, :, 0], q[:, :, 1]
