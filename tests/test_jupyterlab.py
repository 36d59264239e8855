"""A reader opens the Sect. 4.1 notebook in a live JupyterLab, runs it and clicks the view.

The test starts JupyterLab itself, on 127.0.0.1 with a random token, in a temporary folder
holding a copy of ``notebooks/02_lqr_foptd.py`` (the session may save the notebook back to
its percent script, and the repository's copy must not change). Headless Chromium then does
what the README tells a reader to do: in the file browser, right-click the percent script,
*Open With -> Jupytext Notebook* (saved before any edit, the script must not change),
*Run -> Run All Cells*. Once every cell has run without an
error, the mouse hovers a point of the linked view's 3-D scatter and clicks it, one plain
click; the response figure must change to that design: its title names the design's
objectives, and its plotted peak is the clicked point's t_p and M_p. The click goes through
the live kernel (``FigureWidget`` and the view's tap detector), not through a page script.

Everything is bounded in time; the server, its kernels with it, is stopped by the test.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from tests.headless import MARKS, launch

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "notebooks" / "02_lqr_foptd.py"
START_TIMEOUT = 90  # s for the server to answer
RUN_TIMEOUT = 240  # s for all cells of the notebook

pytestmark = MARKS

# JupyterLab user settings for the session: every cell attached to the page (not only those
# in view), no news or update checks (they would reach the internet)
SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {
        "fetchNews": "false", "checkForUpdates": False},
}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _api(url: str, method: str = "GET", timeout: float = 5.0):
    req = urllib.request.Request(url, method=method)
    with urllib.request.urlopen(req, timeout=timeout) as r:  # noqa: S310 - 127.0.0.1 only
        body = r.read()
    return json.loads(body) if body else None


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on 127.0.0.1 over a folder with a copy of the Sect. 4.1 script."""
    root = tmp_path_factory.mktemp("lab")
    (root / "notebooks").mkdir()
    shutil.copy(SCRIPT, root / "notebooks" / SCRIPT.name)
    settings = tmp_path_factory.mktemp("lab-settings")
    for rel, value in SETTINGS.items():
        (settings / rel).parent.mkdir(parents=True, exist_ok=True)
        (settings / rel).write_text(json.dumps(value))
    port, token = _free_port(), secrets.token_hex(16)
    env = dict(os.environ, JUPYTERLAB_SETTINGS_DIR=str(settings),
               JUPYTERLAB_WORKSPACES_DIR=str(tmp_path_factory.mktemp("lab-workspaces")))
    log = (root / "server.log").open("w")
    cmd = [str(Path(sys.executable).parent / "jupyter-lab"), "--no-browser",
           "--ip=127.0.0.1", f"--port={port}", "--port-retries=0",
           f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
           "--LabApp.news_url=None", "--LabApp.extension_manager=readonly",
           "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
           "--LabApp.expose_app_in_browser=True"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")  # CI runs as root
    server = subprocess.Popen(cmd, cwd=root, env=env, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            if server.poll() is not None:
                pytest.fail(f"JupyterLab exited: {(root / 'server.log').read_text()[-2000:]}")
            try:
                _api(f"{base}/api/status?token={token}")
                break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail("JupyterLab did not answer within "
                                f"{START_TIMEOUT} s: {(root / 'server.log').read_text()[-2000:]}")
                time.sleep(0.5)
        yield base, token, root
    finally:
        try:  # kernels first (they run in their own sessions), then the server itself
            for k in _api(f"{base}/api/kernels?token={token}") or []:
                _api(f"{base}/api/kernels/{k['id']}?token={token}", "DELETE", timeout=20)
            _api(f"{base}/api/shutdown?token={token}", "POST")
        except OSError:
            pass
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGTERM)
            try:
                server.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(server.pid, signal.SIGKILL)
                server.wait(timeout=10)
        log.close()


_NOTEBOOK_STATE = """() => {
  const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
  if (!w || !w.content || !w.sessionContext || !w.sessionContext.session) return null;
  const kernel = w.sessionContext.session.kernel;
  const cells = w.content.widgets.filter(c => c.model.type === 'code');
  const errors = [];
  cells.forEach((c, i) => { for (let k = 0; k < c.model.outputs.length; k++) {
    const o = c.model.outputs.get(k).toJSON();
    if (o.output_type === 'error') errors.push(`cell ${i}: ${o.ename}: ${o.evalue}`);
  } });
  return {status: kernel ? kernel.status : 'none', n: cells.length,
          done: cells.filter(c => c.model.executionCount !== null).length, errors: errors,
          dirty: w.context.model.dirty};
}"""

# Screen positions of the points of the live view's scatter (its own camera), their nearest
# neighbour distances, and a hover probe, as in test_browser.py.
_PROJECT = """() => {
  const box = document.querySelector("[class*='scmpaper-lv-']");
  const gd = box.querySelectorAll('.js-plotly-plot')[0];
  box.scrollIntoView({block: 'center'});
  const scene = gd._fullLayout.scene._scene, tr = gd._fullData[0], ds = scene.dataScale;
  const c = scene.glplot.cameraParams, rect = scene.glplot.canvas.getBoundingClientRect();
  const mul = (m, v) => [0, 1, 2, 3].map(r => m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2]
                                              + m[12 + r] * v[3]);
  const pts = [], xyz = [];
  for (let i = 0; i < tr.x.length; i++) {
    const p = mul(c.projection, mul(c.view, mul(c.model,
                  [tr.x[i] * ds[0], tr.y[i] * ds[1], tr.z[i] * ds[2], 1])));
    pts.push([rect.left + (0.5 + 0.5 * p[0] / p[3]) * rect.width,
              rect.top + (0.5 - 0.5 * p[1] / p[3]) * rect.height]);
    xyz.push([tr.x[i], tr.y[i], tr.z[i]]);
  }
  const gap = pts.map((a, i) => Math.min(...pts.map((b, j) =>
                  i === j ? Infinity : Math.hypot(a[0] - b[0], a[1] - b[1]))));
  window.__hovered = null;
  gd.on('plotly_hover', ev => { window.__hovered = ev.points[0].pointNumber; });
  gd.on('plotly_unhover', () => { window.__hovered = null; });
  return {pts: pts, xyz: xyz, gap: gap, box: [rect.left, rect.top, rect.right, rect.bottom]};
}"""

# The response figure's title and curve; an empty title while plotly is still drawing it
# (a figure element can exist before its layout and data do, on a busy machine)
_RESPONSE = """() => {
  const box = document.querySelector("[class*='scmpaper-lv-']");
  const gd = box && box.querySelectorAll('.js-plotly-plot')[1];
  const title = gd && gd.layout && gd.layout.title;
  const trace = gd && gd.data && gd.data[0];
  return {title: (title && title.text) || '', x: Array.from((trace && trace.x) || []),
          y: Array.from((trace && trace.y) || [])};
}"""


def test_open_run_and_click_the_linked_view_in_jupyterlab(lab):
    sync_api = pytest.importorskip("playwright.sync_api")
    base, token, root = lab
    outside: list[str] = []

    def route(r):
        if r.request.url.startswith((base, base.replace("http", "ws"), "data:", "blob:")):
            r.continue_()
        else:  # the machine has no internet: JupyterLab must not need it
            outside.append(r.request.url)
            r.abort()

    with sync_api.sync_playwright() as p:
        browser = launch(p)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.route("**/*", route)
            page.goto(f"{base}/lab/tree/notebooks?token={token}")
            item = page.locator(".jp-DirListing-item", has_text=SCRIPT.name)
            item.wait_for(timeout=60_000)
            item.click(button="right")
            page.locator(".lm-Menu-item", has_text="Open With").hover()
            page.locator(".lm-Menu-item", has_text="Jupytext Notebook").click()
            page.wait_for_function(f"() => {{ const s = ({_NOTEBOOK_STATE})(); "
                                   "return s && s.status === 'idle'; }", timeout=60_000)
            # stored as jupytext writes it, with the kernel Lab starts: saving the notebook
            # before any edit writes the same script back (Lab does mark the notebook dirty
            # on opening, because it adds the kernel's language_info, which jupytext does
            # not keep in the script)
            copy = root / "notebooks" / SCRIPT.name
            page.evaluate("() => window.jupyterapp.commands.execute('docmanager:save')")
            page.wait_for_function(f"() => !({_NOTEBOOK_STATE})().dirty", timeout=30_000)
            assert copy.read_text() == SCRIPT.read_text(), "saving before any edit changed it"
            page.locator(".lm-MenuBar-itemLabel", has_text="Run").click()
            page.locator(".lm-Menu-item[data-command='runmenu:run-all']").click()
            page.wait_for_function(f"() => {{ const s = ({_NOTEBOOK_STATE})(); "
                                   "return s && s.n > 0 && s.done === s.n && "
                                   "s.status === 'idle'; }", timeout=RUN_TIMEOUT * 1000)
            state = page.evaluate(_NOTEBOOK_STATE)
            assert not state["errors"], state["errors"]
            page.wait_for_selector("[class*='scmpaper-lv-'] .js-plotly-plot", timeout=30_000)
            page.wait_for_selector("[class*='scmpaper-lv-'] [data-ready='1']", state="attached",
                                   timeout=30_000)
            # the notebook shows its design 0 first: wait until the figure has it
            page.wait_for_function(f"() => ({_RESPONSE})().title.includes('<br>')",
                                   timeout=30_000)
            page.wait_for_timeout(1000)
            geo = page.evaluate(_PROJECT)
            before = page.evaluate(_RESPONSE)
            pts, gap = np.array(geo["pts"]), np.array(geo["gap"])
            left, top, right, bottom = geo["box"]
            inside = ((pts[:, 0] > left + 10) & (pts[:, 0] < right - 60)
                      & (pts[:, 1] > top + 40) & (pts[:, 1] < bottom - 10))
            chosen, after = None, None
            for i in [int(i) for i in np.argsort(-gap) if inside[i]][:8]:
                x, y = pts[i]
                page.mouse.move(x - 30, y - 30)
                page.mouse.move(x, y, steps=4)
                try:
                    page.wait_for_function(f"window.__hovered === {i}", timeout=1500)
                except sync_api.TimeoutError:
                    continue
                page.mouse.click(x, y)  # one plain click
                try:  # the kernel computes the response and sends the new figure back
                    page.wait_for_function(
                        f"() => {{ const t = ({_RESPONSE})().title; return t.includes('<br>') "
                        f"&& t !== {json.dumps(before['title'])}; }}",
                        timeout=8_000)
                except sync_api.TimeoutError:
                    continue  # the design shown already, or a point behind another
                # a plain click is no rotation: nothing may undo it a moment later
                page.wait_for_timeout(2000)
                chosen, after = i, page.evaluate(_RESPONSE)
                break
            assert chosen is not None, "no click on a point changed the response figure"
            page.mouse.move(5, 5)
            art = ROOT / "build" / "artefacts"
            art.mkdir(parents=True, exist_ok=True)
            page.locator("[class*='scmpaper-lv-']").first.screenshot(
                path=str(art / "jupyterlab-linked-view.png"))
        finally:
            browser.close()
    tp, mp, iae = geo["xyz"][chosen]  # the clicked point: [t_p, M_p, e_IAE] of its design
    title = after["title"]
    assert title != before["title"] and "<br>" in title
    shown = dict(re.findall(r"(\w+)=([-0-9.e+]+)", title))
    assert float(shown["t_p"]) == pytest.approx(tp, rel=1e-3)
    assert float(shown["e_IAE"]) == pytest.approx(iae, rel=1e-3)
    t, y = np.asarray(after["x"]), np.asarray(after["y"])
    j = int(np.argmax(y))
    assert abs(t[j] - tp) <= 1e-6  # a digital loop: the peak is a sample, t_p exactly
    assert max(0.0, y[j] - 1.0) == pytest.approx(mp, abs=1e-6)
    assert not outside, f"JupyterLab asked the internet for: {outside}"
