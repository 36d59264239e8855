"""Many runs of the evolutionary baselines in worker processes, and their quality.

A comparison at equal cost runs each algorithm over several seeds and budgets. A
:class:`Campaign` sends those runs to a pool of worker processes (``spawn``: each worker
builds its own problem, since a python-control system does not pickle), so that the main
process can compute the reference fronts meanwhile; :meth:`Campaign.quality` then measures
every checkpoint of every run against its reference (hypervolume in the main process,
IGD+ in the workers, largest fronts first). :func:`summary` and :func:`curves` reduce the
runs of one algorithm to the numbers and curves a table or a figure shows.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import moocore
import numpy as np

from .._progress import report
from .baseline import History, run_moea_built
from .quality import ReferenceFront, median_iqr

#: A run's name: (campaign key, algorithm, seed).
RunKey = tuple[str, str, int]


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
    """Median and interquartile range over the seeds of one algorithm at one budget.

    Attributes
    ----------
    n_seeds : int
        Runs (seeds) summarised.
    n_evaluations : int
        Evaluations of each run.
    n_points : float
        Median number of points of the final fronts.
    hv, hv_iqr : float
        Median and IQR of the final HV ratio.
    igd, igd_iqr : float
        Median and IQR of the final IGD+.
    seconds : float
        Median wall time of a run in its worker.
    """

    n_seeds: int
    n_evaluations: int
    n_points: float
    hv: float
    hv_iqr: float
    igd: float
    igd_iqr: float
    seconds: float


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

    Examples
    --------
    ``with Campaign(2) as c: c.submit("42", pid_oscillator, "nsga2", 4320, seed=0)``, then
    ``c.outcomes()`` and ``c.quality({"42": ReferenceFront(...)})``.
    """

    def __init__(self, workers: int = 2) -> None:
        self._pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))
        self._jobs: dict[RunKey, tuple[Future, int]] = {}  # the run and its budget
        self._outcomes: dict[RunKey, Outcome] = {}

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
        self._outcomes.pop((key, algorithm, seed), None)  # a run submitted again runs again
        self._jobs[key, algorithm, seed] = (
            self._pool.submit(_timed_run, build, algorithm, budget, seed, options), int(budget))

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
        return {k: self._outcomes[k] for k in self._jobs}  # in the order of submission

    def quality(self, references: Mapping[str, ReferenceFront]) -> dict[RunKey, np.ndarray]:
        """(HV ratio, IGD+) at every checkpoint of every run, against its key's reference.

        Parameters
        ----------
        references : mapping of str to ReferenceFront
            The reference front of each campaign key.

        Returns
        -------
        dict
            Per run an array (c, 2): rows are the checkpoints, the last one the run's
            final front.
        """
        outcomes = self.outcomes()
        scaled = {k: [references[k[0]].scale_finite(F) for _, F in o.history]
                  for k, o in outcomes.items()}
        order = sorted(((k, j) for k in scaled for j in range(len(scaled[k]))),
                       key=lambda kj: -scaled[kj[0]][kj[1]].shape[0])
        igd = {kj: self._pool.submit(moocore.igd_plus, scaled[kj[0]][kj[1]],
                                     ref=references[kj[0][0]].igd_front) for kj in order}
        return {k: np.array([(references[k[0]].hv_ratio(A), igd[k, j].result())
                             for j, A in enumerate(fronts)])
                for k, fronts in scaled.items()}


def _keys(outcomes: Mapping[RunKey, Outcome], key: str, algorithm: str) -> list[RunKey]:
    keys = [k for k in outcomes if k[0] == key and k[1] == algorithm]
    if not keys:
        raise ValueError(f"no run of {algorithm!r} under key {key!r}")
    return keys


def summary(outcomes: Mapping[RunKey, Outcome], quality: Mapping[RunKey, np.ndarray],
            key: str, algorithm: str) -> Summary:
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

    Returns
    -------
    Summary
    """
    keys = _keys(outcomes, key, algorithm)
    q = np.array([quality[k][-1] for k in keys])
    (hv, hv_iqr), (igd, igd_iqr) = median_iqr(q[:, 0]), median_iqr(q[:, 1])
    return Summary(len(keys), outcomes[keys[0]].n_evaluations,
                   float(np.median([outcomes[k].F.shape[0] for k in keys])), hv, hv_iqr,
                   igd, igd_iqr, float(np.median([outcomes[k].seconds for k in keys])))


def curves(outcomes: Mapping[RunKey, Outcome], quality: Mapping[RunKey, np.ndarray],
           key: str, algorithm: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quality against evaluations of one algorithm's runs under `key`.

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

    Returns
    -------
    n : ndarray, shape (c,)
        Evaluations at the checkpoints.
    hv, igd : ndarray, shape (seeds, c)
        HV ratio and IGD+ of every seed at every checkpoint.
    """
    keys = _keys(outcomes, key, algorithm)
    n = np.array([c for c, _ in outcomes[keys[0]].history])
    q = np.array([quality[k] for k in keys])
    return n, q[:, :, 0], q[:, :, 1]


def outputs(outcomes: Mapping[RunKey, Outcome], key: str
            ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The final archive of every run under `key`, named ``"<algorithm> seed <s>"``.

    Parameters
    ----------
    outcomes : mapping
        From :meth:`Campaign.outcomes`.
    key : str
        Campaign key.

    Returns
    -------
    dict of str to (X, F)
        Ready for :meth:`scmpaper.evaluation.reference.FairReference.including`.
    """
    return {f"{alg} seed {seed}": (o.X, o.F) for (k, alg, seed), o in outcomes.items()
            if k == key}
