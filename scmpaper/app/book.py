"""Render the notebooks to an offline HTML site.

Each jupytext percent script ``notebooks/*.py`` is converted to a notebook,
executed in a fresh kernel (cwd = its folder) and exported to HTML with
matplotlib figures as inline PNG and plotly figures and linked views as
plotly.js divs. The site works with no network at all:

* plotly.js is copied once to ``_static/plotly.min.js`` and loaded by every page's
  ``<head>`` from that relative path;
* nbconvert's lab template loads require.js, MathJax and mermaid from a CDN, and
  the widget manager from unpkg: a small template (:data:`OFFLINE_TEMPLATE`)
  drops those blocks, so markdown maths shows as TeX source;
* every kernel runs :func:`scmpaper.show.views.use_static_renderer` before the first
  cell (``IPKernelApp.exec_lines``) and has ``SCMPAPER_RENDER=html`` in its
  environment, so the same notebook code that shows a widget live writes HTML
  here, and ``fig.show()`` writes a div instead of plotly's mime bundle (which
  nbconvert would drop).

``index.html`` lists each notebook with its title, first paragraph, a thumbnail
(its first PNG figure) and the time it took. Every file is written to a
temporary name and renamed, so an interrupted run leaves no half-written file.
"""

from __future__ import annotations

import base64
import html
import io
import os
import re
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from fnmatch import fnmatch
from pathlib import Path

from .._files import atomic_write
from ..show.views import copy_plotlyjs
from .notebooks import execute, read_notebook

STATIC = "_static"
PLOTLYJS = f"{STATIC}/plotly.min.js"
THUMB_WIDTH = 320

#: Extends nbconvert's lab template; the blocks below are the ones that reach the network.
OFFLINE_TEMPLATE = """{%- extends 'index.html.j2' -%}
{%- block html_head_js_requirejs -%}
<script>window.PlotlyConfig = {MathJaxConfig: 'local'};</script>
<script src="{{ resources.plotlyjs_path }}"></script>
{%- endblock html_head_js_requirejs -%}
{% block jupyter_widgets %}{% endblock jupyter_widgets %}
{%- block html_head_js_mathjax -%}{%- endblock html_head_js_mathjax -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
"""

@dataclass
class RenderedNotebook:
    """One notebook of the site: where its page is and how it went.

    Attributes
    ----------
    name : str
        Stem of the percent script, e.g. ``"03_pid_oscillator"``.
    source : Path
        The percent script.
    html : Path or None
        Its HTML page in the site.
    title : str
        First markdown heading of the notebook.
    summary : str
        First paragraph after the heading.
    thumbnail : Path or None
        PNG thumbnail of its first figure; None when it shows none.
    seconds : float
        Wall time of the execution and export; NaN for a page rendered by an earlier run.
    error : str or None
        ``"ExceptionType: last line of the message"`` when the execution failed.
    size : int
        Size of the HTML page in bytes (0 when there is none).
    """

    name: str
    source: Path
    html: Path | None
    title: str
    summary: str
    thumbnail: Path | None
    seconds: float
    error: str | None = None

    @property
    def size(self) -> int:
        return self.html.stat().st_size if self.html and self.html.exists() else 0


# --------------------------------------------------------------------------- pieces

def notebook_summary(nb) -> tuple[str, str]:
    """Title (first markdown heading) and summary (first paragraph after it) of a notebook.

    A leading ``*In one line:*`` marker of that paragraph is dropped from the summary.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook (executed or not); only its markdown cells are read.

    Returns
    -------
    title, summary : str
        Empty strings when the notebook has no heading or no paragraph.
    """
    title, summary = "", ""
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for block in re.split(r"\n\s*\n", cell.source.strip()):
            block = block.strip()
            if not title and block.startswith("#"):
                title = block.splitlines()[0].lstrip("#").strip()
            elif block and not block.startswith("#") and not summary:
                summary = " ".join(line.strip() for line in block.splitlines())
        if title and summary:
            break
    return title, re.sub(r"^\*In one line:\*\s*", "", summary)


def export_html(nb, name: str, plotlyjs_path: str = PLOTLYJS) -> str:
    """HTML page of an executed notebook that loads nothing from the network.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The executed notebook.
    name : str
        Page name, stored in the exporter's metadata.
    plotlyjs_path : str
        Path or URL of ``plotly.min.js``, relative to the page, loaded in its ``<head>``.

    Returns
    -------
    str
        The HTML text, rendered with :data:`OFFLINE_TEMPLATE`.
    """
    from jinja2 import DictLoader
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="lab",
                            extra_loaders=[DictLoader({"scmpaper.html.j2": OFFLINE_TEMPLATE})])
    exporter.template_file = "scmpaper.html.j2"
    body, _ = exporter.from_notebook_node(
        nb, resources={"metadata": {"name": name}, "plotlyjs_path": plotlyjs_path})
    return body


def first_png(nb) -> bytes | None:
    """The first PNG figure an executed notebook shows, or None.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The executed notebook.

    Returns
    -------
    bytes or None
        The decoded PNG data of the first ``image/png`` output.
    """
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if "image/png" in data:
                return base64.b64decode(data["image/png"])
    return None


def thumbnail(png: bytes, width: int = THUMB_WIDTH) -> bytes:
    """`png` scaled to `width` pixels wide (never enlarged).

    Parameters
    ----------
    png : bytes
        A PNG image.
    width : int
        Largest width in pixels; the aspect ratio is kept.

    Returns
    -------
    bytes
        The (possibly) scaled image, as PNG.
    """
    from PIL import Image

    img = Image.open(io.BytesIO(png))
    if img.width > width:
        img = img.resize((width, max(1, round(img.height * width / img.width))),
                         Image.Resampling.LANCZOS)
    buf = io.BytesIO()
    img.save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def index_html(pages: Iterable[RenderedNotebook], out: Path) -> str:
    """The site's front page: one card per notebook.

    Parameters
    ----------
    pages : iterable of RenderedNotebook
        The notebooks, in the order of the cards.
    out : Path
        The site folder; links and thumbnails are written relative to it.

    Returns
    -------
    str
        The HTML text of ``index.html``.
    """
    cards = []
    for p in pages:
        thumb = (f'<img src="{html.escape(p.thumbnail.relative_to(out).as_posix())}" alt="">'
                 if p.thumbnail else '<div class="nothumb"></div>')
        name = html.escape(p.title or p.name)
        link = (f'<a href="{html.escape(p.html.relative_to(out).as_posix())}">{name}</a>'
                if p.html else name)
        when = (f"executed in {p.seconds:.1f} s" if p.seconds == p.seconds  # NaN: not now
                else "rendered earlier")
        status = (f'<p class="error">failed: {html.escape(p.error)}</p>' if p.error
                  else f'<p class="meta">{p.name}.py, {when}</p>')
        cards.append(f'<li>{thumb}<div><h2>{link}</h2><p>{html.escape(p.summary)}</p>'
                     f"{status}</div></li>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>scmpaper notebooks</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 60rem; margin: 2rem auto; padding: 0 1rem; }}
ul {{ list-style: none; padding: 0; }}
li {{ display: flex; gap: 1.2rem; align-items: flex-start; margin: 1.2rem 0; }}
li img, .nothumb {{ width: {THUMB_WIDTH}px; border: 1px solid #ddd; flex: none; }}
.nothumb {{ height: 10px; }}
h2 {{ margin: 0 0 .4rem 0; font-size: 1.2rem; }}
.meta {{ color: #666; font-size: .9rem; }} .error {{ color: #b00; }}
</style></head><body>
<h1>Simple cell mapping for multi-objective feedback control design</h1>
<p>Notebooks of the scmpaper companion to Hern&aacute;ndez et al. (2013), rendered offline.</p>
<ul>
{chr(10).join(cards)}
</ul></body></html>
"""


# --------------------------------------------------------------------------- the site

def find_notebooks(notebooks: str | os.PathLike, only: str | None = None) -> list[Path]:
    """The percent scripts ``*.py`` of `notebooks` whose stem matches the glob `only`.

    Parameters
    ----------
    notebooks : path
        Folder of jupytext percent scripts; names starting with ``_`` are skipped.
    only : str, optional
        Glob on the script's stem or file name, e.g. ``"03*"``; all scripts if None.

    Returns
    -------
    list of Path
        Sorted by name.

    Raises
    ------
    ValueError
        If `notebooks` is not a folder.
    """
    folder = Path(notebooks)
    if not folder.is_dir():
        raise ValueError(f"notebooks must be a folder; got {str(folder)!r}")
    paths = sorted(p for p in folder.glob("*.py") if not p.name.startswith("_"))
    if only:
        paths = [p for p in paths if fnmatch(p.stem, only) or fnmatch(p.name, only)]
    return paths


def render_notebook(path: Path, out: Path, timeout: int = 1800) -> RenderedNotebook:
    """Execute one percent script and write its page and thumbnail into `out`.

    Parameters
    ----------
    path : Path
        The percent script; it runs with its folder as the working directory.
    out : Path
        The site folder; the thumbnail goes into its ``_static`` folder.
    timeout : int
        Seconds allowed for one cell.

    Returns
    -------
    RenderedNotebook
        A failed execution is not raised: its ``error`` is set and the partial page is
        written all the same.
    """
    t0 = time.perf_counter()
    nb = read_notebook(path)
    title, summary = notebook_summary(nb)
    error = None
    try:
        execute(nb, path.parent, static_html=True, timeout=timeout)
    except Exception as exc:  # noqa: BLE001 - report any failure and keep the partial page
        error = f"{type(exc).__name__}: {str(exc).strip().splitlines()[-1] if str(exc) else ''}"
    page = atomic_write(out / f"{path.stem}.html", export_html(nb, path.stem))
    png = first_png(nb)
    thumb = atomic_write(out / STATIC / f"{path.stem}.png", thumbnail(png)) if png else None
    return RenderedNotebook(path.stem, path, page, title, summary, thumb,
                            time.perf_counter() - t0, error)


def render_site(notebooks: str | os.PathLike = "notebooks", out: str | os.PathLike = "site",
                only: str | None = None, timeout: int = 1800,
                progress: Callable[[str], None] = print) -> list[RenderedNotebook]:
    """Render every notebook of `notebooks` (matching `only`) into the offline site `out`.

    Parameters
    ----------
    notebooks : path
        Folder of jupytext percent scripts.
    out : path
        Site folder (created); keep it outside version control.
    only : str, optional
        Glob on the notebook's stem or file name, e.g. ``"03*"``.
    timeout : int
        Seconds allowed for one cell.
    progress : callable
        Receives one line per step.

    Returns
    -------
    list of RenderedNotebook
        In the order of the index page; ``error`` is set for a notebook that failed.
    """
    paths = find_notebooks(notebooks, only)
    if not paths:
        raise ValueError(f"no notebooks matching {only!r} in {str(notebooks)!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    copy_plotlyjs(out / PLOTLYJS)
    pages = []
    for k, path in enumerate(paths, 1):
        progress(f"[{k}/{len(paths)}] {path.name}: executing ...")
        page = render_notebook(path, out, timeout=timeout)
        verdict = f"FAILED ({page.error})" if page.error else "ok"
        progress(f"[{k}/{len(paths)}] {path.name}: {verdict} in {page.seconds:.1f} s, "
                 f"{page.size / 1e6:.2f} MB")
        pages.append(page)
    # notebooks rendered earlier and not re-rendered now stay listed
    rendered = {p.name for p in pages}
    for path in find_notebooks(notebooks):
        old = out / f"{path.stem}.html"
        if path.stem not in rendered and old.exists():
            title, summary = notebook_summary(read_notebook(path))
            thumb = out / STATIC / f"{path.stem}.png"
            pages.append(RenderedNotebook(path.stem, path, old, title, summary,
                                          thumb if thumb.exists() else None, float("nan")))
    pages.sort(key=lambda p: p.name)
    atomic_write(out / "index.html", index_html(pages, out))
    progress(f"wrote {out / 'index.html'}")
    return pages


__all__ = ["OFFLINE_TEMPLATE", "RenderedNotebook", "export_html", "find_notebooks", "first_png",
           "index_html", "notebook_summary", "render_notebook", "render_site", "thumbnail"]
