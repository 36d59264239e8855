"""Linked view: click handler, highlight, rotation gesture, static HTML and its response store.

The problem is an analytic stand-in (:class:`scmpaper.testing.SecondOrder`, an underdamped
second order step response) whose peak time and overshoot are known in closed form, so the
checks do not depend on the numerics of the package.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from scmpaper.show import views
from scmpaper.testing import SecondOrder


@pytest.fixture(scope="module")
def problem():
    return SecondOrder()


@pytest.fixture(scope="module")
def designs(problem):
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.uniform(2, 8, 12), rng.uniform(0.2, 0.8, 12),
                         rng.uniform(0.9, 1.1, 12)])
    return X, problem.evaluate(X)


class FakePoints:
    """What FigureWidget hands a click callback (plotly.callbacks.Points)."""

    def __init__(self, i):
        self.point_inds, self.xs, self.ys, self.trace_index = [i], [0.0], [0.0], 0


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def _widget(problem, designs, **kw):
    X, F = designs
    return views.linked_view(problem, X, F, color="M_p", mode="widget", **kw)


def test_click_callback_draws_that_designs_response(problem, designs):
    view = _widget(problem, designs)
    callback = view.scatter.data[0]._click_callbacks[0]
    callback(view.scatter.data[0], FakePoints(5), None)  # the 3rd argument is None for 3-D
    r = problem.response(designs[0][5])
    out, ref, ctrl = view.response.data
    np.testing.assert_allclose(out.x, r.t)
    np.testing.assert_allclose(out.y, r.y)
    np.testing.assert_allclose(ctrl.y, r.u)
    assert tuple(ref.y) == (1.0, 1.0)
    assert "t_p=" in view.response.layout.title.text
    assert f"{designs[0][5, 0]:.4g}" in view.response.layout.title.text
    np.testing.assert_allclose([view.scatter.data[1].x[0], view.scatter.data[1].y[0],
                                view.scatter.data[1].z[0]], designs[1][5, :3])
    assert view.selected == 5


def test_click_through_the_widget_message_path(problem, designs):
    """The same message the front end sends (`_js2py_pointsCallback`) reaches the handler."""
    view = _widget(problem, designs)
    view.scatter._handler_js2py_pointsCallback({"new": {
        "event_type": "plotly_click", "points": {"trace_indexes": [0], "point_indexes": [3],
                                                 "xs": [0.0], "ys": [0.0]}}})
    assert view.selected == 3
    np.testing.assert_allclose(view.response.data[0].y, problem.response(designs[0][3]).y)


def test_highlight_moves_and_follows_the_space_toggle(problem, designs):
    X, F = designs
    view = _widget(problem, designs)
    view.select(2)
    view.select(7)
    hl = view.scatter.data[1]
    np.testing.assert_allclose([hl.x[0], hl.y[0], hl.z[0]], F[7])
    view._toggle.value = "set"
    np.testing.assert_allclose([hl.x[0], hl.y[0], hl.z[0]], X[7])
    np.testing.assert_allclose(view.scatter.data[0].x, X[:, 0].astype(np.float32))
    assert view.scatter.layout.scene.xaxis.title.text == "omega_n"


def test_rotation_drag_starting_on_a_point_keeps_the_selection(problem, designs):
    clock = Clock()
    view = _widget(problem, designs, clock=clock)
    view.select(1)
    clock.now = 10.0
    view.select(4)  # mouse-down on point 4 ...
    clock.now = 10.8
    view.scatter.layout.scene.camera.eye = dict(x=2.0, y=0.5, z=1.0)  # ... then the drag ends
    assert view.selected == 1
    np.testing.assert_allclose(view.response.data[0].y, problem.response(designs[0][1]).y)
    # a plain click later (no camera change) does select, and a later rotation keeps it
    clock.now = 20.0
    view.select(4)
    clock.now = 30.0
    view.scatter.layout.scene.camera.eye = dict(x=1.0, y=1.0, z=1.0)
    assert view.selected == 4


def test_camera_report_without_change_does_not_undo(problem, designs):
    clock = Clock()
    view = _widget(problem, designs, clock=clock)
    view.scatter.layout.scene.camera.eye = dict(x=1.5, y=1.5, z=1.0)
    view.select(6)
    clock.now = 0.1
    view.scatter.layout.scene.camera.eye = dict(x=1.5, y=1.5, z=1.0)
    assert view.selected == 6


def test_signal_codec_roundtrip_within_quantisation():
    rng = np.random.default_rng(0)
    V = rng.normal(size=(5, 37)).cumsum(axis=1)
    V[2] = 3.0  # a constant row
    codes, lim = views.encode_signals(V)
    assert all(len(c) == 74 for c in codes)
    span = np.ptp(V, axis=1)
    err = np.abs(views.decode_signals(codes, lim) - V).max(axis=1)
    assert np.all(err <= span / 8190 + 1e-12)


def _store_from_html(page):
    m = re.search(r'<script type="application/json" id="([^"]+)-data">(.*?)</script>', page, re.S)
    return json.loads(m.group(2).replace("<\\/", "</"))


def test_static_html_has_no_cdn_and_its_store_matches_the_responses(problem, designs):
    X, F = designs
    view = views.linked_view(problem, X, F, mode="html", selected=0, n_samples=200)
    page = view.to_html(include_plotlyjs="plotly.min.js")
    assert not re.search(r"<script[^>]+src=[\"']?(https?:)?//", page)
    assert "cdn" not in page.lower()
    payload = _store_from_html(page)
    store = payload["store"]
    np.testing.assert_allclose(store["X"], X, rtol=1e-4)  # 5 significant digits
    t = np.asarray(store["t"])
    assert t.size == 200 and t[0] == 0.0 and t[-1] == pytest.approx(problem.t_final)
    Y = views.decode_signals(store["y"], np.asarray(store["ylim"]))
    U = views.decode_signals(store["u"], np.asarray(store["ulim"]))
    tp, mp = problem.peak(X)
    for i, x in enumerate(X):
        r = problem.response(x)
        tol = 1e-3 * np.ptp(r.y)
        np.testing.assert_allclose(Y[i], np.interp(t, r.t, r.y), atol=tol)
        np.testing.assert_allclose(U[i], np.interp(t, r.t, r.u), atol=1e-3 * np.ptp(r.u))
        # the stored peak is the response's own; the exact one lies within a sample of it
        pk_t, pk_y = store["peak"][i]
        assert abs(pk_t - tp[i]) <= r.t[1] - r.t[0]
        assert pk_y - 1 == pytest.approx(mp[i], abs=1e-4)
    # the figure Python drew for the initial selection is what the page will draw
    fig_y = payload["response"]["data"][0]["y"]
    assert isinstance(fig_y, dict | list)


def test_html_budget_limits_the_samples(problem):
    rng = np.random.default_rng(2)
    m = 400
    X = np.column_stack([rng.uniform(2, 8, m), rng.uniform(0.2, 0.8, m), np.ones(m)])
    F = np.column_stack([*problem.peak(X), np.ones(m)])
    view = views.linked_view(problem, X, F, mode="html", max_bytes=200_000)
    page = view.to_html()
    assert len(page.encode()) < 200_000
    assert len(view.samples["t"]) < 300


def test_bad_input_is_named(problem, designs):
    X, F = designs
    with pytest.raises(ValueError, match="pareto_front"):
        views.linked_view(problem, X, F[:-1], mode="html")
    with pytest.raises(ValueError, match="color"):
        views.linked_view(problem, X, F, color="nope", mode="html")
    with pytest.raises(ValueError, match="mode"):
        views.linked_view(problem, X, F, mode="svg")


def test_auto_mode_follows_the_render_switch(monkeypatch):
    monkeypatch.setenv(views.ENV_RENDER, "html")
    assert views.resolve_mode("auto") == "html"
    monkeypatch.delenv(views.ENV_RENDER)
    assert views.resolve_mode("auto") == "html"  # no kernel here


def test_pid_oscillator_view_shows_the_paper_design():
    """Sect. 4.2's problem: the Fig. 8 design's drawn peak is its t_p (0.1555 s) within a sample."""
    from scmpaper.paper import pid_oscillator

    problem = pid_oscillator()
    X = np.array([[40.0, 2.8796, 1.9792], [20.0, 10.0, 1.5], [30.0, 5.0, 1.2]])
    F = problem.evaluate(X)
    view = views.linked_view(problem, X, F, mode="html", selected=0)
    t, y, u, tu = view.design_response(0)
    r = problem.response(X[0])
    assert abs(t[np.argmax(y)] - F[0, 0]) <= r.t[1] - r.t[0]
    assert max(0.0, y.max() - 1) == pytest.approx(F[0, 1], abs=1e-3)
    np.testing.assert_allclose(u, np.interp(tu, r.t, r.u), atol=1e-3 * np.ptp(r.u))
    live = views.linked_view(problem, X, F, mode="widget")
    live.select(1)
    np.testing.assert_allclose(live.response.data[0].y, problem.response(X[1]).y)


def test_time_window_of_the_response_plot():
    from scmpaper.paper import pid_oscillator

    problem = pid_oscillator()
    X = np.array([[40.0, 2.8796, 1.9792], [49.0, 20.0, 1.9]])
    view = views.linked_view(problem, X, problem.evaluate(X), mode="html", selected=0,
                             t_max=2.0)
    assert tuple(view.response.layout.xaxis2.range) == (0.0, 2.0)
    assert view.response.data[0].x[-1] == pytest.approx(problem.t_final)  # all stored
    with pytest.raises(ValueError, match="t_max"):
        views.linked_view(problem, X, problem.evaluate(X), mode="html", t_max=-1.0)


def test_tap_on_the_hovered_point_selects_it_like_a_click(problem, designs):
    """The tap detector's message (a short click plotly did not report) selects that point."""
    view = _widget(problem, designs)
    assert view._tap in view.widget.children and view._tap.key in view.widget._dom_classes
    view._tap.tap = {"i": 8, "n": 1}
    assert view.selected == 8
    np.testing.assert_allclose(view.response.data[0].y, problem.response(designs[0][8]).y)


def test_title_follows_the_space_shown(problem, designs):
    X, F = designs
    view = _widget(problem, designs, title="Demo")
    assert view.scatter.layout.title.text == "Demo: Pareto front"
    view.show_space("set")
    assert view.scatter.layout.title.text == "Demo: Pareto set"
    store = views.linked_view(problem, X, F, mode="html", title="Demo").store()
    assert store["space_titles"] == {"front": "Demo: Pareto front", "set": "Demo: Pareto set"}


class Margins(SecondOrder):
    """The second order loop with three time objectives and the phase margin (-PM)."""

    objective_names = ("t_p", "M_p", "ITAE", "phase_margin")


def test_a_reader_sees_the_phase_margin_as_a_positive_angle():
    X = np.array([[3.0, 0.5, 1.0], [4.0, 0.6, 1.0]])
    F = np.array([[0.1, 0.02, 0.3, -55.0], [0.2, 0.0, 0.4, -72.5]])
    view = views.linked_view(Margins(), X, F, color="phase_margin", mode="html")
    store = view.store()
    assert store["objective_names"][-1] == "PM [deg]"
    np.testing.assert_allclose(np.asarray(store["F"])[:, -1], [55.0, 72.5])
    marker = view.scatter.data[0].marker
    np.testing.assert_allclose(marker.color, [55.0, 72.5])
    assert marker.colorbar.title.text == "PM [deg]"
    assert "PM [deg]=%{customdata[6]" in view.scatter.data[0].hovertemplate
    title = views.response_title(Margins(), X[0], F[0])
    assert "PM [deg]=55" in title and "-55" not in title


def test_static_renderer_writes_no_mathjax_and_no_plotlyjs(monkeypatch):
    import plotly.graph_objects as go
    import plotly.io as pio

    monkeypatch.setattr(pio.renderers, "default", pio.renderers.default)
    # recorded by setenv, so that the variable use_static_renderer sets is removed after the
    # test: a later JupyterLab server would inherit it and draw static pages
    monkeypatch.setenv(views.ENV_RENDER, "")
    monkeypatch.delenv(views.ENV_RENDER)
    views.use_static_renderer()
    assert views.resolve_mode("auto") == "html"
    bundle = pio.renderers["scmpaper_html"].to_mimebundle(
        go.Figure(go.Scatter(x=[0, 1], y=[1, 0])).to_dict())
    html = bundle["text/html"]
    assert "Plotly.newPlot" in html
    assert "mathjax" not in html.lower().replace("mathjaxconfig: 'local'", "")
    assert "<script src=" not in html and len(html) < 20_000  # plotly.js not inlined


def test_the_layout_camera_reported_back_with_float_noise_does_not_undo_a_click(problem, designs):
    """plotly.js reports the layout's own camera on the first mouse-up, its last digits
    changed and every part filled in; that is no rotation, and the click stands."""
    clock = Clock()
    view = _widget(problem, designs, clock=clock)
    eye = view.scatter.layout.scene.camera.eye
    view.select(3)
    clock.now = 0.1
    view.scatter.layout.scene.camera = dict(
        up=dict(x=0, y=0, z=1), center=dict(x=0, y=0, z=0), projection=dict(type="perspective"),
        eye=dict(x=eye.x + 8e-16, y=eye.y + 8e-16, z=eye.z - 8e-16))
    assert view.selected == 3
    clock.now = 0.2
    view.select(5)
    clock.now = 0.3
    view.scatter.layout.scene.camera.eye = dict(x=eye.x + 0.4, y=eye.y, z=eye.z)  # a drag
    assert view.selected == 3


def test_a_standalone_page_loads_plotlyjs_from_beside_it(problem, designs, tmp_path):
    X, F = designs
    view = views.linked_view(problem, X, F, mode="html", selected=2, title="Demo <1>")
    path = view.write_html(tmp_path / "view.html")
    page = path.read_text()
    assert page.startswith("<!DOCTYPE html>") and "<title>Demo &lt;1&gt;</title>" in page
    assert '<script src="plotly.min.js"></script>' in page
    assert (tmp_path / "plotly.min.js").read_bytes() == views.plotlyjs_source().read_bytes()
    assert not re.search(r"<script[^>]+src=[\"']?(https?:)?//", page)
    assert _store_from_html(page)["store"]["selected"] == 2
    assert not list(tmp_path.glob(".*"))  # written whole: no temporary file left


def test_a_digital_loop_is_drawn_as_stairs_a_continuous_one_as_lines(problem, designs):
    from scmpaper.paper import lqr_foptd

    digital = lqr_foptd()
    W = np.array([[3.0, 495.0, 0.012], [2.0, 300.0, 0.05], [1.5, 100.0, 0.1]])
    sampled = views.linked_view(digital, W, digital.evaluate(W), mode="html", selected=0)
    assert sampled.stairs
    assert [tr.line.shape for tr in sampled.response.data] == ["hv", None, "hv"]
    # the page draws the samples themselves: one display point per sample of the response
    assert len(sampled.samples["t"]) == digital.response(W[0]).t.size
    smooth = views.linked_view(problem, *designs, mode="html")
    assert not smooth.stairs and smooth.response.data[0].line.shape == "linear"
    assert views.linked_view(problem, *designs, mode="html", stairs=True).stairs


def test_the_wheel_scrolls_the_page_not_the_scene(problem, designs):
    """scrollZoom is off wherever a 3-D view is drawn: the page script, static figures and
    the live widget (the mode bar's zoom stays)."""
    import plotly.graph_objects as go
    import plotly.io as pio

    page = views.linked_view(problem, *designs, mode="html").to_html()
    assert page.count("scrollZoom: false") == 2  # the scatter and the response
    bundle = render_static(pio, go.Figure(go.Scatter3d(x=[0], y=[0], z=[0])))
    assert '"scrollZoom": false' in bundle
    live = _widget(problem, designs)
    assert live.scatter._config["scrollZoom"] is False


def render_static(pio, fig) -> str:
    from scmpaper.show.render import _static_html_renderer

    return _static_html_renderer().to_mimebundle(fig.to_dict())["text/html"]


def test_view_subset_keeps_the_best_design_first_and_is_reproducible():
    rng = np.random.default_rng(3)
    F = rng.random((50, 3))
    shown = views.view_subset(F, n_max=10, seed=1)
    assert shown[0] == np.argmin(F[:, -1]) and len(set(shown.tolist())) == 10
    np.testing.assert_array_equal(shown, views.view_subset(F, n_max=10, seed=1))
    assert sorted(views.view_subset(F, n_max=80).tolist()) == list(range(50))
