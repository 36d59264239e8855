"""Linked views whose click shows a group of step responses, not one.

:func:`scmpaper.show.views.linked_view` draws one design's response per click. Two
questions need several at once:

* :func:`rules_view` -- where do the tuning rules land? The front in 3-D with each rule's
  design as a labelled marker (and its best dominating front design, see
  :mod:`scmpaper.evaluation.placement`); a click on either shows the rule's response
  beside that front design's.
* :func:`family_view` -- how does a design do on every plant of a family? The designs in
  3-D; a click shows the design's response on every member of the family
  (:class:`scmpaper.problems.family.FamilyProblem`), the nominal one in black.

Both are a :class:`GroupView`: one plotly figure with the 3-D scene on the left and the
output and control on the right. In a live kernel it is a ``FigureWidget`` whose clicks
run Python; in rendered HTML (:func:`scmpaper.show.views.resolve_mode`) it is the figure
with the responses stored in the page (resampled on a display grid and quantised to 12
bits, :mod:`scmpaper.show.viewdata`) and a small script, ``static/group_view.js``, that
redraws them on a click (a press and release that moves less than 5 px: a longer one
rotates the scene).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .labels import shown
from .robust_figures import short_label
from .viewdata import decode_signals, encode_signals, sample_responses
from .views import resolve_mode

__all__ = ["Curve", "GroupView", "Marks", "family_view", "rules_view"]

#: The colour bar of the 3-D scene: horizontal, under it (the responses sit to its right).
_COLORBAR = dict(orientation="h", x=0.27, xanchor="center", y=-0.02, yanchor="top",
                 len=0.4, thickness=10)
#: Colours of the rule and front-design curves of :func:`rules_view`.
RULE_COLOUR, FRONT_COLOUR = "#d62728", "#1f77b4"


@dataclass(frozen=True)
class Curve:
    """One response of a group: its label and how it is drawn.

    Attributes
    ----------
    label : str
        Legend entry.
    y, u : ndarray, shape (p,)
        Output and control on the view's time grid.
    color : str
        Line colour.
    dash : str
        plotly dash style (``"solid"``, ``"dash"``, ...).
    width : float
        Line width (px).
    legend : bool
        Whether the curve has a legend entry.
    """

    label: str
    y: np.ndarray
    u: np.ndarray
    color: str = "#1f77b4"
    dash: str = "solid"
    width: float = 1.5
    legend: bool = True


@dataclass(frozen=True)
class Marks:
    """A set of clickable points in the 3-D scene.

    Attributes
    ----------
    name : str
        Trace name.
    points : ndarray, shape (p, 3)
        Coordinates, as shown.
    groups : ndarray of int, shape (p,)
        The response group each point shows when clicked.
    hover : list of str
        Hover text per point.
    marker : dict
        plotly marker properties.
    text : list of str, optional
        Labels drawn next to the points.
    """

    name: str
    points: np.ndarray
    groups: np.ndarray
    hover: list[str]
    marker: dict
    text: list[str] | None = None


class GroupView:
    """A 3-D scatter whose marked points, when clicked, draw a group of step responses.

    Parameters
    ----------
    t : ndarray, shape (p,)
        Time grid of every curve.
    groups : list of (str, list of Curve)
        Per group its title and its curves.
    marks : list of Marks
        The clickable points.
    background : ndarray, shape (m, 3), optional
        Points drawn but not clickable (a front).
    background_color : ndarray, shape (m,), optional
        Their colour values.
    axis_titles : sequence of 3 str
        Titles of the scene's axes.
    color_title : str
        Title of the background's colour bar.
    title : str, optional
        The figure's title before a click.
    mode : {"auto", "widget", "html"}
        See :func:`scmpaper.show.views.resolve_mode`.
    selected : int, optional
        Group shown first.
    t_max : float, optional
        End of the time window of the response plots (s).

    Raises
    ------
    ValueError
        For a group index of a mark outside the groups, curves of the wrong length, or a
        bad `selected`.
    """

    def __init__(self, t: np.ndarray, groups: list[tuple[str, list[Curve]]],
                 marks: list[Marks], *, background: np.ndarray | None = None,
                 background_color: np.ndarray | None = None,
                 axis_titles: tuple[str, str, str] = ("x", "y", "z"),
                 color_title: str = "", title: str | None = None, mode: str = "auto",
                 selected: int | None = None, t_max: float | None = None) -> None:
        self.mode = resolve_mode(mode)
        self.t = np.asarray(t, dtype=float)
        self.groups = groups
        self.marks = marks
        for mk in marks:
            if mk.groups.size and not (0 <= mk.groups.min() and mk.groups.max() < len(groups)):
                raise ValueError(f"marks {mk.name!r}: group index outside [0, {len(groups)})")
        for g, (_, curves) in enumerate(groups):
            for c in curves:
                if c.y.shape != self.t.shape or c.u.shape != self.t.shape:
                    raise ValueError(f"group {g}, curve {c.label!r}: y and u must have the "
                                     f"shape of t {self.t.shape}")
        if selected is not None and not 0 <= selected < len(groups):
            raise ValueError(f"selected must be in [0, {len(groups)}); got {selected}")
        self.slots = max((len(c) for _, c in groups), default=1)
        self.title = title or "Click a marked point to see its responses"
        self.selected: int | None = None
        self.figure = self._figure(background, background_color, axis_titles, color_title,
                                   t_max)
        if self.mode == "widget":
            for k in range(len(marks)):
                self.figure.data[1 + k].on_click(
                    lambda trace, points, state, k=k: self._on_click(k, points))
        if selected is not None:
            self.select(selected)

    # -- the figure ---------------------------------------------------------------------
    def _figure(self, background, background_color, axis_titles, color_title, t_max):
        import plotly.graph_objects as go
        from plotly.subplots import make_subplots

        fig = make_subplots(rows=2, cols=2, column_widths=[0.55, 0.45],
                            row_heights=[0.6, 0.4], vertical_spacing=0.08,
                            horizontal_spacing=0.08,
                            specs=[[{"type": "scene", "rowspan": 2}, {"type": "xy"}],
                                   [None, {"type": "xy"}]],
                            figure=go.FigureWidget() if self.mode == "widget" else None)
        bg = np.zeros((0, 3)) if background is None else np.asarray(background, float)
        colour = (dict(color=np.asarray(background_color, np.float32), colorscale="Viridis",
                       colorbar=_COLORBAR | dict(title=dict(text=color_title, side="top")))
                  if background_color is not None else dict(color="#9aa5b1"))
        fig.add_trace(go.Scatter3d(x=bg[:, 0], y=bg[:, 1], z=bg[:, 2], mode="markers",
                                   name="Pareto front", hoverinfo="skip",
                                   marker=dict(size=2, opacity=0.5, **colour)), row=1, col=1)
        for mk in self.marks:
            fig.add_trace(go.Scatter3d(
                x=mk.points[:, 0], y=mk.points[:, 1], z=mk.points[:, 2], name=mk.name,
                mode="markers+text" if mk.text else "markers", text=mk.text,
                hovertext=mk.hover, hoverinfo="text", marker=mk.marker,
                textfont=dict(size=10)), row=1, col=1)
        fig.add_trace(go.Scatter3d(x=[], y=[], z=[], mode="markers", name="shown",
                                   hoverinfo="skip", showlegend=False,
                                   marker=dict(size=9, color="rgba(0,0,0,0)", symbol="circle",
                                               line=dict(color="black", width=3))),
                      row=1, col=1)
        for row in (1, 2):
            for _ in range(self.slots):
                fig.add_trace(go.Scatter(x=[], y=[], mode="lines", visible=False,
                                         showlegend=row == 1), row=row, col=2)
            if row == 1:
                fig.add_trace(go.Scatter(x=[], y=[], mode="lines", name="r", visible=False,
                                         line=dict(color="gray", dash="dot"),
                                         showlegend=False), row=1, col=2)
        fig.update_layout(
            title=dict(text=self.title, font=dict(size=12), x=0.01, xanchor="left"),
            width=980, height=560, margin=dict(l=0, r=10, t=90, b=60),
            legend=dict(orientation="h", x=0.56, xanchor="left", y=1.0, yanchor="bottom",
                        font=dict(size=9), bgcolor="rgba(255,255,255,0.8)"),
            uirevision="keep",
            scene=dict(xaxis_title=axis_titles[0], yaxis_title=axis_titles[1],
                       zaxis_title=axis_titles[2], aspectmode="cube",
                       camera=dict(eye=dict(x=1.6, y=1.6, z=1.1))))
        fig.update_yaxes(title_text="output y", row=1, col=2)
        fig.update_yaxes(title_text="control u", row=2, col=2)
        fig.update_xaxes(title_text="t [s]", row=2, col=2)
        if t_max is not None:
            fig.update_xaxes(range=[0.0, float(t_max)], row=1, col=2)
            fig.update_xaxes(range=[0.0, float(t_max)], row=2, col=2)
        return fig

    @property
    def _chosen(self) -> int:
        return 1 + len(self.marks)

    @property
    def _y_traces(self) -> list[int]:
        return list(range(self._chosen + 1, self._chosen + 1 + self.slots))

    @property
    def _ref_trace(self) -> int:
        return self._chosen + 1 + self.slots

    @property
    def _u_traces(self) -> list[int]:
        return list(range(self._ref_trace + 1, self._ref_trace + 1 + self.slots))

    # -- selecting ------------------------------------------------------------------------
    def _point_of(self, g: int) -> np.ndarray | None:
        for mk in self.marks:
            hit = np.flatnonzero(mk.groups == g)
            if hit.size:
                return mk.points[hit[0]]
        return None

    def select(self, g: int) -> None:
        """Draw group g: the code path of a click on a point of that group.

        Parameters
        ----------
        g : int
            Index of the group, in ``[0, len(groups))``.
        """
        if not 0 <= g < len(self.groups):
            raise ValueError(f"group must be in [0, {len(self.groups)}); got {g}")
        self._apply(int(g), self._point_of(int(g)))

    def _apply(self, g: int, point: np.ndarray | None) -> None:
        title, curves = self.groups[g]
        fig = self.figure
        with fig.batch_update() if hasattr(fig, "batch_update") else _nothing():
            for k, (iy, iu) in enumerate(zip(self._y_traces, self._u_traces, strict=True)):
                c = curves[k] if k < len(curves) else None
                for i, data in ((iy, None if c is None else c.y),
                                (iu, None if c is None else c.u)):
                    tr = fig.data[i]
                    if c is None:
                        tr.update(x=[], y=[], visible=False)
                    else:
                        tr.update(x=self.t, y=data, name=c.label, visible=True,
                                  showlegend=c.legend and i == iy,
                                  line=dict(color=c.color, dash=c.dash, width=c.width))
            fig.data[self._ref_trace].update(x=[self.t[0], self.t[-1]], y=[1.0, 1.0],
                                             visible=True)
            if point is not None:
                fig.data[self._chosen].update(x=[point[0]], y=[point[1]], z=[point[2]])
            fig.layout.title.text = title
        self.selected = g

    def _on_click(self, k: int, points) -> None:
        """FigureWidget click on the points of ``marks[k]``."""
        if not points.point_inds:
            return
        mk = self.marks[k]
        i = int(points.point_inds[0])
        self._apply(int(mk.groups[i]), mk.points[i])

    # -- HTML -----------------------------------------------------------------------------
    def payload(self) -> dict[str, Any]:
        """What the page script needs: the time grid and every group's encoded curves.

        Returns
        -------
        dict
            JSON-ready.
        """
        groups = []
        for title, curves in self.groups:
            y, ylim = encode_signals(np.array([c.y for c in curves]))
            u, ulim = encode_signals(np.array([c.u for c in curves]))
            groups.append(dict(title=title, labels=[c.label for c in curves],
                               colors=[c.color for c in curves],
                               dashes=[c.dash for c in curves],
                               widths=[c.width for c in curves],
                               legend=[c.legend for c in curves],
                               y=y, ylim=_sig(ylim), u=u, ulim=_sig(ulim)))
        points = [self._point_of(g) for g in range(len(self.groups))]
        return dict(t=_sig(self.t), groups=groups, slots=self.slots,
                    points=[None if q is None else [float(v) for v in q] for q in points],
                    groups_of={str(1 + k): mk.groups.tolist()
                               for k, mk in enumerate(self.marks)},
                    y_traces=self._y_traces, u_traces=self._u_traces,
                    ref_trace=self._ref_trace, chosen=self._chosen, selected=self.selected)

    def decoded(self, g: int) -> tuple[np.ndarray, np.ndarray]:
        """The outputs and controls of group g as the page draws them (quantised).

        Parameters
        ----------
        g : int
            Index of the group.

        Returns
        -------
        y, u : ndarray, shape (curves, p)
        """
        G = self.payload()["groups"][g]
        return (decode_signals(G["y"], np.asarray(G["ylim"])),
                decode_signals(G["u"], np.asarray(G["ulim"])))

    def to_html(self, include_plotlyjs: bool | str = True) -> str:
        """The figure as an HTML fragment with the responses and the click script.

        Parameters
        ----------
        include_plotlyjs : bool or str
            As :func:`plotly.io.to_html`: True inlines plotly.js, False relies on the page
            (the book loads it), a str is its path or URL.

        Returns
        -------
        str
        """
        import plotly.io as pio

        if self.mode == "widget":
            raise ValueError("to_html needs mode='html'; this view was built as a widget")
        js = _SCRIPT.replace("__PAYLOAD__", json.dumps(self.payload(), separators=(",", ":"))
                             .replace("</", "<\\/"))
        # the page's column sets the width (a book's is narrower than the live figure)
        fig = self.figure.to_dict()
        fig["layout"].pop("width", None)
        fig["layout"]["autosize"] = True
        return pio.to_html(fig, include_plotlyjs=include_plotlyjs, full_html=False,
                           include_mathjax=False, post_script=js, validate=False,
                           div_id=self.element_id(), default_width="100%",
                           default_height=int(self.figure.layout.height),
                           config={"displaylogo": False, "responsive": True})

    def element_id(self) -> str:
        """A deterministic id for the figure's div (stable across runs).

        Returns
        -------
        str
        """
        import hashlib

        h = hashlib.sha1(json.dumps(self.payload()["t"]).encode()
                         + "|".join(t for t, _ in self.groups).encode())
        return "scmgv-" + h.hexdigest()[:10]

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict:
        if self.mode == "widget":
            return self.figure._repr_mimebundle_(include=include, exclude=exclude)
        import plotly.io as pio

        # the book's kernels load plotly.js in the page (scmpaper.show.views'
        # static renderer); anywhere else the fragment carries it
        static = pio.renderers.default == "scmpaper_html"
        return {"text/html": self.to_html(include_plotlyjs=not static),
                "text/plain": f"<GroupView of {len(self.groups)} groups>"}


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


_SCRIPT = (Path(__file__).with_name("static") / "group_view.js").read_text(
    encoding="utf-8")


# ------------------------------------------------------------------- the two views

def _sig(a: np.ndarray, digits: int = 6) -> list:
    """Nested lists of `a` at `digits` significant digits (compact JSON)."""
    a = np.asarray(a, dtype=float)
    return np.vectorize(lambda v: float(f"{v:.{digits}g}"), otypes=[float])(a).tolist() \
        if a.size else a.tolist()


def _display(problem: Any, X: np.ndarray, n_samples: int) -> tuple[np.ndarray, Any]:
    """Batched responses of X resampled on one display grid: t (p,), y and u (n, p)."""
    s = sample_responses(problem, np.asarray(X, dtype=float), n_samples)
    return s["t"], (s["y"], s["u"])


def _hover(names: tuple[str, ...], values: np.ndarray) -> str:
    return ", ".join(f"{n}={v:.4g}" for n, v in zip(names, values, strict=True))


def rules_view(problem: Any, placement: Any, *, title: str | None = None,
               mode: str = "auto", n_samples: int = 400, t_max: float | None = None
               ) -> GroupView:
    """The front in 3-D with the rules' designs as labelled markers, linked to responses.

    Each rule's marker (a diamond, labelled) and its best dominating front design (a
    square, when one dominates it) show, when clicked, the rule's response (red) beside
    that front design's (blue, dashed). The scene shows the first three objectives as a
    reader knows them (:func:`scmpaper.show.labels.shown`), the front coloured by the
    last.

    Parameters
    ----------
    problem : Problem
        The problem the designs were placed on (``objective_names``, ``variable_names``,
        ``responses``).
    placement : Placement
        :func:`scmpaper.evaluation.placement.place` of the rules' designs.
    title : str, optional
        Shown before the first click.
    mode : {"auto", "widget", "html"}
        See :func:`scmpaper.show.views.resolve_mode`.
    n_samples : int
        Points of the display grid of each response.
    t_max : float, optional
        End of the time window of the response plots (s).

    Returns
    -------
    GroupView
        Group i is rule i.
    """
    names = tuple(problem.objective_names)
    var = tuple(problem.variable_names)
    shown_names, Fs = shown(names, np.asarray(placement.front, float))
    keep = np.all(np.isfinite(Fs), axis=1)
    ok = np.flatnonzero(np.all(np.isfinite(placement.F), axis=1))
    best = [placement.best(i) for i in ok]
    pairs = [x for i, b in zip(ok, best, strict=True)
             for x in (placement.X[i], placement.front_set[b if b is not None else 0])]
    t, (Y, U) = _display(problem, np.array(pairs).reshape(-1, len(var)), n_samples)
    groups, rule_pts, front_pts, front_groups, hover_r, hover_f = [], [], [], [], [], []
    _, Fr = shown(names, placement.F)
    for g, (i, b) in enumerate(zip(ok, best, strict=True)):
        label = placement.labels[i]
        curves = [Curve(label, Y[2 * g], U[2 * g], RULE_COLOUR, "solid", 2.0)]
        rule_pts.append(Fr[i, :3])
        hover_r.append(f"{label}<br>{_hover(var, placement.X[i])}<br>"
                       f"{_hover(tuple(shown_names), Fr[i])}<br>eps = {placement.epsilon[i]:.3g}")
        text = f"{label}: eps = {placement.epsilon[i]:.3g}"
        if b is not None:
            curves.append(Curve("best dominating front design", Y[2 * g + 1], U[2 * g + 1],
                                FRONT_COLOUR, "dash", 2.0))
            front_pts.append(Fs[b, :3])
            front_groups.append(g)
            hover_f.append(f"dominates {label}<br>{_hover(var, placement.front_set[b])}<br>"
                           f"{_hover(tuple(shown_names), Fs[b])}")
            text += ", dominated"
        else:
            text += ", not dominated by the front"
        groups.append((text, curves))
    marks = [Marks("rules", np.array(rule_pts).reshape(-1, 3), np.arange(len(groups)),
                   hover_r, dict(size=6, color=RULE_COLOUR, symbol="diamond"),
                   text=[short_label(placement.labels[i]) for i in ok])]
    if front_pts:
        marks.append(Marks("best dominating front design", np.array(front_pts),
                           np.array(front_groups), hover_f,
                           dict(size=5, color=FRONT_COLOUR, symbol="square")))
    return GroupView(t, groups, marks, background=Fs[keep, :3],
                     background_color=Fs[keep, -1], axis_titles=tuple(shown_names[:3]),
                     color_title=shown_names[-1], title=title, mode=mode, t_max=t_max)


def family_view(problem: Any, X: np.ndarray, F: np.ndarray, *, title: str | None = None,
                mode: str = "auto", n_max: int = 100, n_samples: int = 200,
                t_max: float | None = None, selected: int | None = None) -> GroupView:
    """Designs in 3-D; a click shows the design's response on every member of the family.

    Parameters
    ----------
    problem : FamilyProblem
        Gives ``members`` (each with ``responses``), ``parameter_names`` and
        ``parameters``.
    X : ndarray, shape (n, q)
        Designs (e.g. the robust Pareto set), finite.
    F : ndarray, shape (n, k)
        Their objectives; the scene shows the first three as a reader knows them.
    title : str, optional
        Shown before the first click.
    mode : {"auto", "widget", "html"}
        See :func:`scmpaper.show.views.resolve_mode`.
    n_max : int
        Most designs shown (an evenly spread subset by the last objective beyond it: the
        page stores every member's response of each).
    n_samples : int
        Points of the display grid of each response.
    t_max : float, optional
        End of the time window of the response plots (s).
    selected : int, optional
        Index (into the shown designs) of the design drawn first.

    Returns
    -------
    GroupView
        Group i is the i-th shown design; ``view.shown`` holds their rows of X. The
        members are coloured by their first uncertain parameter (viridis, low to high);
        the legend names the nominal, the hover text every member.
    """
    import matplotlib
    import matplotlib.colors

    X, F = np.asarray(X, float), np.asarray(F, float)
    names = tuple(problem.objective_names)
    rows = np.arange(X.shape[0])
    if rows.size > n_max:
        order = np.argsort(F[:, -1], kind="stable")
        rows = np.sort(order[np.linspace(0, rows.size - 1, n_max).round().astype(int)])
    shown_names, Fs = shown(names, F[rows])
    members = problem.members
    per = [_display(m, X[rows], n_samples) for m in members]  # one batch per member
    t = per[0][0]
    values = np.asarray(problem.parameters, float)
    # members coloured by their first uncertain parameter (by their index without one)
    first = values[:, 0] if values.size else np.arange(len(members), dtype=float)
    z = (first - first.min()) / (np.ptp(first) or 1.0)
    colours = [matplotlib.colors.to_hex(matplotlib.colormaps["viridis"](v)) for v in z]
    labels = [("nominal" if j == 0 else f"member {j}")
              + (f" ({_hover(tuple(problem.parameter_names), values[j])})" if values.size
                 else "") for j in range(len(members))]
    groups = []
    for g, i in enumerate(rows):
        curves = [Curve(labels[j], Y[g], U[g], "black" if j == 0 else colours[j], "solid",
                        2.5 if j == 0 else 1.2, legend=j == 0)
                  for j, (_, (Y, U)) in enumerate(per)]
        groups.append((f"{_hover(tuple(problem.variable_names), X[i])}<br>"
                       f"{_hover(tuple(shown_names), Fs[g])}", curves))
    marks = [Marks("designs", Fs[:, :3], np.arange(rows.size),
                   [_hover(tuple(shown_names), f) for f in Fs],
                   dict(size=3.5, color=Fs[:, -1].astype(np.float32), colorscale="Viridis",
                        colorbar=_COLORBAR | dict(title=dict(text=shown_names[-1],
                                                             side="top"))))]
    view = GroupView(t, groups, marks, axis_titles=tuple(shown_names[:3]), title=title,
                     mode=mode, t_max=t_max, selected=selected)
    view.shown = rows
    return view
