"""The book build on a small book: pages, offline assets, downloads, cards, the execution cache.

The small book uses the repository's own ``book/conf.py`` with two demo notebooks
(``tests/data/demo_*.py``), so each build takes seconds. The cache checks read the build's
report (:class:`scmpaper.app.build_report.BuildReport`: per notebook read, executed or taken
from jupyter-cache), never timings.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from scmpaper.app import book, cli, execution_cache
from scmpaper.app.notebooks import THUMB_WIDTH, notebook_summary

DATA = Path(__file__).parent / "data"
NOTEBOOKS = ("demo_linked_view", "demo_maths")
# src / href of script and link tags that point off the machine (absolute or protocol-relative)
REMOTE = re.compile(r"<(?:script|link|img)\b[^>]*\b(?:src|href)\s*=\s*[\"']?\s*(?:https?:)?//",
                    re.I)

# any URL of a content delivery network, wherever it appears (a script may build a tag)
CDN = re.compile(r"(?:https?:)?//[a-z0-9-]*(?:cdn|unpkg|jsdelivr)[a-z0-9.-]*\.[a-z]{2,}/", re.I)

pytestmark = pytest.mark.slow


def small_book(folder: Path) -> Path:
    """A book source folder: the real conf.py, a landing page with cards, two notebooks."""
    src = folder / "src"
    (src / "notebooks").mkdir(parents=True)
    shutil.copy(book.BOOK / "conf.py", src / "conf.py")
    shutil.copytree(book.BOOK / "_static", src / "_static")
    for name in NOTEBOOKS:
        shutil.copy(DATA / f"{name}.py", src / "notebooks" / f"{name}.py")
    docs = "\n".join(f"notebooks/{n}" for n in NOTEBOOKS)
    (src / "index.md").write_text(f"# Small book\n\n```{{notebook-cards}}\n{docs}\n```\n\n"
                                  f"```{{toctree}}\n:hidden:\n\n{docs}\n```\n")
    return src


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("book")
    src, site, build = small_book(root), root / "site", root / "build"
    lines: list[str] = []
    report = book.build_book(src, site, build, progress=lines.append)
    return src, site, build, report, lines


def test_first_build_executes_every_notebook_and_reports_progress(built):
    _, site, build, report, lines = built
    assert sorted(report.executed) == sorted(NOTEBOOKS)
    assert not report.failed
    assert not report.warnings, report.warnings
    assert all(r.seconds > 0 for r in report.notebooks)
    # one line as each notebook starts and one as it ends
    for name in NOTEBOOKS:
        assert any(name in line and "executing" in line for line in lines), lines
        assert any(name in line and "executed in" in line for line in lines), lines
    # what a cell reports from inside its kernel reaches the build's progress, in order,
    # before the notebook's last line
    steps = [i for i, line in enumerate(lines) if "demo step" in line]
    assert [lines[i].strip() for i in steps] == ["demo step 1 of 2", "demo step 2 of 2"]
    assert steps[-1] < next(i for i, line in enumerate(lines)
                            if "demo_maths: executed in" in line)
    saved = json.loads((build / "report.json").read_text())
    assert sorted(r["docname"] for r in saved["notebooks"]) == [f"notebooks/{n}"
                                                                for n in NOTEBOOKS]
    assert (site / "index.html").exists()


def test_pages_load_nothing_from_the_network(built):
    _, site, _, _, _ = built
    pages = list(site.rglob("*.html"))
    assert len(pages) >= 3
    for path in pages:
        text = path.read_text()
        assert not REMOTE.findall(text), (path, REMOTE.findall(text)[:3])
        assert not CDN.search(text), (path, CDN.findall(text)[:3])
    assert (site / "_static" / "plotly.min.js").stat().st_size > 1_000_000
    assert (site / "_static" / "mathjax" / "tex-mml-chtml.js").exists()
    assert (site / "_static" / "mathjax" / "input" / "tex" / "extensions" / "boldsymbol.js"
            ).exists()  # loaded on demand
    assert not list(site.rglob(".*.tmp*"))  # no temporary file left behind


def test_notebook_page_has_the_linked_view_maths_and_downloads(built):
    _, site, _, _, _ = built
    page = (site / "notebooks" / "demo_linked_view.html").read_text()
    assert 'class="scmpaper-linked-view"' in page  # the view as HTML, not a widget
    assert "application/vnd.jupyter.widget-view+json" not in page
    assert page.count("_static/plotly.min.js") == 1  # plotly.js once, from the site
    assert re.search(r'<img[^>]+src="\.\./_images/[^"]+\.png"', page)  # the matplotlib figure
    # the downloads: the percent script and the executed notebook
    assert "../_sources/notebooks/demo_linked_view.py" in page
    assert "../_sources/notebooks/demo_linked_view.ipynb" in page
    assert (site / "_sources" / "notebooks" / "demo_linked_view.py").read_text() == (
        DATA / "demo_linked_view.py").read_text()
    executed = json.loads((site / "_sources" / "notebooks" / "demo_linked_view.ipynb"
                           ).read_text())
    assert any(c.get("outputs") for c in executed["cells"] if c["cell_type"] == "code")
    maths = (site / "notebooks" / "demo_maths.html").read_text()
    assert r"\tag{7}" in maths and "mathjax/tex-mml-chtml.js" in maths
    assert "Plotly.newPlot" in maths and "_static/plotly.min.js" in maths
    # a page without plotly figures does not load plotly.js
    assert "plotly.min.js" not in (site / "index.html").read_text()


def test_landing_page_has_a_card_per_notebook(built):
    _, site, _, _, _ = built
    index = (site / "index.html").read_text()
    for name in NOTEBOOKS:
        assert f'href="notebooks/{name}.html"' in index
        assert f'src="_static/thumbs/{name}.png"' in index
    assert "Demo: a linked view of step responses" in index  # the title
    assert "A tiny notebook for the renderer" in index  # the lead paragraph
    assert "A second tiny notebook" in index  # capitalised
    from PIL import Image

    with Image.open(site / "_static" / "thumbs" / "demo_linked_view.png") as img:
        assert img.format == "PNG" and img.width <= THUMB_WIDTH


def test_unchanged_rebuild_executes_nothing_and_a_code_edit_only_that_notebook(built):
    src, site, build, _, _ = built
    again = book.build_book(src, site, build, progress=lambda s: None)
    assert again.executed == [] and again.notebooks == []  # nothing read, nothing run
    # a markdown edit: the page is read again, its outputs come from the cache
    script = src / "notebooks" / "demo_maths.py"
    script.write_text(script.read_text().replace("for $K = 1$.", "for $K = 1$ (edited)."))
    md = book.build_book(src, site, build, progress=lambda s: None)
    assert [(r.name, r.status) for r in md.notebooks] == [("demo_maths", "cached")]
    assert md.executed == []
    assert "(edited)" in (site / "notebooks" / "demo_maths.html").read_text()
    # a code edit: that notebook, and only that one, is executed
    script.write_text(script.read_text().replace("zeta = 0.5", "zeta = 0.50"))
    code = book.build_book(src, site, build, progress=lambda s: None)
    assert code.executed == ["demo_maths"]
    assert "zeta = 0.50" in (site / "notebooks" / "demo_maths.html").read_text()


def test_a_changed_package_executes_every_notebook_again(built):
    src, site, build, _, _ = built
    (build / "package.sha256").write_text("0" * 64 + "\n")  # as if the package had changed
    lines: list[str] = []
    report = book.build_book(src, site, build, progress=lines.append)
    assert sorted(report.executed) == sorted(NOTEBOOKS)
    assert any("package changed" in line for line in lines)
    assert (build / "package.sha256").read_text().strip() == execution_cache.package_fingerprint()
    (build / "package.sha256").unlink()  # a cache without a stamp is as stale
    assert sorted(book.build_book(src, site, build, progress=lines.append).executed) == \
        sorted(NOTEBOOKS)


def test_render_command(built, tmp_path, capsys):
    src, _, _, _, _ = built
    site = tmp_path / "site"
    status = cli.main(["render", "--source", str(src), "--out", str(site),
                       "--build", str(tmp_path / "build")])
    out = capsys.readouterr().out
    assert status == 0, out
    assert "[1/2] demo_linked_view" in out and "2 notebook(s) executed" in out
    assert (site / "notebooks" / "demo_maths.html").exists()


def test_bad_arguments(tmp_path, capsys):
    assert cli.main(["render", "--source", str(tmp_path), "--out", str(tmp_path / "s")]) == 2
    assert "conf.py" in capsys.readouterr().err
    with pytest.raises(ValueError, match="must be apart"):  # the repository holds book/
        book.build_book(book.BOOK, book.BOOK.parent, tmp_path / "build")
    with pytest.raises(ValueError, match="out must be a site folder"):
        book.sync_site(tmp_path, book.BOOK)


def test_sync_site_removes_what_the_build_no_longer_has(tmp_path):
    html, out = tmp_path / "html", tmp_path / "out"
    (html / "old").mkdir(parents=True)
    (html / "old" / "gone.html").write_text("stale")
    assert book.sync_site(html, out) == (1, 0)  # an earlier build wrote old/gone.html
    shutil.rmtree(html / "old")
    (html / "a").mkdir(parents=True)
    (html / "a" / "page.html").write_text("new")
    assert book.sync_site(html, out) == (1, 1)
    assert (out / "a" / "page.html").read_text() == "new"
    assert not (out / "old").exists()
    assert book.sync_site(html, out) == (0, 0)  # nothing to do the second time


def test_progress_reports_nothing_outside_a_book_build(monkeypatch, tmp_path):
    from scmpaper import _progress

    monkeypatch.delenv(_progress.ENV, raising=False)
    _progress.report("ignored")  # no file, no output, no error
    monkeypatch.setenv(_progress.ENV, str(tmp_path / "p.log"))
    _progress.report("one\ntwo")
    assert (tmp_path / "p.log").read_text() == "one two\n"


def test_summary_is_the_lead_paragraph_without_its_marker():
    import nbformat

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(
        "# Title\n\n*In one line:* the short\nstory.\n\nLonger text.")])
    assert notebook_summary(nb) == ("Title", "The short story.")


def test_the_book_s_figures_carry_the_size_of_their_smallest_text(built):
    """The kernels of a build write each matplotlib figure's smallest text size into its
    PNG (what the browser test needs to check readability), from the figure's own fonts."""
    from PIL import Image

    from scmpaper.show.figure_text import KEY, read_text_px

    _, site, _, _, _ = built
    page = (site / "notebooks" / "demo_linked_view.html").read_text()
    (src,) = re.findall(r'<img[^>]+src="\.\./(_images/[^"]+\.png)"', page)
    png = (site / src).read_bytes()
    px = read_text_px(png)
    # the demo figure: matplotlib's default 10 pt tick labels at 100 dpi are 13.9 px
    assert px == pytest.approx(10 * 100 / 72, rel=1e-3)
    with Image.open(site / src) as img:
        assert img.format == "PNG" and float(img.text[KEY]) == px  # a valid chunk
