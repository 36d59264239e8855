"""Plain-text tables of the comparison of notebook 04 and ``bench/bench_fair_comparison.py``.

* :class:`QualityRow`, :func:`quality_rows` and :func:`format_quality`: each method's
  hypervolume ratio and IGD+ against a reference front (median and IQR over the seeds for
  the evolutionary algorithms);
* :func:`format_goal`: a method against the best baseline's median;
* :func:`format_descent`: what the continuous descent phase did, and why its designs stopped;
* :func:`format_sources`: where a fair reference's points came from.

The figures of the same comparison are in :mod:`scmpaper.show.comparison_figures`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..cellmapping.hybrid import SCMDescent
from ..cellmapping.polish import STOPS
from ..evaluation import campaign
from ..evaluation.quality import ReferenceFront
from ..evaluation.reference import FairReference


@dataclass
class QualityRow:
    """One method in a quality table; IQRs and seconds only for a set of seeds.

    Attributes
    ----------
    name : str
        Row label of the method.
    n_evaluations : int
        Objective evaluations used.
    n_points : float
        Points of the front (the median over the seeds for a set of runs).
    hv : float
        HV ratio to the reference front (median over the seeds).
    igd : float
        IGD+ to the reference front (median over the seeds).
    hv_iqr, igd_iqr : float or None
        Interquartile ranges over the seeds; None for a single run, printed without them.
    seconds : float or None
        Median wall seconds per run, for the optional column.
    """

    name: str
    n_evaluations: int
    n_points: float
    hv: float
    igd: float
    hv_iqr: float | None = None
    igd_iqr: float | None = None
    seconds: float | None = None


def format_quality(rows: Sequence[QualityRow], name_width: int = 22,
                   seconds: bool = False) -> str:
    """Methods against a reference front: evaluations, points, HV ratio and IGD+.

    Parameters
    ----------
    rows : sequence of QualityRow
        A row with IQRs prints ``median [IQR]``.
    name_width : int
        Width of the method column.
    seconds : bool
        Add a column of wall seconds per run.

    Returns
    -------
    str
    """
    w = name_width
    head = f"{'method':{w}s} {'evals':>7s} {'points':>7s}  {'HV / HV_ref':>20s}  {'IGD+':>22s}"
    lines = [head + (f"  {'s/run':>10s}" if seconds else "")]
    for r in rows:
        if r.hv_iqr is None:
            line = (f"{r.name:{w}s} {r.n_evaluations:7d} {r.n_points:7.0f}  {r.hv:20.5f}  "
                    f"{r.igd:22.3e}")
        else:
            line = (f"{r.name:{w}s} {r.n_evaluations:7d} {r.n_points:7.0f}  {r.hv:9.5f} "
                    f"[{r.hv_iqr:8.5f}]  {r.igd:10.3e} [{r.igd_iqr:9.2e}]")
        if seconds:
            line += f"  {r.seconds:10.1f}" if r.seconds is not None else f"  {'':>10s}"
        lines.append(line)
    return "\n".join(lines)


def quality_rows(reference: ReferenceFront, single: Mapping[str, tuple[int, np.ndarray]],
                 outcomes: Mapping, quality: Mapping, key: str,
                 algorithms: Mapping[str, str]) -> list[QualityRow]:
    """Rows of a comparison at equal cost: single runs (SCM), then each algorithm's seeds.

    Parameters
    ----------
    reference : ReferenceFront
        The reference front the quality is measured against.
    single : mapping of str to (int, ndarray)
        Deterministic runs by row name: evaluations used and the front returned (an SCM
        result's ``(n_evaluations, pareto_front)``, an SCM + descent run's
        ``(n_evaluations, F)``).
    outcomes, quality : mapping
        From :class:`scmpaper.evaluation.campaign.Campaign`.
    key : str
        The campaign key of the algorithms' runs.
    algorithms : mapping of str to str
        Algorithm name to row label.

    Returns
    -------
    list of QualityRow
    """
    rows = [QualityRow(name, int(n), F.shape[0], *reference.quality(F))
            for name, (n, F) in single.items()]
    for alg, label in algorithms.items():
        s = campaign.summary(outcomes, quality, key, alg)
        iqr = (s.hv_iqr, s.igd_iqr) if s.n_seeds > 1 else (None, None)
        rows.append(QualityRow(f"{label} ({s.n_seeds} seed{'s' if s.n_seeds > 1 else ''})",
                               s.n_evaluations, s.n_points, s.hv, s.igd, *iqr,
                               seconds=s.seconds))
    return rows


def format_goal(rows: Sequence[QualityRow], ours: str, igd_factor: float = 10.0) -> str:
    """Does `ours` reach the best baseline's median HV ratio, with a tenth of its IGD+?

    Parameters
    ----------
    rows : sequence of QualityRow
        From :func:`quality_rows`; the baselines are the rows with IQRs (sets of seeds).
    ours : str
        Name of the row measured against them.
    igd_factor : float
        How many times lower than the best baseline's IGD+ the goal asks for.

    Returns
    -------
    str
        Two lines, each with the numbers, the margin and "met" or "not met".
    """
    mine = next(r for r in rows if r.name == ours)
    baselines = [r for r in rows if r.hv_iqr is not None]
    hv = max(baselines, key=lambda r: r.hv)
    igd = min(baselines, key=lambda r: r.igd)
    return "\n".join([
        f"HV ratio: {ours} {mine.hv:.5f}, best baseline {hv.name} {hv.hv:.5f}: "
        f"{'met' if mine.hv >= hv.hv else 'not met'} ({mine.hv - hv.hv:+.5f})",
        f"IGD+: {ours} {mine.igd:.3e}, best baseline {igd.name} {igd.igd:.3e}: ratio "
        f"{mine.igd / igd.igd:.2f}, {'met' if mine.igd * igd_factor <= igd.igd else 'not met'}"
        f" (goal: at most {1 / igd_factor:.2f})"])


def format_descent(runs: Mapping[str, SCMDescent]) -> str:
    """What the descent phase after SCM did: evaluations, steps, why the designs stopped.

    Parameters
    ----------
    runs : mapping of str to SCMDescent
        From :func:`scmpaper.cellmapping.hybrid.scm_descent`, by name.

    Returns
    -------
    str
    """
    lines = [f"{'run':22} {'SCM evals':>9} {'descent':>8} {'total':>8} {'starts':>7} "
             f"{'moved':>6} {'steps':>6} {'critical':>8} {'no step':>8} {'budget':>7} "
             f"{'archive':>8}"]
    for name, r in runs.items():
        p = r.polished
        stops = {s: int(np.sum(p.stop == s)) for s in STOPS}
        lines.append(f"{name:22} {r.scm.n_evaluations:>9} {p.n_evaluations:>8} "
                     f"{r.n_evaluations:>8} {p.X0.shape[0]:>7} {int(np.sum(p.steps > 0)):>6} "
                     f"{int(p.steps.sum()):>6} {stops['critical']:>8} {stops['no step']:>8} "
                     f"{stops['budget']:>7} {r.F.shape[0]:>8}")
    return "\n".join(lines)


def format_sources(reference: FairReference, labels: Mapping[str, str]) -> str:
    """Where the points of a fair reference front came from, the seeds of a method together.

    Parameters
    ----------
    reference : FairReference
        With the methods' outputs included (names ``"<method> seed <s>"`` for seeds).
    labels : mapping of str to str
        Display name of each source or method (``"nsga2"`` -> ``"NSGA-II"``); others keep
        their names.

    Returns
    -------
    str
    """
    total: dict[str, list[int]] = {}
    for name, n in reference.sources.items():
        method = name.split(" seed ")[0]
        total.setdefault(method, []).append(n)
    m = reference.front.shape[0]
    lines = [f"{'source':28} {'points':>8} {'share':>7}"]
    for method, ns in total.items():
        label = labels.get(method, method) + (f" ({len(ns)} seeds)" if len(ns) > 1 else "")
        lines.append(f"{label:28} {sum(ns):>8} {100 * sum(ns) / m:>6.1f}%")
    lines.append(f"{'reference front':28} {m:>8}")
    return "\n".join(lines)
