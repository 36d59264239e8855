"""A real browser reads the built book from disk: every page offline, typeset, reachable; clicks.

Headless Chromium (Debian's package, /usr/bin/chromium) opens the book from ``file:``.
Every request that is not file:, data: or blob: is recorded and blocked, and fails the
test; so does any console error. On every page the maths must be typeset by the site's
own MathJax (each ``.math`` element holds a MathJax rendering, no MathJax error, no
``$``-delimited TeX left in the text), and every page must be reachable from the landing
page through the sidebar.

Over every page, what a reader sees must fit: no output block and no table is wider than
the content column, no code cell needs a scroll bar, no table is preformatted text, and no
text of a matplotlib figure is smaller than 9 px as the page shows it (the book's kernels
record each figure's smallest text size in its PNG, :mod:`scmpaper.show.figure_text`); the
pages of ``NOT_YET`` wait for their rewrite, named there. The API reference has an entry
for every public name and is linked from the landing page; the search page works from
disk; a wheel turned over a 3-D view scrolls the page.

On the Sect. 4.1 and 4.2 pages the linked view is clicked the way a reader clicks: the
mouse hovers a point (the page's own plotly scene projects it to the screen, and plotly
reports that very point under the pointer), then one plain ``mouse.click``, with no hold.
The response figure must then show that design: its plotted peak is the design's t_p and
M_p, computed independently by the problem's ``evaluate``. A drag that starts on a point
rotates the scene and leaves the selection alone. Screenshots of the views are saved to
``build/artefacts/`` (``SCMPAPER_SCREENSHOT=docs/linked-view.png`` refreshes the README's
picture from the Sect. 4.2 one).

The book is built once for the module (``scmpaper.app.book.build_book``; its execution
cache lives in ``build/test-book/``, so a second local run executes only what changed).
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.headless import MARKS, launch

ROOT = Path(__file__).resolve().parents[1]
ARTEFACTS = ROOT / "build" / "artefacts"
LOCAL = ("file:", "data:", "blob:", "about:")

pytestmark = MARKS


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The whole book, built from the repository's book/ into a temporary site folder."""
    from scmpaper.app.book import BOOK, build_book

    out = tmp_path_factory.mktemp("site")
    report = build_book(BOOK, out, ROOT / "build" / "test-book", progress=print)
    assert not report.failed, report.failed
    assert not report.warnings, report.warnings  # broken links, bad markup, ...
    return out


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()


class Watched:
    """A page whose off-machine requests are blocked and recorded, with its console errors."""

    def __init__(self, browser, width: int = 1280, height: int = 900):
        self.outside: list[str] = []
        self.errors: list[str] = []
        self.page = browser.new_page(viewport={"width": width, "height": height})
        self.page.route("**/*", self._route)
        self.page.on("request", lambda r: None if r.url.startswith(LOCAL)
                     else self.outside.append(r.url))
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error"
                     else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))

    def _route(self, route):
        if route.request.url.startswith(LOCAL):
            route.continue_()
        else:
            self.outside.append(route.request.url)
            route.abort()

    def open(self, path: Path) -> None:
        self.page.goto(path.as_uri())
        self.page.wait_for_load_state("load")
        # MathJax loads with "defer"; its startup promise resolves once the page is typeset
        self.page.wait_for_function(
            "() => !document.querySelector('.math') || "
            "(window.MathJax && MathJax.startup && MathJax.startup.promise)", timeout=30_000)
        self.page.evaluate("() => window.MathJax && MathJax.startup && MathJax.startup.promise"
                           "  ? MathJax.startup.promise.then(() => true) : true")

    def check_clean(self, what: str) -> None:
        assert not self.outside, f"{what}: requests left the machine: {self.outside}"
        assert not self.errors, f"{what}: console errors: {self.errors}"


def _pages(site: Path) -> set[str]:
    """The pages the book must have: one per page source in book/ (paths relative to site)."""
    from scmpaper.app.book import BOOK

    pages = {p.with_suffix(".html").name for p in BOOK.glob("*.md") if p.name != "README.md"}
    pages |= {f"notebooks/{p.stem}.html" for p in (BOOK / "notebooks").glob("[0-9][0-9]_*.py")}
    assert all((site / p).exists() for p in pages), sorted(p for p in pages
                                                           if not (site / p).exists())
    return pages


_TEXT_OUTSIDE_CODE = """() => {
  const main = document.querySelector('main').cloneNode(true);
  main.querySelectorAll('pre, code, script, style, mjx-container, .cell_input, .output')
      .forEach(e => e.remove());
  return main.innerText;
}"""

_MATHS = """() => {
  const m = Array.from(document.querySelectorAll('main .math'));
  return {n: m.length, typeset: m.filter(e => e.querySelector('mjx-container')).length,
          errors: document.querySelectorAll('mjx-merror').length};
}"""

_SIDEBAR = """() => Array.from(
  document.querySelectorAll('.bd-sidebar-primary a.reference.internal')).map(a => a.href)"""


def test_every_page_offline_typeset_and_reachable_through_the_sidebar(site, browser):
    expected = _pages(site)
    w = Watched(browser)
    seen, todo = set(), ["index.html"]
    while todo:
        rel = todo.pop()
        if rel in seen:
            continue
        seen.add(rel)
        w.open(site / rel)
        maths = w.page.evaluate(_MATHS)
        assert maths["errors"] == 0, f"{rel}: MathJax errors"
        assert maths["typeset"] == maths["n"], f"{rel}: {maths} (maths left untypeset)"
        text = w.page.evaluate(_TEXT_OUTSIDE_CODE)
        tex = re.findall(r"\$[^$\n]+\$|\\\(|\\\[", text)
        assert not tex, f"{rel}: TeX visible in the text: {tex[:5]}"
        if rel.startswith("notebooks/"):
            assert maths["n"] > 0, f"{rel}: no maths typeset"
            html = (site / rel).read_text()
            stem = Path(rel).stem
            assert f"_sources/notebooks/{stem}.py" in html, f"{rel}: no link to its source"
            assert f"_sources/notebooks/{stem}.ipynb" in html, f"{rel}: no .ipynb download"
            assert (site / "_sources" / "notebooks" / f"{stem}.ipynb").exists()
            assert w.page.locator(".prev-next-area a").count() >= 1, f"{rel}: no prev/next"
            toc = w.page.locator(".bd-sidebar-secondary .toc-entry a").count()
            assert toc >= 2, f"{rel}: no table of contents of the page"
        for href in w.page.evaluate(_SIDEBAR):
            if href.startswith("file:"):
                target = Path(href.split("#")[0][len("file://"):]).resolve()
                todo.append(target.relative_to(site.resolve()).as_posix())
        w.check_clean(rel)
    assert expected <= seen, f"not reachable from the landing page: {sorted(expected - seen)}"
    index = (site / "index.html").read_text()
    for rel in {r for r in expected if r.startswith("notebooks/")}:  # a card per notebook
        assert f'href="{rel}"' in index and f"_static/thumbs/{Path(rel).stem}.png" in index
        assert (site / "_static" / "thumbs" / f"{Path(rel).stem}.png").stat().st_size > 2000
    w.page.close()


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
  gd.on('plotly_unhover', () => { window.__hovered = null; });
  const top = document.querySelector('header') ? document.querySelector('header')
      .getBoundingClientRect().bottom : 0;
  return {id: root.id, pts: pts, gap: gap, top: top,
          box: [rect.left, rect.top, rect.right, rect.bottom],
          selected: root.dataset.selected};
}
"""

_RESPONSE = """(id) => { const gd = document.getElementById(id + '-response');
  return {x: Array.from(gd.data[0].x), y: Array.from(gd.data[0].y),
          u: Array.from(gd.data[2].y), X: gd.parentNode.scmpaper.store.X,
          title: gd.layout.title.text}; }"""


def _hover(page, geo, i) -> bool:
    """Move the mouse onto point i; True once plotly reports that point under the pointer."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    x, y = geo["pts"][i]
    page.mouse.move(x - 30, y - 30)
    page.mouse.move(x, y, steps=4)
    try:
        page.wait_for_function(f"window.__hovered === {i}", timeout=1500)
    except PlaywrightTimeout:
        return False
    return True


def _candidates(geo, n=15):
    """The most isolated points inside the visible part of the scene, best first."""
    pts, gap = np.array(geo["pts"]), np.array(geo["gap"])
    left, top, right, bottom = geo["box"]
    inside = ((pts[:, 0] > left + 10) & (pts[:, 0] < right - 60)
              & (pts[:, 1] > max(top, geo["top"]) + 40) & (pts[:, 1] < bottom - 10))
    order = [int(i) for i in np.argsort(-gap) if inside[i] and str(i) != geo["selected"]]
    return order[:n]


@pytest.mark.parametrize("page_name, problem_name, t_tol, m_tol", [
    # Sect. 4.1: a digital loop, sampled every 0.05 s; the page draws the samples themselves
    ("02_lqr_foptd", "lqr_foptd", 1e-6, 2e-4),
    # Sect. 4.2: drawn from 2001 samples over T_ss = 20 s (the peak sample is the response's
    # own, within one sample of t_p); M_p comes from the stored peak sample
    ("03_pid_oscillator", "pid_oscillator", 0.011, 2e-3),
])
def test_hover_then_plain_click_shows_that_design_and_a_drag_does_not(
        site, browser, page_name, problem_name, t_tol, m_tol):
    import scmpaper.paper

    problem = getattr(scmpaper.paper, problem_name)()
    w = Watched(browser)
    w.open(site / "notebooks" / f"{page_name}.html")
    page = w.page
    page.wait_for_selector(".scmpaper-linked-view[data-ready='1']", timeout=30_000)
    view = page.locator(".scmpaper-linked-view").first
    view.scroll_into_view_if_needed()
    page.evaluate("document.querySelector('.scmpaper-linked-view').scrollIntoView("
                  "{block: 'center'})")
    page.wait_for_timeout(500)
    geo = page.evaluate(_PROJECT)
    before = page.evaluate(_RESPONSE, geo["id"])

    chosen = None
    for i in _candidates(geo):
        if not _hover(page, geo, i):
            continue
        x, y = geo["pts"][i]
        page.mouse.click(x, y)  # press and release at once: no hold
        page.wait_for_function(
            f"document.getElementById('{geo['id']}').dataset.selected === '{i}'", timeout=3000)
        chosen = i
        break
    assert chosen is not None, "no point could be hovered with the real mouse"
    resp = page.evaluate(_RESPONSE, geo["id"])
    assert resp["title"] != before["title"]
    x = np.asarray(resp["X"][chosen])
    tp, mp = problem.evaluate(x[None, :])[0][:2]
    t, y = np.asarray(resp["x"]), np.asarray(resp["y"])
    j = int(np.argmax(y))
    assert abs(t[j] - tp) <= t_tol, (t[j], tp)
    assert max(0.0, y[j] - 1.0) == pytest.approx(mp, abs=m_tol)
    assert len(resp["u"]) > 10 and np.all(np.isfinite(resp["u"]))
    assert f"{x[0]:.4g}" in resp["title"]
    page.mouse.move(5, 5)
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    shot = ARTEFACTS / f"linked-view-{page_name}.png"
    view.screenshot(path=str(shot))
    assert shot.stat().st_size > 10_000
    if page_name == "03_pid_oscillator" and os.environ.get("SCMPAPER_SCREENSHOT"):
        shutil.copy(shot, os.environ["SCMPAPER_SCREENSHOT"])  # refresh the README's picture

    # a drag that starts on another point rotates the scene and selects nothing
    camera = page.evaluate(f"document.getElementById('{geo['id']}-scatter')"
                           "._fullLayout.scene.camera.eye")
    geo = page.evaluate(_PROJECT)
    other = next(i for i in _candidates(geo) if i != chosen and _hover(page, geo, i))
    x0, y0 = geo["pts"][other]
    page.mouse.down()
    page.mouse.move(x0 + 60, y0 + 15, steps=12)
    page.mouse.up()
    page.wait_for_timeout(400)
    assert page.evaluate(f"document.getElementById('{geo['id']}').dataset.selected") == \
        str(chosen)
    assert page.evaluate(_RESPONSE, geo["id"])["title"] == resp["title"]
    moved = page.evaluate(f"document.getElementById('{geo['id']}-scatter')"
                          "._fullLayout.scene.camera.eye")
    assert moved != camera, "the drag did not rotate the scene"
    w.check_clean(page_name)
    page.close()


# --------------------------------------------------------------------------- fit and finish

#: Pages the fit-and-finish checks leave out, with why (page to reason). None now: every
#: page, notebooks 04 and 06 included, shows its tables as tables, fits the column and has
#: readable figures; a page that cannot yet would be named here with its reason.
NOT_YET: dict[str, str] = {}


#: Every page of the built book, relative to the site (the sidebar test checks they exist).
def _all_pages(site: Path) -> list[str]:
    return sorted(_pages(site))


def _checked_pages(site: Path) -> list[str]:
    """The pages the fit-and-finish checks read: all but those of :data:`NOT_YET`."""
    return [p for p in _all_pages(site) if p not in NOT_YET]


_FIT = """() => {
  const article = document.querySelector('main article') || document.querySelector('main');
  const column = article.getBoundingClientRect();
  const too = [];
  const check = (el, what) => {
    const r = el.getBoundingClientRect();
    const wide = Math.max(el.scrollWidth, r.width);
    if (wide > column.width + 1 || r.right > column.right + 1)
      too.push({what: what, width: Math.round(wide), column: Math.round(column.width),
                text: (el.innerText || el.outerHTML).slice(0, 80)});
  };
  article.querySelectorAll('.cell_output > *, .cell_output pre, .cell_output img')
      .forEach(el => check(el, 'output ' + el.tagName.toLowerCase()));
  article.querySelectorAll('table').forEach(el => check(el, 'table'));
  // a code cell's lines (at most 88 characters) fit without a scroll bar
  article.querySelectorAll('.cell_input pre').forEach(el => {
    if (el.scrollWidth > el.clientWidth + 1)
      too.push({what: 'code cell', width: el.scrollWidth, column: el.clientWidth,
                text: el.innerText.split('\\n').reduce((a, b) => b.length > a.length ? b : a)
                          .slice(0, 80)});
  });
  return {column: column.width, too: too};
}"""

# A preformatted table: three or more lines with at least two gaps of two or more spaces
# between words (a numpy array, in brackets, is not a table of the notebook's).
_TEXT_TABLE = re.compile(r"(?:^(?!\s*\[)[^\n]*\S {2,}\S[^\n]*\S {2,}\S[^\n]*$\n?){3,}",
                         re.M)


def test_no_output_or_table_is_wider_than_the_column_and_no_table_is_text(site, browser):
    w = Watched(browser)
    problems = []
    for rel in _checked_pages(site):
        w.open(site / rel)
        w.page.wait_for_timeout(300)  # the linked views size themselves on load
        fit = w.page.evaluate(_FIT)
        problems += [f"{rel}: {t['what']} {t['width']} px > {t['column']} px: {t['text']!r}"
                     for t in fit["too"]]
        for text in w.page.locator(".cell_output pre").all_inner_texts():
            if _TEXT_TABLE.search(text):
                problems.append(f"{rel}: a table as preformatted text: {text[:120]!r}")
    w.page.close()
    assert not problems, "\n".join(problems)


_IMAGES = """() => Array.from(document.querySelectorAll('main .cell_output img')).map(img => ({
  src: img.getAttribute('src'), natural: img.naturalWidth, shown: img.clientWidth}))"""


def test_no_figure_text_is_smaller_than_9_px_as_the_page_shows_it(site, browser):
    from scmpaper.show.figure_text import read_text_px

    w = Watched(browser)
    small, unmarked, n = [], [], 0
    for rel in _checked_pages(site):
        w.open(site / rel)
        # a lazy image below the fold (the landing page's last cards) loads only when asked
        w.page.evaluate("document.querySelectorAll('img[loading=lazy]')"
                        ".forEach(i => { i.loading = 'eager'; })")
        w.page.wait_for_function("() => Array.from(document.images).every(i => i.complete)")
        for img in w.page.evaluate(_IMAGES):
            if not img["src"].endswith(".png") or img["src"].startswith("data:"):
                continue
            n += 1
            px = read_text_px(((site / rel).parent / img["src"]).read_bytes())
            if px is None:
                unmarked.append(f"{rel}: {img['src']}")
                continue
            shown = px * img["shown"] / img["natural"]
            if shown < 9:
                small.append(f"{rel}: {img['src']}: smallest text {shown:.1f} px "
                             f"({px:.1f} px in the PNG, shown at {img['shown']} of "
                             f"{img['natural']} px)")
    w.page.close()
    assert n > 20, f"only {n} figures found"
    assert not unmarked, "figures without their text size (not from the book's kernels): " \
        + ", ".join(unmarked)
    assert not small, "\n".join(small)


def test_a_wheel_over_a_3d_view_scrolls_the_page(site, browser):
    w = Watched(browser)
    w.open(site / "notebooks" / "03_pid_oscillator.html")
    page = w.page
    page.wait_for_selector(".scmpaper-linked-view[data-ready='1']", timeout=30_000)
    page.evaluate("document.querySelector('.scmpaper-linked-view').scrollIntoView("
                  "{block: 'center'})")
    page.wait_for_timeout(400)
    scatter = ("document.getElementById("
               "document.querySelector('.scmpaper-linked-view').id + '-scatter')")
    box = page.evaluate(f"() => {{ const r = {scatter}.getBoundingClientRect();"
                        " return [r.left, r.top, r.width, r.height]; }")
    eye = f"() => JSON.stringify({scatter}._fullLayout.scene.camera.eye)"
    before, camera = page.evaluate("window.scrollY"), page.evaluate(eye)
    page.mouse.move(box[0] + box[2] / 2, box[1] + box[3] / 2)
    page.mouse.wheel(0, 400)
    page.wait_for_timeout(600)
    assert page.evaluate("window.scrollY") > before + 200, "the wheel did not scroll the page"
    assert page.evaluate(eye) == camera, "the wheel zoomed the scene"
    w.check_clean("wheel over the 3-D view")
    page.close()


def test_search_works_from_disk_and_says_what_a_served_copy_adds(site, browser):
    w = Watched(browser)
    w.open(site / "search.html")
    w.page.goto((site / "search.html").as_uri() + "?q=Pareto")
    w.page.wait_for_selector("#search-results li", timeout=30_000)
    w.page.wait_for_timeout(500)
    assert w.page.locator("#search-results li").count() >= 3
    note = w.page.locator("p.scm-search-note").inner_text()
    assert "python3 -m http.server -d site" in note
    assert w.page.locator("input[type=search]:visible").count() <= 1
    w.check_clean("search")
    w.page.close()


def test_one_search_box_and_no_index_page(site, browser):
    w = Watched(browser)
    w.open(site / "index.html")
    visible = w.page.locator(".search-button__button:visible, input[type=search]:visible")
    assert visible.count() == 1, visible.count()
    w.page.close()
    assert not (site / "genindex.html").exists() and not (site / "py-modindex.html").exists()


def test_the_api_reference_has_every_public_name_and_is_linked_from_the_landing_page(site):
    from scmpaper.app.api_reference import public_names

    index = (site / "index.html").read_text()
    assert 'href="api.html"' in index
    api = (site / "api.html").read_text()
    missing = [n for n in public_names() if f'id="{n}"' not in api]
    assert not missing, f"public names without an entry: {missing}"
    assert api.count("&gt;&gt;&gt;") >= 10  # the doctested examples are shown
    assert 'id="scmpaper.pid_problem"' in api and "Examples" in api
