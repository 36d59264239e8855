"""A real browser clicks a Pareto point on the rendered page and sees that design's response.

Headless Chromium (Debian's package, /usr/bin/chromium) opens the rendered page from
disk; every request that is not file:, data: or blob: is recorded and blocked, and the
test fails if there is any. The click is a real mouse click: the page's own plotly
scene projects a point to the screen, the mouse hovers there until plotly reports that
very point under the pointer, then presses and releases. The response figure's data is
then read back from the page and its peak compared with the design's t_p and M_p.

The page under test is chosen by the ``page_under_test`` fixture alone.
"""

from __future__ import annotations

import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--enable-unsafe-swiftshader"]  # software WebGL for the 3-D scene

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(),
                       reason="needs Debian's chromium at /usr/bin/chromium "
                              "(apt-get install chromium)"),
]


@dataclass
class PageUnderTest:
    html: Path
    evaluate: object  # X (n, q) -> (n, k) objectives [t_p, M_p, ...]
    t_tol: float  # how far the drawn peak time may be from t_p (the response's sampling)
    m_tol: float


@pytest.fixture(scope="module")
def page_under_test(tmp_path_factory) -> PageUnderTest:
    """The rendered page of Sect. 4.2 (notebooks/03_pid_oscillator.py), from disk.

    Its responses are sampled every 0.01 s (2001 points over T_ss = 20 s), so the drawn
    peak time may be one sample from t_p; M_p comes from the stored peak sample.
    """
    from scmpaper.app.book import render_site
    from scmpaper.problems import pid_oscillator

    out = tmp_path_factory.mktemp("site")
    pages = render_site(ROOT / "notebooks", out, only="03_pid_oscillator",
                        progress=lambda s: None)
    assert not pages[0].error, pages[0].error
    return PageUnderTest(pages[0].html, pid_oscillator().evaluate, t_tol=0.011, m_tol=2e-3)


# Screen position (CSS px) of every point of the first linked view's scatter, projected
# with the scene's own camera, and each point's distance to its nearest neighbour on screen.
_PROJECT = """
() => {
  const root = document.querySelector('.scmpaper-linked-view');
  const gd = document.getElementById(root.id + '-scatter');
  const scene = gd._fullLayout.scene._scene, tr = gd._fullData[0], ds = scene.dataScale;
  const c = scene.glplot.cameraParams, rect = scene.glplot.canvas.getBoundingClientRect();
  const mul = (m, v) => [0, 1, 2, 3].map(r => m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2]
                                              + m[12 + r] * v[3]);
  const pts = [];
  for (let i = 0; i < tr.x.length; i++) {
    const p = mul(c.projection, mul(c.view, mul(c.model,
                  [tr.x[i] * ds[0], tr.y[i] * ds[1], tr.z[i] * ds[2], 1])));
    pts.push([rect.left + (0.5 + 0.5 * p[0] / p[3]) * rect.width,
              rect.top + (0.5 - 0.5 * p[1] / p[3]) * rect.height]);
  }
  const gap = pts.map((a, i) => Math.min(...pts.map((b, j) =>
                  i === j ? Infinity : Math.hypot(a[0] - b[0], a[1] - b[1]))));
  window.__hovered = null;
  gd.on('plotly_hover', ev => { window.__hovered = ev.points[0].pointNumber; });
  return {id: root.id, pts: pts, gap: gap};
}
"""


def test_click_a_point_shows_its_response_offline(page_under_test, tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    page_file = page_under_test.html
    outside: list[str] = []

    def route(r):
        url = r.request.url
        if url.startswith(("file:", "data:", "blob:")):
            r.continue_()
        else:
            outside.append(url)
            r.abort()

    t0 = time.perf_counter()
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.route("**/*", route)
            page.on("request", lambda req: None if req.url.startswith(
                ("file:", "data:", "blob:")) else outside.append(req.url))
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(page_file.as_uri())
            page.wait_for_selector(".scmpaper-linked-view[data-ready='1']", timeout=20_000)
            view = page.locator(".scmpaper-linked-view").first
            view.scroll_into_view_if_needed()
            page.wait_for_timeout(500)
            geo = page.evaluate(_PROJECT)
            pts, gap = np.array(geo["pts"]), np.array(geo["gap"])
            # the most isolated points first: nothing else can be under the pointer
            candidates = [int(i) for i in np.argsort(-gap)[:12]]
            chosen = None
            for i in candidates:
                x, y = pts[i]
                page.mouse.move(x - 30, y - 30)
                page.mouse.move(x, y, steps=4)
                try:
                    page.wait_for_function(f"window.__hovered === {i}", timeout=1500)
                except sync_api.TimeoutError:
                    continue
                page.mouse.down()
                page.wait_for_timeout(80)
                page.mouse.up()
                page.wait_for_function(
                    f"document.getElementById('{geo['id']}').dataset.selected === '{i}'",
                    timeout=3000)
                chosen = i
                break
            assert chosen is not None, "no point could be hovered with the real mouse"
            resp = page.evaluate(
                f"""() => {{ const gd = document.getElementById('{geo["id"]}-response');
                    return {{x: Array.from(gd.data[0].x), y: Array.from(gd.data[0].y),
                             u: Array.from(gd.data[2].y), X: gd.parentNode.scmpaper.store.X,
                             title: gd.layout.title.text}}; }}""")
            page.mouse.move(5, 5)
            shot = tmp_path / "linked-view.png"
            view.screenshot(path=str(shot))
            if os.environ.get("SCMPAPER_SCREENSHOT"):  # refresh the README's picture
                shutil.copy(shot, os.environ["SCMPAPER_SCREENSHOT"])
        finally:
            browser.close()
    elapsed = time.perf_counter() - t0

    assert not outside, f"requests left the machine: {outside}"
    assert not errors, errors
    x = np.asarray(resp["X"][chosen])
    tp, mp = page_under_test.evaluate(x[None, :])[0][:2]
    t, y = np.asarray(resp["x"]), np.asarray(resp["y"])
    j = int(np.argmax(y))
    assert abs(t[j] - tp) <= page_under_test.t_tol, (t[j], tp)
    assert max(0.0, y[j] - 1.0) == pytest.approx(mp, abs=page_under_test.m_tol)
    assert len(resp["u"]) > 10 and np.all(np.isfinite(resp["u"]))
    assert f"{x[0]:.4g}" in resp["title"]
    assert shot.stat().st_size > 10_000
    print(f"browser part: {elapsed:.1f} s, clicked point {chosen}")
