"""The offline site: index, notebook page, thumbnail, no network reference, atomic writes."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from scmpaper.app import book as render
from scmpaper.app import cli

DATA = Path(__file__).parent / "data"
# src / href of script and link tags that point off the machine (absolute or protocol-relative)
REMOTE = re.compile(r"<(?:script|link)\b[^>]*\b(?:src|href)\s*=\s*[\"']?\s*(?:https?:)?//", re.I)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    lines: list[str] = []
    assert cli.main(["render", "--notebooks", str(DATA), "--out", str(out),
                     "--only", "demo_*"]) == 0
    return out, lines


def test_index_links_the_notebook_with_summary_and_thumbnail(site):
    out, _ = site
    index = (out / "index.html").read_text()
    assert 'href="demo_linked_view.html"' in index
    assert "Demo: a linked view of step responses" in index  # first heading
    assert "A tiny notebook for the renderer" in index  # first paragraph
    assert re.search(r"executed in \d+\.\d s", index)
    thumb = out / "_static" / "demo_linked_view.png"
    assert f'src="_static/{thumb.name}"' in index
    from PIL import Image

    with Image.open(thumb) as img:
        assert img.format == "PNG" and img.width <= render.THUMB_WIDTH


def test_notebook_page_has_static_figure_and_linked_view(site):
    out, _ = site
    page = (out / "demo_linked_view.html").read_text()
    assert "data:image/png;base64," in page  # the matplotlib figure, inline
    assert 'class="scmpaper-linked-view"' in page  # the view as HTML, not a widget
    assert "application/vnd.jupyter.widget-view+json" not in page
    assert '<script src="_static/plotly.min.js"></script>' in page
    assert (out / "_static" / "plotly.min.js").stat().st_size > 1_000_000
    assert len(page.encode()) < 5_000_000


def test_no_file_references_the_network(site):
    out, _ = site
    for path in out.rglob("*.html"):
        text = path.read_text()
        assert not REMOTE.findall(text), (path, REMOTE.findall(text)[:3])
        assert "cdnjs" not in text and "unpkg" not in text and "cdn.plot.ly" not in text
    assert not list(out.rglob(".*.tmp*"))  # no temporary file left behind


def test_summary_of_a_notebook():
    nb = render.read_notebook(DATA / "demo_linked_view.py")
    title, summary = render.notebook_summary(nb)
    assert title == "Demo: a linked view of step responses"
    assert summary.startswith("A tiny notebook")


def test_bad_arguments(tmp_path, capsys):
    with pytest.raises(ValueError, match="notebooks"):
        render.find_notebooks(tmp_path / "missing")
    assert cli.main(["render", "--notebooks", str(DATA), "--out", str(tmp_path),
                     "--only", "nothing*"]) == 2
    assert "no notebooks" in capsys.readouterr().err


def test_atomic_write_replaces_whole_file(tmp_path):
    target = tmp_path / "a.html"
    render.atomic_write(target, "old")
    render.atomic_write(target, "new")
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["a.html"]


def test_summary_is_the_lead_paragraph_without_its_marker():
    import nbformat

    from scmpaper.app.book import notebook_summary

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(
        "# Title\n\n*In one line:* the short\nstory.\n\nLonger text.")])
    assert notebook_summary(nb) == ("Title", "the short story.")
