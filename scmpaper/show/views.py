"""Linked views: click a Pareto point, see its step response.

:func:`linked_view` draws the Pareto front (objective space, the paper's
Figs. 3 and 7) or the Pareto set (design space, Figs. 2 and 6) as a 3-D
scatter beside a 2-D figure with the step response (output y and reference
r) and the control signal u of the design last clicked, the way the paper's
Figs. 4 and 8 show one chosen design.

The same call works in two worlds:

``"widget"``
    In a live kernel: :class:`plotly.graph_objects.FigureWidget` and
    ipywidgets; a click runs Python and computes ``problem.response(x)``
    at full resolution.
``"html"``
    In rendered HTML (no kernel): plain plotly.js figures, a compact
    per-design response store (see :func:`response_store`) and a small
    script that answers ``plotly_click`` by redrawing the response figure.

``mode="auto"`` picks ``"html"`` when the environment variable
``SCMPAPER_RENDER=html`` is set (``scmpaper render`` sets it for the kernels
it starts) or :func:`use_static_renderer` was called, ``"widget"`` in any
other IPython kernel, and ``"html"`` outside a kernel.

A short click that plotly does not report
-----------------------------------------
plotly.js picks a 3-D point only when its pick lands while the button is down
(a quick click often gets none) and only within about 5 px of the point,
though it reports the hover from about 10 px. So a press and release that
moved less than 5 px and brought no ``plotly_click`` selects the point of the
last ``plotly_hover``: the one whose tooltip is under the pointer. The page
script does this itself; in a live kernel a small anywidget next to the
scatter (``static/tap_detector.js``) watches the same events in the browser
and sends Python the hovered point.

A rotation drag that starts on a point is not a click
----------------------------------------------------
plotly.js emits ``plotly_click`` for a 3-D scatter while a mouse button is
down over a point, i.e. on mouse-down, and again for every point that
passes under the pointer while the button is held. So a drag that rotates
the scene and starts on a point fires clicks.

* HTML: the script sees the pointer itself. A click that arrives while the
  button is down is only *pending*; it is committed on pointer-up if the
  pointer moved less than 5 px since pointer-down and discarded otherwise.
  This is exact.
* Widget: Python sees no mouse-up. It sees the click(s) and, when a drag
  ends, a ``plotly_relayout`` with the new ``scene.camera`` (a plain click
  sends none: plotly.js reports the camera only if it changed). So a click
  is applied at once (instant feedback) and remembered as a gesture; a
  camera change that differs from the last known camera and arrives within
  ``gesture_timeout`` seconds of the gesture's last click rolls the
  selection back to what it was before the gesture. Limit: a drag held
  longer than ``gesture_timeout`` keeps its click, and a separate rotation
  begun on empty space within that time after a click undoes the click.
"""

from __future__ import annotations

import functools
import hashlib
import html
import json
import os
import time
import uuid
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import one_of
from .._files import atomic_copy, atomic_write
from .labels import shown

# The response samples and their encoding are computation, kept in viewdata; they are
# re-exported here because callers (tests, notebooks) import them from scmpaper.show.views.
from .viewdata import (
    _round,
    decode_signals,
    display_grid,
    encode_signals,
    response_store,
    sample_responses,
    samples_for_budget,
)

ENV_RENDER = "SCMPAPER_RENDER"
_SPACE_LABELS = {"front": "Pareto front", "set": "Pareto set"}
_static = False


# --------------------------------------------------------------------------- mode switch

def use_static_renderer() -> None:
    """Make this kernel write static HTML: plotly figures as HTML divs, linked views as HTML.

    Run in every kernel of the book build, before the first cell (the kernel
    configuration of :mod:`scmpaper.app.sphinx_ext`). The page loads plotly.js itself,
    from the site, so the divs carry neither plotly.js nor MathJax: plotly's own
    ``HtmlRenderer`` always adds a MathJax script from a CDN, this renderer none.
    """
    global _static
    import plotly.io as pio

    pio.renderers["scmpaper_html"] = _static_html_renderer()
    pio.renderers.default = "scmpaper_html"
    os.environ[ENV_RENDER] = "html"
    _static = True


def _static_html_renderer():
    """plotly renderer: a ``text/html`` div without plotly.js and without MathJax."""
    import plotly.io as pio
    from plotly.io._base_renderers import MimetypeRenderer

    class StaticHtml(MimetypeRenderer):
        def to_mimebundle(self, fig_dict):
            return {"text/html": pio.to_html(fig_dict, include_plotlyjs=False,
                                             include_mathjax=False, full_html=False,
                                             default_width="100%", default_height=525,
                                             validate=False, config={"responsive": True})}

    return StaticHtml()


def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython is a dependency of ipywidgets
        return False
    shell = get_ipython()
    return shell is not None and hasattr(shell, "kernel")


def resolve_mode(mode: str = "auto") -> str:
    """Return ``"widget"`` or ``"html"`` for `mode` (``"auto"``, ``"widget"`` or ``"html"``).

    Parameters
    ----------
    mode : {"auto", "widget", "html"}
        ``"auto"`` is resolved as in the module docstring; the others are returned as
        they are.

    Returns
    -------
    str
        ``"widget"`` or ``"html"``.

    Raises
    ------
    ValueError
        For any other `mode`.
    """
    if mode not in ("auto", "widget", "html"):
        raise ValueError(f"mode must be 'auto', 'widget' or 'html'; got {mode!r}")
    if mode != "auto":
        return mode
    if _static or os.environ.get(ENV_RENDER, "").lower() == "html":
        return "html"
    return "widget" if _in_kernel() else "html"


# --------------------------------------------------------------------------- figures

#: Longest line of the response figure's title; longer ones break (the page script, too).
TITLE_LINE = 42


def _fmt(names: tuple[str, ...], values: np.ndarray) -> str:
    """``name=value`` pairs, 4 significant digits, lines of at most TITLE_LINE characters."""
    lines = [""]
    for n, v in zip(names, values, strict=True):
        item = f"{n}={v:.4g}"
        if lines[-1] and len(lines[-1]) + 2 + len(item) > TITLE_LINE:
            lines.append(item)
        else:
            lines[-1] = f"{lines[-1]}, {item}" if lines[-1] else item
    return "<br>".join(lines)


def response_title(problem: Any, x: np.ndarray, f: np.ndarray) -> str:
    """Title of the response figure: the design's parameters and its objectives.

    Parameters
    ----------
    problem : Problem
        Gives ``variable_names`` and ``objective_names``.
    x : ndarray, shape (q,)
        The design.
    f : ndarray, shape (k,)
        Its objectives, as minimised; they are shown as the quantities a reader knows
        (:func:`scmpaper.show.labels.shown`: the phase margin as PM in degrees, positive).

    Returns
    -------
    str
        ``name=value`` pairs (4 significant digits), the design on the first line and the
        objectives on the next (HTML ``<br>`` between lines; a line longer than
        :data:`TITLE_LINE` characters breaks).
    """
    names, values = shown(tuple(problem.objective_names), np.asarray(f, dtype=float)[None])
    return f"{_fmt(tuple(problem.variable_names), x)}<br>{_fmt(tuple(names), values[0])}"


def _space_title(title: str | None, space: str) -> str:
    """The 3-D figure's title: ``"<title>: Pareto front"`` or ``"<title>: Pareto set"``."""
    return f"{title}: {_SPACE_LABELS[space]}" if title else _SPACE_LABELS[space]


def _scatter_figure(widget: bool, space_data: np.ndarray, labels: tuple[str, ...],
                    hover: np.ndarray, hover_names: tuple[str, ...], color: np.ndarray,
                    color_name: str, title: str | None, space: str):
    import plotly.graph_objects as go

    template = "<br>".join(f"{n}=%{{customdata[{j}]:.5g}}" for j, n in enumerate(hover_names))
    cloud = go.Scatter3d(
        x=space_data[:, 0].astype(np.float32), y=space_data[:, 1].astype(np.float32),
        z=space_data[:, 2].astype(np.float32), mode="markers", name=_SPACE_LABELS[space],
        customdata=hover.astype(np.float32), hovertemplate=template + "<extra></extra>",
        marker=dict(size=2.5, color=color.astype(np.float32), colorscale="Viridis",
                    colorbar=dict(title=dict(text=color_name), len=0.7, thickness=14,
                                      x=0.86, xanchor="left")))
    chosen = go.Scatter3d(x=[], y=[], z=[], mode="markers", name="chosen", hoverinfo="skip",
                          marker=dict(size=7, color="red", symbol="diamond",
                                      line=dict(color="black", width=1)))
    layout = go.Layout(
        title=dict(text=_space_title(title, space), x=0.01, xanchor="left", y=0.985,
                   yanchor="top", font=dict(size=14)),
        width=500, height=480, margin=dict(l=0, r=0, t=50, b=0), showlegend=False,
        uirevision="keep",  # keep the camera when the data change
        # plotly clips the scene to its domain and draws the axis titles outside the data
        # box: a box smaller than plotly's default (aspect ratio 1, eye 1.25) keeps them
        # inside however narrow the view; the colour bar sits right of the domain
        scene=dict(xaxis_title=labels[0], yaxis_title=labels[1], zaxis_title=labels[2],
                   domain=dict(x=[0.0, 0.84], y=[0.0, 1.0]), aspectmode="manual",
                   aspectratio=dict(x=0.72, y=0.72, z=0.62),
                   camera=dict(eye=dict(x=1.45, y=1.45, z=1.1))))
    cls = go.FigureWidget if widget else go.Figure
    return cls(data=[cloud, chosen], layout=layout)


def _response_figure(widget: bool, title: str):
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, row_heights=[0.62, 0.38],
                        vertical_spacing=0.06, figure=go.FigureWidget() if widget else None)
    fig.add_trace(go.Scatter(x=[], y=[], name="y", mode="lines", line=dict(color="#1f77b4")),
                  row=1, col=1)
    fig.add_trace(go.Scatter(x=[], y=[], name="r", mode="lines",
                             line=dict(color="gray", dash="dash")), row=1, col=1)
    fig.add_trace(go.Scatter(x=[], y=[], name="u", mode="lines", line=dict(color="#d62728")),
                  row=2, col=1)
    # the legend sits in the lower right corner of the output panel: a step response is
    # near the reference there, at the top, so the legend covers none of the curves
    fig.update_layout(title=dict(text=title, font=dict(size=12), x=0.02, xanchor="left"),
                      width=460, height=480, margin=dict(l=60, r=10, t=70, b=40),
                      legend=dict(orientation="h", x=0.99, xanchor="right", y=0.43,
                                  yanchor="bottom", bgcolor="rgba(255,255,255,0.8)"))
    fig.update_yaxes(title_text="output y, reference r", row=1, col=1)
    fig.update_yaxes(title_text="control u", row=2, col=1)
    fig.update_xaxes(title_text="t [s]", row=2, col=1)
    return fig


# --------------------------------------------------------------------------- the view

class LinkedView:
    """A Pareto front / set scatter linked to the step response of the clicked design.

    Build it with :func:`linked_view`. Attributes: ``scatter`` (3-D figure),
    ``response`` (2-D figure), ``selected`` (index of the shown design or None),
    ``space`` (``"front"`` or ``"set"``), ``mode``. In widget mode ``widget`` is the
    ipywidgets box to display; in HTML mode :meth:`to_html` gives the page fragment.

    Parameters
    ----------
    problem : Problem
        Gives ``variable_names``, ``objective_names`` and ``response(x)``; at least 3 of
        each.
    pareto_set : ndarray, shape (m, q)
        Designs, finite.
    pareto_front : ndarray, shape (m, k)
        Their objectives, finite.
    color : str, optional
        An objective or variable name to colour the points by (default: last objective).
    title : str, optional
        What the view shows, e.g. ``"Sect. 4.2"``: the 3-D figure's title is
        ``"<title>: Pareto front"`` or ``"<title>: Pareto set"``, following the space shown
        (just "Pareto front" or "Pareto set" without it).
    mode : {"auto", "widget", "html"}
        See :func:`resolve_mode`.
    space : {"front", "set"}
        The space shown first: objectives or designs.
    selected : int, optional
        Index of the design shown first.
    max_bytes : int
        Size budget of the HTML fragment without plotly.js; sets the number of stored
        samples per response.
    n_samples : int, optional
        Display samples per response in HTML mode; default from `max_bytes` (at most 300).
    gesture_timeout : float
        Seconds after a click within which a camera change undoes it (widget mode, see the
        module docstring).
    t_max : float, optional
        End of the time window of the response plot (s); the whole response is kept.
    clock : callable
        ``clock()`` returns the time in seconds for `gesture_timeout` (replaceable in
        tests).

    Raises
    ------
    ValueError
        For shapes that do not match the problem, non-finite designs or objectives, fewer
        than 3 variables or objectives, or a bad `color`, `space`, `selected` or `t_max`.
    """

    def __init__(self, problem: Any, pareto_set: np.ndarray, pareto_front: np.ndarray, *,
                 color: str | None = None, title: str | None = None, mode: str = "auto",
                 space: str = "front", selected: int | None = None,
                 max_bytes: int = 4_500_000, n_samples: int | None = None,
                 gesture_timeout: float = 2.0, t_max: float | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.mode = resolve_mode(mode)
        X = np.asarray(pareto_set, dtype=float)
        F = np.asarray(pareto_front, dtype=float)
        var, obj = tuple(problem.variable_names), tuple(problem.objective_names)
        if X.ndim != 2 or X.shape[1] != len(var):
            raise ValueError(f"pareto_set must have shape (m, {len(var)}); got {X.shape}")
        if F.ndim != 2 or F.shape != (X.shape[0], len(obj)):
            raise ValueError(f"pareto_front must have shape ({X.shape[0]}, {len(obj)}) to "
                             f"match pareto_set; got {F.shape}")
        if len(var) < 3 or len(obj) < 3:
            raise ValueError("a 3-D linked view needs at least 3 variables and 3 objectives; "
                             f"got {len(var)} and {len(obj)}")
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(F))):
            raise ValueError("pareto_set and pareto_front must be finite (drop unstable designs)")
        color = color or obj[-1]
        one_of(color, var + obj, "color")
        one_of(space, tuple(_SPACE_LABELS), "space")
        if selected is not None and not 0 <= selected < X.shape[0]:
            raise ValueError(f"selected must be in [0, {X.shape[0]}); got {selected}")
        if t_max is not None and not (np.isfinite(t_max) and t_max > 0):
            raise ValueError(f"t_max must be a finite time > 0; got {t_max!r}")
        self.problem, self.X, self.F, self.color, self.space = problem, X, F, color, space
        self.names = var + obj
        self.selected: int | None = None
        self.gesture_timeout, self._clock = float(gesture_timeout), clock
        self._gesture: dict[str, Any] | None = None
        self._max_bytes = int(max_bytes)
        self._n_samples = n_samples
        self._samples: dict[str, np.ndarray] | None = None
        # what a reader sees: the phase margin as PM [deg] > 0, not the minimised -PM
        self._shown_names, self._Fs = shown(obj, F)
        readable = np.hstack([X, self._Fs])
        col = (var + obj).index(color)
        self._color = readable[:, col]
        widget = self.mode == "widget"
        self.scatter = _scatter_figure(widget, self._space_data(space), self._labels(space),
                                       readable, var + tuple(self._shown_names), self._color,
                                       (var + tuple(self._shown_names))[col], title, space)
        self._title = title
        self._camera = self.scatter.layout.scene.camera.to_plotly_json()
        self.response = _response_figure(widget, "Click a point to see its step response")
        if t_max is not None:  # the time window shown; the whole response is still stored
            self.response.update_xaxes(range=[0.0, float(t_max)])
        if widget:
            self._wire_widget()
        if selected is not None:
            self.select(selected)

    # -- shared pieces ---------------------------------------------------------------
    def _space_data(self, space: str) -> np.ndarray:
        return (self._Fs if space == "front" else self.X)[:, :3]

    def _labels(self, space: str) -> tuple[str, ...]:
        names = self._shown_names if space == "front" else self.problem.variable_names
        return tuple(names)[:3]

    def design_response(self, i: int):
        """(t, y, u) drawn for design i: the full response live, the stored one in HTML.

        Parameters
        ----------
        i : int
            Index of the design.

        Returns
        -------
        t_y, y, u, t_u : ndarray
            The output y on its times ``t_y`` and the control u on its times ``t_u``; in
            HTML mode ``t_y`` also holds the response's own peak sample.
        """
        if self.mode == "widget":
            r = self.problem.response(self.X[i])
            return np.asarray(r.t), np.asarray(r.y), np.asarray(r.u), np.asarray(r.t)
        s = self.samples
        t, y = _insert_peak(s["t"], s["y"][i], s["peak"][i])
        return t, y, s["u"][i], s["t"]

    @property
    def samples(self) -> dict[str, np.ndarray]:
        """Resampled responses of every design (HTML mode), computed once on first use."""
        if self._samples is None:
            m = self.X.shape[0]
            n = self._n_samples or samples_for_budget(m, self._max_bytes - self._fixed_bytes())
            self._samples = sample_responses(self.problem, self.X, n)
            # what the page decodes, so Python's figure and the page's agree to the bit
            for key in ("y", "u"):
                codes, lim = encode_signals(self._samples[key])
                self._samples[key] = decode_signals(codes, np.asarray(_round(lim)))
        return self._samples

    def _fixed_bytes(self) -> int:
        """Size of the HTML fragment apart from the encoded response samples (an estimate)."""
        import plotly.io as pio

        designs = json.dumps([_round(self.X, 5), _round(self.F, 5)], separators=(",", ":"))
        per_design = 110  # limits and peak (3 pairs of 6-digit numbers) and the quotes
        return (len(pio.to_json(self.scatter, validate=False)) + len(designs)
                + per_design * self.X.shape[0] + len(_JS) + 10_000)

    def select(self, i: int) -> None:
        """Show design i: the same code path as a click on its point.

        Parameters
        ----------
        i : int
            Index of the design, in ``[0, m)``.
        """
        self._click(int(i))

    def show_space(self, space: str) -> None:
        """Show the Pareto front (``"front"``, objective space) or set (``"set"``).

        Parameters
        ----------
        space : {"front", "set"}
            The space to show; the selected design stays marked.
        """
        one_of(space, tuple(_SPACE_LABELS), "space")
        self.space = space
        data, labels = self._space_data(space), self._labels(space)
        with self._batch(self.scatter):
            self.scatter.data[0].update(x=data[:, 0].astype(np.float32),
                                        y=data[:, 1].astype(np.float32),
                                        z=data[:, 2].astype(np.float32),
                                        name=_SPACE_LABELS[space])
            self.scatter.layout.scene.update(xaxis_title=labels[0], yaxis_title=labels[1],
                                             zaxis_title=labels[2])
            self.scatter.layout.title.text = _space_title(self._title, space)
            self._highlight()

    @staticmethod
    def _batch(fig):
        import contextlib
        return fig.batch_update() if hasattr(fig, "batch_update") else contextlib.nullcontext()

    def _highlight(self) -> None:
        trace = self.scatter.data[1]
        if self.selected is None:
            trace.update(x=[], y=[], z=[])
            return
        p = self._space_data(self.space)[self.selected]
        trace.update(x=[float(p[0])], y=[float(p[1])], z=[float(p[2])])

    def _apply(self, i: int | None) -> None:
        self.selected = i
        with self._batch(self.scatter):
            self._highlight()
        with self._batch(self.response):
            if i is None:
                for tr in self.response.data:
                    tr.update(x=[], y=[])
                self.response.layout.title.text = "Click a point to see its step response"
                return
            ty, y, u, tu = self.design_response(i)
            self.response.data[0].update(x=ty, y=y)
            self.response.data[1].update(x=[float(ty[0]), float(ty[-1])], y=[1.0, 1.0])
            self.response.data[2].update(x=tu, y=u)
            self.response.layout.title.text = response_title(self.problem, self.X[i], self.F[i])

    # -- widget mode: click, camera and the rotation gesture -------------------------
    def _wire_widget(self) -> None:
        import ipywidgets as w

        self.scatter.data[0].on_click(self._on_click)
        self.scatter.layout.scene.on_change(self._on_camera, "camera")
        self._toggle = w.ToggleButtons(options=[("Pareto front", "front"), ("Pareto set", "set")],
                                       value=self.space)
        self._toggle.observe(lambda ch: self.show_space(ch["new"]), names="value")
        # a short click plotly does not report: the tap detector sends the hovered point
        key = f"scmpaper-lv-{uuid.uuid4().hex[:12]}"
        self._tap = _tap_detector(key)
        self._tap.observe(self._on_tap, names="tap")
        self.widget = w.VBox([self._toggle, w.HBox([self.scatter, self.response]), self._tap])
        self.widget.add_class(key)

    def _on_tap(self, change: dict) -> None:
        """Tap detector callback: a click plotly did not report, on the hovered point."""
        i = (change.get("new") or {}).get("i")
        if i is not None:
            self._click(int(i))

    def _on_click(self, trace, points, state) -> None:
        """FigureWidget click callback; `state` is None for 3-D traces."""
        if points.point_inds:
            self._click(int(points.point_inds[0]))

    def _click(self, i: int) -> None:
        if not 0 <= i < self.X.shape[0]:
            raise ValueError(f"point index must be in [0, {self.X.shape[0]}); got {i}")
        if i == self.selected:
            # plotly.js re-emits a click when the scene redraws with the button held (our
            # own highlight update does that): the shown design changes nothing
            return
        now = self._clock()
        g = self._gesture
        if g is None or now - g["last"] > self.gesture_timeout:
            # a new gesture: remember what to roll back to if it turns out to be a drag
            self._gesture = g = {"before": self.selected}
        g["last"] = now
        self._apply(i)

    def _on_camera(self, scene, camera) -> None:
        cam = camera.to_plotly_json() if hasattr(camera, "to_plotly_json") else dict(camera)
        changed = not _same_camera(cam, self._camera)
        self._camera = cam
        g, self._gesture = self._gesture, None
        if changed and g is not None and self._clock() - g["last"] <= self.gesture_timeout:
            self._apply(g["before"])  # the click began a rotation drag: undo it

    # -- HTML mode ------------------------------------------------------------------
    def store(self) -> dict[str, Any]:
        """Everything the page's script needs, as plain JSON (no typed arrays)."""
        s = response_store(self.samples) if self.X.shape[0] else response_store(
            {"t": np.empty(0), "y": np.empty((0, 0)), "u": np.empty((0, 0)),
             "peak": np.empty((0, 2))})
        s.update(
            X=_round(self.X, 5), F=_round(self._Fs, 5),  # as shown (PM > 0)
            variable_names=list(self.problem.variable_names),
            objective_names=list(self._shown_names),
            labels={k: list(self._labels(k)) for k in _SPACE_LABELS},
            space_titles={k: _space_title(self._title, k) for k in _SPACE_LABELS},
            space=self.space, selected=self.selected)
        return s

    def element_id(self) -> str:
        """Deterministic id of the HTML fragment (stable across runs, for nbval)."""
        h = hashlib.sha1(self.X.tobytes() + self.F.tobytes() + self.color.encode())
        return "scmlv-" + h.hexdigest()[:10]

    def to_html(self, include_plotlyjs: bool | str = False) -> str:
        """HTML fragment: both figures, the response store and the linking script.

        Parameters
        ----------
        include_plotlyjs : bool or str
            False: the page loads plotly.js itself (``scmpaper render`` pages do, in
            ``<head>``); True: inline it (about 4.7 MB); a str: the path or URL of a
            ``plotly.min.js`` to load with a script tag (use a local relative path).
        """
        import plotly.io as pio

        if self.mode == "widget":
            raise ValueError("to_html needs mode='html'; this view was built as a widget")
        uid = self.element_id()
        scatter = json.loads(pio.to_json(self.scatter, validate=False))
        response = json.loads(pio.to_json(self.response, validate=False))
        parts = []
        if include_plotlyjs is True:
            from plotly.offline import get_plotlyjs
            parts.append(f"<script>{get_plotlyjs()}</script>")
        elif isinstance(include_plotlyjs, str):
            parts.append(f'<script src="{html.escape(include_plotlyjs)}"></script>')
        parts.append(
            # the script sizes both figures to the width the page gives the view
            f'<div id="{uid}" class="scmpaper-linked-view" style="display:flex;flex-wrap:wrap;'
            f'align-items:flex-start;width:100%;min-height:420px">'
            f'<div id="{uid}-scatter"></div><div id="{uid}-response"></div></div>')
        payload = {"store": self.store(), "scatter": scatter, "response": response}
        parts.append(f'<script type="application/json" id="{uid}-data">'
                     f"{_json_for_script(payload)}</script>")
        parts.append(f"<script>{_JS.replace('__UID__', uid)}</script>")
        return "\n".join(parts)

    def write_html(self, path: str | os.PathLike, plotlyjs: str = "plotly.min.js") -> Path:
        """Write a standalone page; plotly.js is copied next to it as `plotlyjs` (no CDN).

        Parameters
        ----------
        path : str or path-like
            The HTML file, written atomically.
        plotlyjs : str
            File name of plotly.js, relative to the page's folder; copied there unless it
            exists.

        Returns
        -------
        Path
            `path`.
        """
        path = Path(path)
        page = ("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>"
                f"{html.escape(self._title or 'Linked view')}</title></head><body>\n"
                f"{self.to_html(include_plotlyjs=plotlyjs)}\n</body></html>\n")
        js = path.parent / plotlyjs
        if not js.exists():
            copy_plotlyjs(js)
        atomic_write(path, page)
        return path

    # -- display ----------------------------------------------------------------------
    def _repr_mimebundle_(self, include=None, exclude=None) -> dict:
        if self.mode == "widget":
            return self.widget._repr_mimebundle_(include=include, exclude=exclude)
        return {"text/html": self.to_html(include_plotlyjs=not _static),
                "text/plain": f"<LinkedView of {self.X.shape[0]} designs>"}


def linked_view(problem: Any, pareto_set: np.ndarray, pareto_front: np.ndarray, *,
                color: str | None = None, title: str | None = None, mode: str = "auto",
                **kwargs: Any) -> LinkedView:
    """Pareto front / set scatter linked to the step response of the clicked design.

    Parameters
    ----------
    problem : Problem
        Gives ``variable_names``, ``objective_names`` and ``response(x)``.
    pareto_set : ndarray, shape (m, q)
        Designs (the paper's Pareto set, e.g. Fig. 6).
    pareto_front : ndarray, shape (m, k)
        Their objectives ``[t_p, M_p, e_IAE]`` (15)-(16), e.g. Fig. 7.
    color : str, optional
        An objective or variable name to colour the points by (default: last objective).
    title : str, optional
        What the view shows, e.g. ``"Sect. 4.2"``; the 3-D figure's title is
        ``"<title>: Pareto front"`` or ``"<title>: Pareto set"``.
    mode : {"auto", "widget", "html"}
        See the module docstring.
    **kwargs
        ``space`` ("front" or "set", the view shown first), ``selected`` (index shown
        first), ``t_max`` (end of the time window of the response plot, s), ``max_bytes``
        (size budget of the HTML fragment without plotly.js, default 4.5 MB), ``n_samples``
        (display samples per response, default from the budget, at most 300),
        ``gesture_timeout`` (s, widget mode).

    Returns
    -------
    LinkedView
        Displays itself in a notebook.
    """
    return LinkedView(problem, pareto_set, pareto_front, color=color, title=title, mode=mode,
                      **kwargs)


# --------------------------------------------------------------------------- helpers

def _insert_peak(t: np.ndarray, y: np.ndarray, peak: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Insert the response's own peak sample into a display series (as the page does)."""
    j = int(np.searchsorted(t, peak[0], side="left"))
    return np.insert(t, j, peak[0]), np.insert(y, j, peak[1])


#: plotly's scene camera where the layout leaves a part of it out.
_DEFAULT_CAMERA = {"eye": {"x": 1.25, "y": 1.25, "z": 1.25}, "center": {"x": 0, "y": 0, "z": 0},
                   "up": {"x": 0, "y": 0, "z": 1}, "projection": {"type": "perspective"}}


def _full_camera(cam: dict | None) -> dict:
    """`cam` with plotly's defaults for the parts it leaves out (None: the default camera)."""
    cam = cam or {}
    return {k: ({**v, **{a: b for a, b in (cam.get(k) or {}).items() if b is not None}})
            for k, v in _DEFAULT_CAMERA.items()}


def _same_camera(a: dict | None, b: dict | None, tol: float = 1e-6) -> bool:
    """Whether two cameras are the same view, up to float noise (plotly reports its layout's
    camera back with the last digits changed) and to the parts either leaves at default."""
    fa, fb = _flatten(_full_camera(a)), _flatten(_full_camera(b))
    if fa.keys() != fb.keys():
        return False
    return all(abs(fa[k] - fb[k]) <= tol if isinstance(fa[k], float) and isinstance(fb[k], float)
               else fa[k] == fb[k] for k in fa)


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        elif v is not None:
            out[prefix + k] = float(v) if isinstance(v, int | float) else v
    return out


def _tap_detector(key: str):
    """The anywidget that sends a short click plotly did not report (see tap_detector.js)."""
    import ipywidgets as w

    return _tap_detector_class()(key=key, layout=w.Layout(height="0px", width="0px"))


@functools.cache
def _tap_detector_class() -> type:
    """The widget class, made once, in the live view only (it needs anywidget)."""
    import anywidget
    import traitlets

    class TapDetector(anywidget.AnyWidget):
        # the live view's click fallback, run next to the FigureWidget scatter
        _esm = (resources.files("scmpaper.show") / "static" / "tap_detector.js").read_text(
            encoding="utf-8")
        key = traitlets.Unicode("").tag(sync=True)
        tap = traitlets.Dict({}).tag(sync=True)

    return TapDetector


def _json_for_script(obj: Any) -> str:
    """JSON safe inside a <script> element."""
    return json.dumps(obj, separators=(",", ":")).replace("</", "<\\/")


def copy_plotlyjs(dest: str | os.PathLike) -> Path:
    """Copy the plotly.min.js shipped with the plotly package to `dest` (atomically).

    Parameters
    ----------
    dest : path-like
        Target file.

    Returns
    -------
    Path
    """
    return atomic_copy(plotlyjs_source(), dest)


def plotlyjs_source() -> Path:
    """The plotly.min.js that the installed plotly package ships (no network needed).

    Returns
    -------
    Path
    """
    import plotly

    return Path(plotly.__file__).parent / "package_data" / "plotly.min.js"


def view_subset(front: np.ndarray, n_max: int = 6000, seed: int = 0) -> np.ndarray:
    """Rows of `front` to show in a linked view: all if at most `n_max`, else a fixed
    random subset of `n_max`. The design with the smallest last objective comes first.

    A rendered view stores a response per shown design within a 5 MB budget, so fewer
    designs keep more samples per response.

    Parameters
    ----------
    front : ndarray, shape (m, k)
        Objective values of the designs.
    n_max : int
        Most designs to show.
    seed : int
        Seed of the subset.

    Returns
    -------
    ndarray of int
        Row indices, the best design first.
    """
    n = front.shape[0]
    best = int(np.argmin(front[:, -1]))
    if n <= n_max:
        rest = np.delete(np.arange(n), best)
    else:
        rng = np.random.default_rng(seed)
        rest = np.sort(rng.choice(np.delete(np.arange(n), best), n_max - 1, replace=False))
    return np.concatenate([[best], rest])


# The page script (scmpaper/show/static/linked_view.js, shipped as package data). It mirrors
# LinkedView._apply / show_space / _insert_peak and decodes the store as decode_signals does.
# A click while the button is down only becomes pending and is committed on pointer-up if the
# pointer did not move (a rotation drag is not a click).
_JS = (resources.files("scmpaper.show") / "static" / "linked_view.js").read_text(encoding="utf-8")

__all__ = ["ENV_RENDER", "LinkedView", "copy_plotlyjs", "decode_signals", "display_grid",
           "encode_signals", "linked_view", "plotlyjs_source", "resolve_mode", "response_store",
           "response_title", "sample_responses", "samples_for_budget", "use_static_renderer",
           "view_subset"]
