"""Tables of the comparisons of notebooks 04 and 06 (and their benchmarks), as `Table` objects.

* :class:`QualityRow`, :func:`quality_rows` and :func:`quality_table`: each method's HV ratio,
  HV shortfall and thinned IGD+ against a held-out reference in one scale (median and IQR
  over the seeds for the evolutionary algorithms);
* :func:`lead_table`: which method leads at equal evaluations, by what factor;
* :func:`rows_to_values`, :func:`rows_from_values`: quality rows as numbers, for the
  benchmark results kept in ``data/``;
* :func:`descent_table`: what the continuous descent phase did, and why its designs stopped;
* :func:`reference_table`: how a held-out reference was built, part by part;
* :func:`ladder_costs_table`, :func:`ladder_quality_table`, :func:`added_variables_table`:
  notebook 06's ladder of 3 to 6 design variables.

A notebook shows the tables as HTML; a benchmark prints ``str(table)``. The figures of the
same comparisons are in :mod:`scmpaper.show.comparison_figures`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..cellmapping.hybrid import SCMDescent
from ..cellmapping.polish import STOPS
from ..cellmapping.scm import SCMResult
from ..evaluation import campaign
from ..evaluation.quality import Quality, Yardstick, median_iqr
from ..evaluation.reference import HeldOutReference
from .table import Column, Table


@dataclass
class QualityRow:
    """One method in a quality table, in one scale; IQRs and seconds only for a set of seeds.

    Attributes
    ----------
    name : str
        Row label of the method.
    n_evaluations : int
        Objective evaluations used.
    n_points : float
        Points of the front scored (in the scale's region; the median over the seeds).
    hv, shortfall, igd : float
        HV ratio, HV shortfall and thinned IGD+ (medians over the seeds).
    hv_iqr, shortfall_iqr, igd_iqr : float or None
        Interquartile ranges over the seeds; None for a single run.
    seconds : float or None
        Median wall seconds per run, for the optional column.
    """

    name: str
    n_evaluations: int
    n_points: float
    hv: float
    shortfall: float
    igd: float
    hv_iqr: float | None = None
    shortfall_iqr: float | None = None
    igd_iqr: float | None = None
    seconds: float | None = None

    @classmethod
    def single(cls, name: str, n_evaluations: int, q: Quality,
               seconds: float | None = None) -> QualityRow:
        """The row of one deterministic run.

        Parameters
        ----------
        name : str
            Row label.
        n_evaluations : int
            Evaluations it used.
        q : Quality
            Its quality in the scale shown.
        seconds : float, optional
            Its wall time.

        Returns
        -------
        QualityRow
        """
        return cls(name, int(n_evaluations), q.n_points, q.hv_ratio, q.shortfall, q.igd_plus,
                   seconds=seconds)

    @property
    def seeded(self) -> bool:
        """A set of seeds (printed as median [IQR])."""
        return self.hv_iqr is not None

    @property
    def quality(self) -> Quality:
        """The row as a :class:`~scmpaper.evaluation.quality.Quality` (medians of a set)."""
        return Quality(self.hv, self.shortfall, self.igd, round(self.n_points))

    @property
    def method(self) -> str:
        """The method of the row's name, without its settings and budget.

        ``"NSGA-II pop 400 (10 seeds) @ 15,700"`` is NSGA-II's, ``"explore @ 15,700"``
        explore's, ``"SCM + descent"`` itself.
        """
        return self.name.split(" @ ")[0].split(" pop ")[0]


def quality_rows(yardstick: Yardstick, single: Mapping[str, tuple[int, np.ndarray]],
                 outcomes: Mapping, quality: Mapping, key: str,
                 algorithms: Mapping[str, str], scale: str = "region") -> list[QualityRow]:
    """Rows of a comparison at equal cost: single runs (SCM), then each algorithm's seeds.

    Parameters
    ----------
    yardstick : Yardstick
        The held-out reference's yardstick.
    single : mapping of str to (int, ndarray)
        Deterministic runs by row name: evaluations used and the front returned.
    outcomes, quality : mapping
        From :class:`scmpaper.evaluation.campaign.Campaign`.
    key : str
        The campaign key of the algorithms' runs.
    algorithms : mapping of str to str
        Algorithm name to row label.
    scale : {"region", "full range"}
        Which scale.

    Returns
    -------
    list of QualityRow
    """
    rows = [QualityRow.single(name, n, yardstick.score(F).of(scale))
            for name, (n, F) in single.items()]
    for alg, label in algorithms.items():
        s = campaign.summary(outcomes, quality, key, alg, scale)
        rows.append(QualityRow(f"{label} ({s.n_seeds} seeds)", s.n_evaluations, s.n_scored,
                               s.hv, s.shortfall, s.igd, s.hv_iqr, s.shortfall_iqr,
                               s.igd_iqr, s.seconds))
    return rows


#: The numbers of a :class:`QualityRow`, in the order :func:`rows_to_values` writes them.
ROW_FIELDS = ("n_evaluations", "n_points", "hv", "hv_iqr", "shortfall", "shortfall_iqr", "igd",
              "igd_iqr", "seconds")


def rows_to_values(rows: Mapping[str, Sequence[QualityRow]]
                   ) -> tuple[list[str], np.ndarray, dict[str, list[str]]]:
    """Quality rows of several scales as a numeric table (for a CSV file in ``data/``).

    Parameters
    ----------
    rows : mapping of str to sequence of QualityRow
        Per scale, its rows.

    Returns
    -------
    columns : list of str
        :data:`ROW_FIELDS`.
    values : ndarray, shape (m, len(ROW_FIELDS))
        One line per row, NaN for a missing IQR or time.
    meta : dict
        ``{"names": [...], "scales": [...]}``, one entry per line.
    """
    lines = [(scale, r) for scale, rs in rows.items() for r in rs]
    values = np.array([[np.nan if getattr(r, f) is None else getattr(r, f) for f in ROW_FIELDS]
                       for _, r in lines], dtype=float).reshape(-1, len(ROW_FIELDS))
    return list(ROW_FIELDS), values, {"names": [r.name for _, r in lines],
                                      "scales": [scale for scale, _ in lines]}


def rows_from_values(meta: Mapping, columns: Sequence[str], values: np.ndarray
                     ) -> dict[str, list[QualityRow]]:
    """The rows :func:`rows_to_values` wrote, per scale.

    Parameters
    ----------
    meta : mapping
        With ``names`` and ``scales`` (one per line).
    columns : sequence of str
        :data:`ROW_FIELDS`.
    values : ndarray
        The numbers.

    Returns
    -------
    dict of str to list of QualityRow
    """
    if list(columns) != list(ROW_FIELDS):
        raise ValueError(f"columns must be {list(ROW_FIELDS)}; got {list(columns)}")
    out: dict[str, list[QualityRow]] = {}
    for name, scale, line in zip(meta["names"], meta["scales"], values, strict=True):
        cells = {f: (None if np.isnan(v) else float(v)) for f, v in zip(ROW_FIELDS, line,
                                                                        strict=True)}
        cells["n_evaluations"] = int(cells["n_evaluations"])
        out.setdefault(scale, []).append(QualityRow(name, **cells))
    return out


def _spread(value: float, iqr: float | None, fmt: str) -> str:
    return format(value, fmt) + ("" if iqr is None else f" [{iqr:.1e}]")


def quality_table(rows: Sequence[QualityRow], caption: str | None = None,
                  seconds: bool = False) -> Table:
    """Methods against a held-out reference in one scale: HV ratio, shortfall, thinned IGD+.

    Parameters
    ----------
    rows : sequence of QualityRow
        A row of a set of seeds prints ``median [IQR]``.
    caption : str, optional
        A line above the table (the scale and the reference).
    seconds : bool
        Add a column of wall seconds per run.

    Returns
    -------
    Table
    """
    cols = [Column("method", kind="text"), Column("evaluations", fmt=",d"),
            Column("points scored", fmt=",.0f"), Column("HV / HV_ref"),
            Column("HV shortfall"), Column("IGD+ (thinned)")]
    cells = [[r.name, r.n_evaluations, r.n_points, _spread(r.hv, r.hv_iqr, ".5f"),
              _spread(r.shortfall, r.shortfall_iqr, ".3e"), _spread(r.igd, r.igd_iqr, ".3e")]
             for r in rows]
    if seconds:
        cols.append(Column("time per run", "s", fmt=".1f"))
        cells = [c + [r.seconds] for c, r in zip(cells, rows, strict=True)]
    return Table(cols, cells, caption)


def lead_table(cases: Mapping[str, tuple[Sequence[QualityRow], str]],
               caption: str | None = None) -> Table:
    """Which method leads at equal evaluations, and by what factor, case by case.

    For each case and indicator (HV shortfall, thinned IGD+; smaller is better): the named
    method, the best baseline (the set of seeds with the smallest median), and the factor
    ``ours / best baseline`` (below 1: ours leads).

    Parameters
    ----------
    cases : mapping of str to (rows, name)
        Per case label (a problem, budget and scale): its quality rows and the name of the
        row compared with the baselines (the rows of sets of seeds).
    caption : str, optional
        A line above the table.

    Returns
    -------
    Table
    """
    cells = []
    for case, (rows, ours) in cases.items():
        mine = next(r for r in rows if r.name == ours)
        baselines = [r for r in rows if r.seeded]
        for label, attr in (("HV shortfall", "shortfall"), ("IGD+ (thinned)", "igd")):
            best = min(baselines, key=lambda r: getattr(r, attr))
            a, b = getattr(mine, attr), getattr(best, attr)
            factor = a / b if a > 0 and b > 0 else None
            leader = ours if a < b else best.name
            cells.append([case, label, ours, f"{a:.3e}", best.name,
                          _spread(b, getattr(best, f"{attr}_iqr"), ".3e"), factor, leader])
    return Table([Column("case", kind="text"), Column("indicator", kind="text"),
                  Column("method", kind="text"), Column("its value"),
                  Column("best baseline", kind="text"), Column("median [IQR]"),
                  Column("factor", fmt=".2f"), Column("leads", kind="text")], cells, caption)


def descent_table(runs: Mapping[str, SCMDescent]) -> Table:
    """What the descent phase after SCM did: evaluations, steps, why the designs stopped.

    Parameters
    ----------
    runs : mapping of str to SCMDescent
        From :func:`scmpaper.cellmapping.hybrid.scm_descent`, by name.

    Returns
    -------
    Table
    """
    cells = []
    for name, r in runs.items():
        p = r.polished
        stops = [int(np.sum(p.stop == s)) for s in STOPS]
        cells.append([name, r.scm.n_evaluations, p.n_evaluations, r.n_evaluations,
                      p.X0.shape[0], int(np.sum(p.steps > 0)), int(p.steps.sum()), *stops,
                      r.F.shape[0]])
    return Table([Column("run", kind="text")] + [Column(t, fmt=",d") for t in (
        "SCM evaluations", "descent evaluations", "total", "starts", "moved", "steps",
        *(f"stopped: {s}" for s in STOPS), "archive")], cells)


def reference_table(ref: HeldOutReference, seconds: bool = False) -> Table:
    """How a held-out reference was built: each part's designs, own front and kept points.

    Parameters
    ----------
    ref : HeldOutReference
        The reference.
    seconds : bool
        Add each part's build time (varies from run to run).

    Returns
    -------
    Table
    """
    kept = ref.sources
    m = ref.front.shape[0]
    cols = [Column("part", kind="text"), Column("what", kind="text"),
            Column("evaluations", fmt=",d"), Column("its own front", fmt=",d"),
            Column("points kept", fmt=",d"), Column("share", "%", fmt=".1f")]
    cells = [[c.label, c.what, c.n_evaluations, c.n_front, kept[c.label],
              100.0 * kept[c.label] / m] for c in ref.costs]
    cells.append(["reference", "the non-dominated union", ref.n_evaluations, m, m, 100.0])
    if seconds:
        cols.append(Column("build", "s", fmt=".1f"))
        cells = [c + [t] for c, t in zip(cells, [c.seconds for c in ref.costs]
                                         + [ref.seconds], strict=True)]
    return Table(cols, cells)


# ------------------------------------------------------- notebook 06: the ladder of q values

def ladder_costs_table(runs: Mapping[int, SCMResult]) -> Table:
    """Cells, candidates and Pareto cells of each round of SCM for each number of variables.

    Parameters
    ----------
    runs : mapping of int to SCMResult
        One run with one refinement round per number of design variables q.

    Returns
    -------
    Table
    """
    cells = []
    for q, r in runs.items():
        first, refined = r.rounds
        cells.append([q, first.n_cells, first.n_candidates,
                      100.0 * first.n_candidates / first.n_cells, first.n_pareto,
                      refined.n_cells, refined.n_candidates,
                      100.0 * refined.n_candidates / refined.n_cells, refined.n_pareto,
                      r.n_evaluations])
    share = Column("of cells", "%", fmt=".0f")
    return Table([Column("q", fmt="d"), Column("first grid", fmt=",d"),
                  Column("candidates", fmt=",d"), share, Column("Pareto", fmt=",d"),
                  Column("refined", fmt=",d"), Column("candidates", fmt=",d"), share,
                  Column("Pareto", fmt=",d"), Column("evaluations", fmt=",d")], cells)


def ladder_quality_table(budgets: Mapping[int, int],
                         quality: Mapping[tuple[str, int, int], Quality]) -> Table:
    """SCM against NSGA-II at each q, each on the held-out reference of its q, one scale.

    Parameters
    ----------
    budgets : mapping of int to int
        Evaluations of each q (SCM's, given to NSGA-II too).
    quality : mapping
        ``(method, q, seed)`` to Quality; method ``"SCM"`` (seed 0) or ``"NSGA-II"``.

    Returns
    -------
    Table
        Per q: SCM's shortfall and IGD+, NSGA-II's seeds and median [IQR] over them, and the
        factors SCM / NSGA-II (above 1: NSGA-II leads).
    """
    cells = []
    for q, budget in budgets.items():
        mine = quality["SCM", q, 0]
        seeds = np.array([v[:3] for k, v in quality.items() if k[0] == "NSGA-II" and k[1] == q])
        (_, _), (sf, sf_iqr), (igd, igd_iqr) = (median_iqr(seeds[:, j]) for j in range(3))
        cells.append([q, budget, f"{mine.shortfall:.3e}", f"{mine.igd_plus:.3e}",
                      seeds.shape[0], _spread(sf, sf_iqr, ".3e"), _spread(igd, igd_iqr, ".3e"),
                      mine.shortfall / sf if sf > 0 else None,
                      mine.igd_plus / igd if igd > 0 else None])
    return Table([Column("q", fmt="d"), Column("evaluations", fmt=",d"),
                  Column("SCM shortfall"), Column("SCM IGD+"), Column("NSGA-II seeds", fmt="d"),
                  Column("NSGA-II shortfall"), Column("NSGA-II IGD+"),
                  Column("shortfall SCM / NSGA-II", fmt=".2f"),
                  Column("IGD+ SCM / NSGA-II", fmt=".2f")], cells)


def added_variables_table(names: Sequence[str], fronts: Mapping[str, tuple[np.ndarray,
                                                                            np.ndarray]],
                          upper: Sequence[float], first: int = 3) -> Table:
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
    Table
    """
    cells = []
    for method, (X, F) in fronts.items():
        inside = np.all(F <= np.asarray(upper, dtype=float), axis=1)
        spread = ", ".join(f"{v} " + " / ".join(f"{np.quantile(X[inside, j], a):.3f}"
                                                 for a in (0.1, 0.5, 0.9))
                           for j, v in enumerate(names) if j >= first)
        cells.append([len(names), method, int(inside.sum()), spread])
    return Table([Column("q", fmt="d"), Column("method", kind="text"),
                  Column("designs in the region", fmt=",d"),
                  Column("10 / 50 / 90 % quantiles", kind="text")], cells)
