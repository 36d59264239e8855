"""The tables of :func:`scmpaper.explore` in the book: against the baselines, by phase, ablated.

* :func:`explore_table` -- explore beside the baselines at equal evaluations, one row per
  case (a problem at a budget, a rung of the ladder): its HV shortfall and thinned IGD+,
  each baseline's median [IQR] over its seeds, and explore's factors over the best of
  them (below 1: explore leads);
* :func:`phases_table` -- what each phase of a run spent and how many designs of the final
  front it evaluated;
* :func:`ablation_table` -- the method without each of its parts, at the same evaluations;
* :func:`goal_table` -- the issue's goal case by case, from the quality rows that
  ``bench/bench_explore.py`` writes to ``data/explore_*.csv``;
* :func:`budget_curves` -- each method's quality at every budget it was run at, for
  :func:`scmpaper.show.comparison_figures.quality_by_budget`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ..evaluation.campaign import Curve
from ..evaluation.quality import Quality, median_iqr
from .comparison_tables import QualityRow
from .table import Column, Table


def _spread(values: Sequence[float]) -> tuple[float, str]:
    med, iqr = median_iqr(np.asarray(values, dtype=float))
    return med, f"{med:.3e} [{iqr:.1e}]"


def explore_table(budgets: Mapping[str, int], explore: Mapping[str, Quality],
                  baselines: Mapping[str, Mapping[str, Sequence[Quality]]]) -> Table:
    """explore beside the baselines, case by case, in one scale.

    Parameters
    ----------
    budgets : mapping of str to int
        Evaluations of each case (explore's budget; the baselines got as many).
    explore : mapping of str to Quality
        explore's final front, scored, per case.
    baselines : mapping of str to mapping of str to sequence of Quality
        Per case, per baseline (``"NSGA-II"``, ``"SCM"``, ...), one Quality per seed (one
        for a deterministic method).

    Returns
    -------
    Table
        Per case: explore's shortfall and IGD+; per baseline, the median [IQR] of both; the
        best baseline by median shortfall and explore's factors over its medians.

    Examples
    --------
    >>> q = lambda s, i: Quality(1 - s, s, i, 100)
    >>> t = explore_table({"a": 1000}, {"a": q(0.01, 0.002)},
    ...                   {"a": {"NSGA-II": [q(0.02, 0.004), q(0.04, 0.006)]}})
    >>> t.rows[0][-3], round(t.rows[0][-2], 3), round(t.rows[0][-1], 3)
    ('NSGA-II', 0.333, 0.4)
    """
    methods = list(dict.fromkeys(m for per in baselines.values() for m in per))
    rows = []
    for case, budget in budgets.items():
        mine = explore[case]
        row: list[Any] = [case, budget, mine.shortfall, mine.igd_plus]
        best = None
        for m in methods:
            seeds = baselines[case].get(m, ())
            if not seeds:
                row += [None, None]
                continue
            (sf, sf_text), (igd, igd_text) = (_spread([s.shortfall for s in seeds]),
                                              _spread([s.igd_plus for s in seeds]))
            row += [sf_text if len(seeds) > 1 else sf, igd_text if len(seeds) > 1 else igd]
            if best is None or sf < best[1]:
                best = (m, sf, igd)
        row += [best[0], mine.shortfall / best[1] if best[1] > 0 else None,
                mine.igd_plus / best[2] if best[2] > 0 else None]
        rows.append(row)
    columns = [Column("case", kind="text"), Column("evaluations", fmt=",d"),
               Column("explore shortfall", fmt=".3e"), Column("explore IGD+", fmt=".3e")]
    for m in methods:
        columns += [Column(f"{m} shortfall", fmt=".3e"), Column(f"{m} IGD+", fmt=".3e")]
    columns += [Column("best baseline", kind="text"), Column("shortfall explore / best",
                                                              fmt=".2f"),
                Column("IGD+ explore / best", fmt=".2f")]
    return Table(columns, rows)


def phases_table(results: Mapping[str, Any]) -> Table:
    """The phases of explore runs: evaluations and designs of the final front, each.

    Parameters
    ----------
    results : mapping of str to ExploreResult
        Runs by case.

    Returns
    -------
    Table
    """
    names = list(dict.fromkeys(p.name for r in results.values() for p in r.phases))
    rows = []
    for case, r in results.items():
        by = {p.name: p for p in r.phases}
        row: list[Any] = [case, r.n_evaluations, r.n_pareto]
        for n in names:
            row += [by[n].n_evaluations if n in by else None,
                    by[n].n_front if n in by else None]
        rows.append(row)
    columns = [Column("case", kind="text"), Column("evaluations", fmt=",d"),
               Column("front designs", fmt=",d")]
    for n in names:
        columns += [Column(f"{n}: evaluations", fmt=",d"), Column(f"{n}: front", fmt=",d")]
    return Table(columns, rows)


def ablation_table(quality: Mapping[str, Mapping[str, Quality]]) -> Table:
    """explore without each of its parts, case by case, in one scale.

    Parameters
    ----------
    quality : mapping of str to mapping of str to Quality
        Per case, per variant (``"explore"``, ``"without strata"``, ...), the final score.

    Returns
    -------
    Table
        Per case and variant: HV shortfall, IGD+, and both as factors of the full
        method's (above 1: the part helps).
    """
    rows = []
    for case, variants in quality.items():
        full = variants["explore"]
        for name, q in variants.items():
            rows.append([case, name, q.shortfall, q.igd_plus,
                         q.shortfall / full.shortfall if full.shortfall > 0 else None,
                         q.igd_plus / full.igd_plus if full.igd_plus > 0 else None])
    return Table([Column("case", kind="text"), Column("variant", kind="text"),
                  Column("shortfall", fmt=".3e"), Column("IGD+", fmt=".3e"),
                  Column("shortfall / explore's", fmt=".2f"),
                  Column("IGD+ / explore's", fmt=".2f")], rows)


def goal_table(cases: Mapping[str, tuple[Sequence[QualityRow], str, float]],
               caption: str | None = None) -> Table:
    """The goal of explore, case by case: its factors over the best baseline's medians.

    The best baseline is the set of seeds with the smaller median HV shortfall; the goal
    holds where explore's shortfall is below that median (factor below 1) and its thinned
    IGD+ at most the case's factor of that baseline's median IGD+.

    Parameters
    ----------
    cases : mapping of str to (rows, name, float)
        Per case label: its quality rows (one scale, one budget), the name of explore's
        row, and the goal's IGD+ factor.
    caption : str, optional
        A line above the table.

    Returns
    -------
    Table
        Per case: the best baseline, explore's and that baseline's shortfall and IGD+ (the
        median [IQR] over its seeds), both factors, the IGD+ goal and whether the goal holds.

    Examples
    --------
    >>> rows = [QualityRow("explore @ 100", 100, 50, 0.99, 0.01, 0.002),
    ...         QualityRow("NSGA-II pop 100 (2 seeds) @ 100", 100, 60, 0.98, 0.02, 0.003,
    ...                    0.001, 0.001, 0.0005)]
    >>> t = goal_table({"a": (rows, "explore @ 100", 0.5)})
    >>> t.rows[0][1], t.rows[0][6], round(t.rows[0][7], 3), t.rows[0][-1]
    ('NSGA-II', 0.5, 0.667, 'does not hold')
    """
    cells = []
    for case, (rows, ours, goal) in cases.items():
        mine = next(r for r in rows if r.name == ours)
        best = min((r for r in rows if r.seeded), key=lambda r: r.shortfall)
        sf, igd = mine.shortfall / best.shortfall, mine.igd / best.igd
        cells.append([case, best.method, mine.shortfall,
                      f"{best.shortfall:.3e} [{best.shortfall_iqr:.1e}]", mine.igd,
                      f"{best.igd:.3e} [{best.igd_iqr:.1e}]", sf, igd, goal,
                      "holds" if sf < 1 and igd <= goal else "does not hold"])
    return Table([Column("case", kind="text"), Column("best baseline", kind="text"),
                  Column("explore shortfall", fmt=".3e"), Column("its shortfall"),
                  Column("explore IGD+", fmt=".3e"), Column("its IGD+"),
                  Column("shortfall factor", fmt=".2f"), Column("IGD+ factor", fmt=".2f"),
                  Column("IGD+ goal", fmt=".2f"), Column("goal", kind="text")], cells,
                 caption)


def budget_curves(rows: Iterable[QualityRow], methods: Sequence[str]) -> dict[str, Curve]:
    """Each method's quality against the evaluations it was given, from its rows.

    Parameters
    ----------
    rows : iterable of QualityRow
        Rows of one problem and one scale, at any budgets (several files may be joined,
        if they share the reference and scale).
    methods : sequence of str
        The methods to keep (:attr:`QualityRow.method`), in this order; others are left out.

    Returns
    -------
    dict of str to Curve
        Per method found: its evaluations, rising, and its HV shortfall and IGD+ there, as
        arrays of one "seed" (the medians of a set of seeds, or the single run's).

    Examples
    --------
    >>> rows = [QualityRow("explore @ 1,000", 1000, 9, 0.9, 0.1, 0.02),
    ...         QualityRow("explore @ 100", 100, 5, 0.7, 0.3, 0.05)]
    >>> n, sf, igd = budget_curves(rows, ["explore", "SCM"])["explore"]
    >>> n.tolist(), sf.tolist(), igd.tolist()
    ([100, 1000], [[0.3, 0.1]], [[0.05, 0.02]])
    """
    by: dict[str, dict[int, QualityRow]] = {m: {} for m in methods}
    for r in rows:
        if r.method in by:
            by[r.method][r.n_evaluations] = r
    out = {}
    for m, at in by.items():
        if at:
            n = np.array(sorted(at))
            out[m] = (n, np.array([[at[k].shortfall for k in n]]),
                      np.array([[at[k].igd for k in n]]))
    return out


__all__ = ["ablation_table", "budget_curves", "explore_table", "goal_table", "phases_table"]
