"""Figures of notebook 06: SCM's cost, its quality against NSGA-II's and the fronts, against q.

:func:`ladder_figure` draws three panels from the runs of a ladder of design-variable counts
(:func:`scmpaper.paper.oscillator_gains`): what SCM's cells, evaluations, candidates and
Pareto cells do as q grows; the thinned IGD+ of each method's front to the held-out
reference of its q at equal evaluations; and the fronts in the ``t_p``-``e_IAE`` projection.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..cellmapping.scm import SCMResult
from ..evaluation.dimension import in_region
from .style import WIDTH, readable


def ladder_figure(runs: Mapping[int, SCMResult], quality: Mapping[tuple[str, int, int],
                                                                  np.ndarray],
                  reference: np.ndarray, upper: Sequence[float], other: np.ndarray,
                  other_label: str, limits: tuple = ((0.03, 0.3), (0.02, 0.4))) -> Figure:
    """Cost and result of SCM against q, IGD+ at equal evaluations, and the fronts.

    Parameters
    ----------
    runs : mapping of int to SCMResult
        SCM's run for each number of design variables q (objectives t_p, M_p, e_IAE).
    quality : mapping
        ``(method, q, seed)`` to :class:`scmpaper.evaluation.quality.Quality` (in the region);
        methods ``"SCM"`` and ``"NSGA-II"``.
    reference : ndarray, shape (u, 3)
        A reference front drawn in grey (e.g. the held-out one of the largest q).
    upper : sequence of float
        The region of interest ``F <= upper`` shown in the front panel.
    other : ndarray, shape (m, 3)
        A front to draw over SCM's (e.g. NSGA-II's at the largest q).
    other_label : str
        Its legend label.
    limits : ((t_p lo, t_p hi), (e_IAE lo, e_IAE hi))
        Axis limits of the front panel (default: the Sect. 4.2 oscillator's knee region).

    Returns
    -------
    Figure
    """
    fig, (ax_cost, ax_igd, ax_front) = plt.subplots(1, 3, figsize=(WIDTH, 3.8),
                                                    layout="constrained")
    _cost_panel(ax_cost, runs)
    _quality_panel(ax_igd, quality, sorted(runs))
    _front_panel(ax_front, runs, in_region(reference, upper), upper, other, other_label)
    ax_front.set_xlim(*limits[0])
    ax_front.set_ylim(*limits[1])
    return readable(fig)


def _cost_panel(ax: Axes, runs: Mapping[int, SCMResult]) -> None:
    qs = sorted(runs)
    ax.semilogy(qs, [runs[q].rounds[0].n_cells for q in qs], "o-", label="first-grid cells")
    ax.semilogy(qs, [runs[q].n_evaluations for q in qs], "s-",
                label="evaluations (with refinement)")
    ax.semilogy(qs, [runs[q].rounds[0].n_candidates for q in qs], "^--",
                label="candidates, first grid")
    ax.semilogy(qs, [runs[q].n_pareto for q in qs], "x-", label="Pareto cells")
    ax.set_xlabel("design variables q")
    ax.set_xticks(qs)
    ax.set_title("SCM: cost and result")
    ax.legend(fontsize=7)


def _quality_panel(ax: Axes, quality: Mapping, qs: list[int]) -> None:
    for method, marker in (("SCM", "o"), ("NSGA-II", "s")):
        keys = [k for k in quality if k[0] == method]
        shift = 0.08 if method == "NSGA-II" else 0.0  # side by side at each q
        ax.semilogy([k[1] + shift for k in keys], [quality[k].igd_plus for k in keys], marker,
                    label=method, alpha=0.8)
    ax.set_xlabel("design variables q")
    ax.set_xticks(qs)
    ax.set_ylabel("IGD+ (held-out reference, region)")
    ax.set_title("equal evaluations")
    ax.legend()


def _front_panel(ax: Axes, runs: Mapping[int, SCMResult], reference: np.ndarray,
                 upper: Sequence[float], other: np.ndarray, other_label: str) -> None:
    ax.plot(reference[:, 0], reference[:, 2], ".", color="0.8", ms=3, label="reference")
    for i, q in enumerate(sorted(runs)):
        F = in_region(runs[q].pareto_front, upper)
        ax.plot(F[:, 0], F[:, 2], "o", mfc="none", color=f"C{i}", ms=4, label=f"SCM q = {q}")
    F = in_region(other, upper)
    ax.plot(F[:, 0], F[:, 2], ".", color="k", ms=1, label=other_label)
    ax.set_xlabel("$t_p$ [s]")
    ax.set_ylabel("$e_{IAE}$ [s]")
    ax.set_title("fronts")
    ax.legend(fontsize=7, markerscale=1.5)
