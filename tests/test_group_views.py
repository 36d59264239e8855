"""Linked views whose click draws a group of responses (rules on a front, family members)."""

from types import SimpleNamespace

import control
import numpy as np
import pytest
from headless import MARKS, launch

import scmpaper as scm
from scmpaper.control import tuning as tu
from scmpaper.control.continuous import step_response
from scmpaper.control.plants import oscillator
from scmpaper.evaluation.placement import place
from scmpaper.paper.printed import SECT42
from scmpaper.problems import family_problem
from scmpaper.show.group_views import family_view, rules_view


def _exact(problem, x, t):
    """The closed-form output of design x at the times t (the view interpolates the 2001
    samples of the problem's response: off by a few 1e-3 in the fastest rises)."""
    loop = problem.closed_loop(np.atleast_2d(x))
    return step_response(loop.A, loop.B, loop.C, loop.D, t)[0]


@pytest.fixture(scope="module")
def fo():
    plant = control.tf([1.0], [1.0, 1.0])
    p = scm.pid_problem(plant, [[0.05, 3.5], [0.05, 3.0]], (12, 12), controller="pi",
                        delay=0.5, objectives=("e_IAE", "M_p", "M_s"), t_final=15.0)
    res = scm.solve(p, progress=False)
    tunings, _ = tu.apply_rules(plant, "pi", delay=0.5)
    return p, res, place(p, tunings, res)


@pytest.fixture(scope="module")
def robust():
    p = family_problem([oscillator(), oscillator(4.5, 0.005), oscillator(5.5, 0.02)],
                       SECT42["bounds"], (6, 6, 4))
    res = scm.solve(p, progress=False)
    return p, res


def test_rules_view_draws_each_rule_beside_its_best_front_design(fo):
    p, res, pl = fo
    v = rules_view(p, pl, mode="html")
    assert len(v.groups) == len(pl.labels)
    for g, (title, curves) in enumerate(v.groups):
        assert np.allclose(curves[0].y, _exact(p, pl.X[g], v.t), atol=5e-3)
        b = pl.best(g)
        assert (b is None) == (len(curves) == 1)
        if b is not None:
            assert np.allclose(curves[1].y, _exact(p, res.pareto_set[b], v.t), atol=5e-3)
            assert "dominated" in title
    # the page draws what Python holds, up to the 12-bit quantisation of each curve (and
    # the limits written with 6 digits)
    y, u = v.decoded(0)
    span = np.ptp(y, axis=1, keepdims=True)
    assert np.all(np.abs(y - np.array([c.y for c in v.groups[0][1]])) <= span / 8190 + 1e-5)


def test_selecting_a_group_updates_the_traces(fo):
    p, _, pl = fo
    v = rules_view(p, pl, mode="html")
    v.select(2)
    y_traces = [v.figure.data[i] for i in v._y_traces]
    curves = v.groups[2][1]
    for tr, c in zip(y_traces, curves, strict=False):
        assert tr.visible and tr.name == c.label and np.allclose(tr.y, c.y)
    assert all(not tr.visible for tr in y_traces[len(curves):])
    assert v.figure.layout.title.text == v.groups[2][0]
    with pytest.raises(ValueError, match="group must be in"):
        v.select(len(v.groups))
    html = v.to_html(include_plotlyjs=False)
    assert v.element_id() in html and "scmpaper" in html and "__PAYLOAD__" not in html


def test_widget_click_on_a_marker_draws_its_group(fo):
    p, _, pl = fo
    v = rules_view(p, pl, mode="widget")
    v._on_click(0, SimpleNamespace(point_inds=[3]))
    assert v.selected == int(v.marks[0].groups[3])
    with pytest.raises(ValueError, match="needs mode='html'"):
        v.to_html()


def test_family_view_shows_every_member(robust):
    p, res = robust
    X, F = res.pareto_set, res.pareto_front
    v = family_view(p, X, F, n_max=20, mode="html", selected=0)
    assert len(v.groups) == min(20, X.shape[0]) == v.shown.size
    for g, i in enumerate(v.shown[:3]):
        curves = v.groups[g][1]
        assert len(curves) == p.n_members
        for j, c in enumerate(curves):
            assert np.allclose(c.y, _exact(p.members[j], X[i], v.t), atol=5e-3)
    assert v.selected == 0


def _in_a_browser(test):
    for mark in MARKS:  # browser, slow, and skipped without chromium
        test = mark(test)
    return test


@_in_a_browser
@pytest.mark.parametrize("kind", ["rules", "family"])
def test_a_click_in_the_page_draws_the_group(tmp_path, fo, robust, kind):
    from playwright.sync_api import sync_playwright

    from scmpaper.show.views import copy_plotlyjs

    if kind == "rules":
        p, _, pl = fo
        v = rules_view(p, pl, mode="html")
    else:
        p, res = robust
        v = family_view(p, res.pareto_set, res.pareto_front, n_max=20, mode="html")
    copy_plotlyjs(tmp_path / "plotly.min.js")
    page_file = tmp_path / "view.html"
    page_file.write_text("<html><head><script src='plotly.min.js'></script></head><body>"
                         + v.to_html(include_plotlyjs=False) + "</body></html>")
    with sync_playwright() as pw:
        browser = launch(pw)
        page = browser.new_page()
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(page_file.as_uri())
        page.wait_for_selector("[data-ready='1']", timeout=30_000)
        # plotly's own click event on the second point of the first marked trace
        page.evaluate("() => { const gd = document.querySelector('.plotly-graph-div');"
                      " gd.emit('plotly_click', {points: [{curveNumber: 1,"
                      " pointNumber: 1}]}); }")
        page.wait_for_function("() => document.querySelector('.plotly-graph-div')"
                               ".dataset.group === String(" + str(int(v.marks[0].groups[1]))
                               + ")", timeout=10_000)
        drawn = page.evaluate("() => { const gd = document.querySelector('.plotly-graph-div');"
                              " const S = gd.scmpaper.payload; return S.y_traces.map("
                              "i => gd.data[i].visible ? gd.data[i].y : null); }")
        browser.close()
    assert not errors
    g = int(v.marks[0].groups[1])
    y, _ = v.decoded(g)
    for k, row in enumerate(y):
        assert np.allclose(drawn[k], row, atol=1e-9)
    assert all(d is None for d in drawn[len(y):])
