"""Plain-text tables of the comparisons: notebook 04 (and its benchmark) and notebook 06.

* :class:`QualityRow`, :func:`quality_rows` and :func:`format_quality`: each method's
  hypervolume ratio and IGD+ against a reference front (median and IQR over the seeds for
  the evolutionary algorithms);
* :func:`format_goal`: a method against the best baseline's median;
* :func:`format_descent`: what the continuous descent phase did, and why its designs stopped;
* :func:`format_sources`: where a fair reference's points came from;
* :func:`format_ladder_costs`, :func:`format_ladder_quality`, :func:`format_added_variables`:
  notebook 06's ladder of 3 to 6 design variables, SCM against NSGA-II at each.

The figures of the same comparison are in :mod:`scmpaper.show.comparison_figures`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..cellmapping.hybrid import SCMDescent
from ..cellmapping.polish import STOPS
from ..cellmapping.scm import SCMResult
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


# ------------------------------------------------------- notebook 06: the ladder of q values

def format_ladder_costs(runs: Mapping[int, SCMResult]) -> str:
    """Cells, candidates and Pareto cells of each round of SCM for each number of variables.

    Parameters
    ----------
    runs : mapping of int to SCMResult
        One run with one refinement round per number of design variables q.

    Returns
    -------
    str
    """
    lines = [f"{'q':>2s} {'first grid':>10s} {'candidates':>11s} {'Pareto':>7s} {'refined':>9s} "
             f"{'candidates':>11s} {'Pareto':>7s} {'evaluations':>12s}"]
    for q, r in runs.items():
        cols = []
        for info, width in zip(r.rounds, (10, 9), strict=True):
            cols.append(f"{info.n_cells:{width},d} {info.n_candidates:7,d} "
                        f"({info.n_candidates / info.n_cells:3.0%}) {info.n_pareto:6,d}")
        lines.append(f"{q:2d} " + " ".join(cols) + f" {r.n_evaluations:12,d}")
    return "\n".join(lines)


def format_ladder_quality(budgets: Mapping[int, int],
                          quality: Mapping[tuple[str, int, int], np.ndarray],
                          share: Mapping[tuple[str, int, int], int]) -> str:
    """SCM against NSGA-II (median over its seeds) at each q: HV ratio, IGD+, points on the union.

    Parameters
    ----------
    budgets : mapping of int to int
        Evaluations of each q (SCM's, given to NSGA-II too).
    quality : mapping
        ``(method, q, seed)`` to (HV ratio, IGD+); method ``"SCM"`` (seed 0) or ``"NSGA-II"``.
    share : mapping
        The same keys to the number of the front's points that are union points.

    Returns
    -------
    str
    """
    runs = {q: [k for k in quality if k[0] == "NSGA-II" and k[1] == q] for q in budgets}
    n_seeds = max(len(v) for v in runs.values())
    lines = [f"{'q':>2s} {'evaluations':>11s}  {'SCM HV':>7s} {'IGD+':>8s} {'on union':>8s}   "
             f"{'NSGA-II HV':>10s} {'IGD+':>8s} {'on union':>8s}  (NSGA-II: median of "
             f"{n_seeds} seeds)"]
    for q, budget in budgets.items():
        hv_s, igd_s = quality["SCM", q, 0]
        seeds = runs[q]
        hv_n, igd_n = np.median([quality[k] for k in seeds], axis=0)
        on_n = np.median([share[k] for k in seeds])
        lines.append(f"{q:2d} {budget:11,d}  {hv_s:7.4f} {igd_s:8.1e} {share['SCM', q, 0]:8d}   "
                     f"{hv_n:10.4f} {igd_n:8.1e} {on_n:8.0f}")
    return "\n".join(lines)


def format_added_variables(names: Sequence[str], fronts: Mapping[str, tuple[np.ndarray,
                                                                             np.ndarray]],
                           upper: Sequence[float], first: int = 3) -> str:
    """Where the added variables lie on each Pareto set: 10/50/90 % quantiles in a region.

    Parameters
    ----------
    names : sequence of str
        Variable names; those from position `first` on are shown.
    fronts : mapping of str to (X, F)
        Method label to its Pareto set and front.
    upper : sequence of float
        The region of interest ``F <= upper``.
    first : int
        The first added variable (after the three gains).

    Returns
    -------
    str
    """
    lines = []
    for method, (X, F) in fronts.items():
        inside = np.all(F <= np.asarray(upper, dtype=float), axis=1)
        spread = "  ".join(f"{v} " + " ".join(f"{np.quantile(X[inside, j], a):.3f}"
                                               for a in (0.1, 0.5, 0.9))
                           for j, v in enumerate(names) if j >= first)
        lines.append(f"q = {len(names)} {method:8s} {inside.sum():5d} designs   {spread}")
    return "\n".join(lines)
