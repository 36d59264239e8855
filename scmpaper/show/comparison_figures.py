"""Figures of a comparison at equal cost: quality against evaluations, fronts side by side.

They take quality curves (evaluations against HV shortfall and IGD+, per seed: those of
:func:`scmpaper.evaluation.campaign.curves`, or the medians at several budgets of
:func:`scmpaper.paper.explore_tables.budget_curves`) and plain fronts, and return
matplotlib Figures (notebook 04 draws them).
"""

from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, NullLocator

from ..evaluation.campaign import Curve
from .style import WIDTH, readable


def quality_curves(ax_hv: Axes, ax_igd: Axes, curves: Mapping[tuple[str, str, str], Curve],
                   title: str) -> None:
    """Median line and interquartile band of each curve, HV shortfall above and IGD+ below.

    The hypervolume is drawn as the shortfall ``1 - HV / HV_ref`` on a log axis: the
    differences that matter are in the fourth and fifth digits of the ratio. A front that
    beats the held-out reference (shortfall <= 0) leaves its point off the log axis.

    Parameters
    ----------
    ax_hv, ax_igd : Axes
        Where to draw the HV shortfall and IGD+.
    curves : mapping of (label, colour, line style) to Curve
        The series to draw.
    title : str
        Title above the HV axes.
    """
    for (label, color, style), (n, shortfall, igd) in curves.items():
        for ax, vals in ((ax_hv, shortfall), (ax_igd, igd)):
            q1, med, q3 = np.percentile(vals, [25, 50, 75], axis=0)
            ax.plot(n, med, style, color=color, marker="o", ms=4, label=label)
            if vals.shape[0] > 1:
                ax.fill_between(n, q1, q3, color=color, alpha=0.25)
    ax_hv.set_title(title)
    ax_hv.set_ylabel("HV shortfall 1 - HV / HV_ref")
    ax_igd.set_ylabel("IGD+ (thinned reference)")
    budgets = _spaced(sorted({int(b) for n, _, _ in curves.values() for b in n}))
    for ax in (ax_hv, ax_igd):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("objective evaluations")
        # ticks at the budgets drawn; on y at 1, 2 and 5 times the powers of ten, fewer
        # over many decades
        ax.set_xticks(budgets, [_count(b) for b in budgets])
        ax.xaxis.set_minor_locator(NullLocator())
        decades = np.log10(np.divide(*ax.get_ylim()[::-1]))
        ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0) if decades < 2 else
                                              (1.0, 3.0) if decades < 3.5 else (1.0,)))
        ax.yaxis.set_major_formatter(FuncFormatter(_power))
        ax.yaxis.set_minor_formatter(NullFormatter())


def _spaced(budgets: list[int], near: float = 0.12) -> list[int]:
    """One budget of each cluster closer than `near` decades: its largest (the nominal one;
    a method that stops short of its budget lies just left of it)."""
    kept: list[int] = []
    first = None
    for b in budgets:
        if first is not None and np.log10(b / first) < near:
            kept[-1] = b
        else:
            kept.append(b)
            first = b
    return kept


def _power(y: float, _pos: object = None) -> str:
    """A tick label m x 10^e, the mantissa left out when it is 1."""
    e = int(np.floor(np.log10(y) + 1e-9))
    m = round(y / 10.0**e)
    return f"$10^{{{e}}}$" if m == 1 else f"${m}\\times10^{{{e}}}$"


def _count(n: int) -> str:
    """An evaluation count in a few characters: 702, 7.0k, 58k, 157k."""
    if n < 1000:
        return str(n)
    return f"{n / 1000:.1f}k" if n < 10_000 else f"{n / 1000:.0f}k"


def quality_by_budget(panels: Mapping[str, Mapping[str, Curve]], title: str,
                      emphasis: str | None = None) -> Figure:
    """Quality against evaluations, one column per problem: HV shortfall above, IGD+ below.

    Parameters
    ----------
    panels : mapping of str to mapping of str to Curve
        Per panel title (a problem), per method its curve. A method has the same colour in
        every column (C0, C1, ... in the order the methods first appear).
    title : str
        Figure title.
    emphasis : str, optional
        A method drawn with a thicker line.

    Returns
    -------
    Figure
    """
    methods = list(dict.fromkeys(m for curves in panels.values() for m in curves))
    colours = {m: f"C{j}" for j, m in enumerate(methods)}
    fig, axes = plt.subplots(2, len(panels), figsize=(WIDTH, 6.6), layout="constrained",
                             squeeze=False)
    for j, (name, curves) in enumerate(panels.items()):
        quality_curves(axes[0, j], axes[1, j],
                       {(m, colours[m], "-"): c for m, c in curves.items()}, name)
        axes[0, j].set_xlabel("")
        if j:
            axes[0, j].set_ylabel("")
            axes[1, j].set_ylabel("")
        if emphasis in curves:
            for ax in axes[:, j]:
                for line in ax.get_lines():
                    if line.get_label() == emphasis:
                        line.set_linewidth(3)
    handles = {h.get_label(): h for ax in axes[0] for h in ax.get_lines()}
    fig.legend([handles[m] for m in methods], methods, loc="outside lower center",
               ncols=len(methods))
    fig.suptitle(title)
    return readable(fig)


def fronts_side_by_side(reference: np.ndarray | None, fronts: Mapping[str, np.ndarray],
                        xlim: tuple[float, float], ylim: tuple[float, float], title: str,
                        x: int = 0, y: int = 2, labels: tuple[str, str] = ("$t_p$ [s]",
                                                                           "$e_{IAE}$")
                        ) -> Figure:
    """One panel per front, each over the reference front in grey, in one projection.

    Parameters
    ----------
    reference : ndarray, shape (m, k), or None
        The reference front; None draws none.
    fronts : mapping of str to ndarray (m_i, k)
        The fronts, by method name.
    xlim, ylim : (float, float)
        The zoom window.
    title : str
        Figure title.
    x, y : int
        Objective columns of the projection.
    labels : (str, str)
        Axis labels.

    Returns
    -------
    Figure
    """
    fig, axes = plt.subplots(1, len(fronts), figsize=(min(WIDTH, 3.4 * len(fronts)), 3.6),
                             sharey=True, layout="constrained")
    for ax, (name, F) in zip(np.atleast_1d(axes), fronts.items(), strict=True):
        if reference is not None:
            ax.scatter(reference[:, x], reference[:, y], s=4, color="0.75", label="reference")
        ax.scatter(F[:, x], F[:, y], s=1.5, color="C0", label=name)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_xlabel(labels[0])
        ax.set_title(f"{name}\n({F.shape[0]:,} points)", fontsize=10)
    np.atleast_1d(axes)[0].set_ylabel(labels[1])
    fig.suptitle(title)
    return readable(fig)
