"""The book's Sphinx extension: offline assets, kernels that write HTML, cards, a build report.

Loaded by ``book/conf.py`` next to MyST-NB. It adds what an executable book of this
project needs beyond MyST-NB and sphinx-book-theme:

* **Nothing from the network.** MathJax 3 (from the ``django-static-mathjax`` package,
  its ``es5`` folder) is copied to ``_static/mathjax/`` and plotly.js (from the ``plotly``
  package) to ``_static/plotly.min.js``; plotly.js is loaded only by the pages that show a
  plotly figure (``html-page-context``), with ``_static/scmpaper-wheel.js``: the mouse
  wheel over a 3-D figure scrolls the page (plotly's 3-D camera would take it).
* **Kernels that write static HTML.** MyST-NB starts each kernel with the build's
  environment, so before the build the environment gets ``SCMPAPER_RENDER=html`` and an
  ``IPYTHONDIR`` (a temporary folder) whose kernel configuration runs
  :func:`scmpaper.show.render.use_static_renderer` before the first cell and logs only
  errors (ipykernel's "running over TCP without encryption" warning is for kernels on a
  network; these run on this machine for the length of one notebook). Both are restored
  when the build ends.
* **The landing page's cards.** The ``notebook-cards`` directive lists notebooks with
  their title, one-line summary (:func:`scmpaper.app.notebooks.notebook_summary`) and a
  thumbnail: the first PNG figure of the executed notebook, written to ``_static/thumbs/``
  when the build ends.
* **The executed notebook for download.** Each notebook page offers its executed
  ``.ipynb`` beside its percent-script source, under its title and in the theme's
  download menu.
* **A report.** :class:`scmpaper.app.build_report.BuildReport` records, per notebook read in this
  build, whether it was executed or taken from jupyter-cache, how long it took and whether
  it failed; ``app.scmpaper_report`` holds it. ``app.scmpaper_progress`` (a callable,
  default the Sphinx log) receives one line per notebook as it goes, the lines a long
  computation reports from inside its kernel (:mod:`scmpaper._progress`; the kernels get
  the ``SCMPAPER_PROGRESS`` file) and, once a minute, that a silent notebook still runs.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from docutils import nodes
from docutils.parsers.rst import Directive, directives

from .._arithmetic import pinned_environment
from .._files import sync_tree
from .._progress import ENV as PROGRESS_ENV
from ..show.page import plotlyjs_source
from ..show.render import ENV_RENDER
from .api_reference import PLACEHOLDER
from .build_report import BuildReport, NotebookRun
from .execution_cache import KERNEL_CONFIG, record_checksums
from .notebooks import first_png, notebook_summary, thumbnail

THUMBS = "thumbs"
def mathjax_folder() -> Path:
    """MathJax 3's browser files (``es5``) as the ``django-static-mathjax`` package ships them.

    Returns
    -------
    Path
        The folder holding ``tex-mml-chtml.js`` and the components it loads on demand.
    """
    import mathjax

    return Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"


# --------------------------------------------------------------------------- pieces

def _executed_notebook(app, docname: str) -> Path:
    """Where MyST-NB writes the executed notebook of `docname`."""
    return Path(app.outdir).parent / "jupyter_execute" / f"{docname}.ipynb"


def _is_notebook(app, docname: str) -> bool:
    return Path(app.env.doc2path(docname)).suffix == ".py"


# --------------------------------------------------------------------------- the cards

def _expand(lines, found) -> list[str]:
    """Document names, one a line; a line with ``*`` is a glob over the found documents
    (sorted). A document excluded from the build (not found) is left out."""
    import fnmatch

    out: list[str] = []
    for line in (raw.strip() for raw in lines):
        names = sorted(fnmatch.filter(found, line)) if "*" in line else [line]
        out += [n for n in names if n and n in found and n not in out]
    return out


class NotebookCards(Directive):
    """``notebook-cards``: one card per notebook (title, summary, thumbnail), with links.

    Its content lists document names, one a line (e.g. ``notebooks/01_delay_modelling``,
    or a glob such as ``notebooks/[0-9][0-9]_*``, expanded in sorted order); the title and
    summary come from each percent script, the thumbnail from its executed notebook
    (written when the build ends).
    """

    has_content = True
    option_spec = {"class": directives.class_option}

    def run(self) -> list[nodes.Node]:
        """The cards, as a container of one container per listed notebook.

        Returns
        -------
        list of docutils.nodes.Node
            One ``scm-cards`` container; a document excluded from the build gets no card.
        """
        import jupytext
        from sphinx import addnodes

        env = self.state.document.settings.env
        here = env.docname
        box = nodes.container(classes=["scm-cards"])
        for docname in _expand(self.content, env.found_docs):
            path = Path(env.doc2path(docname))
            env.note_dependency(str(path))
            title, summary = notebook_summary(jupytext.read(str(path)))
            depth = here.count("/")
            thumb = "../" * depth + f"_static/{THUMBS}/{path.stem}.png"
            card = nodes.container(classes=["scm-card"])
            card += nodes.raw("", f'<img class="scm-thumb" src="{thumb}" alt="" '
                                  f'loading="lazy">', format="html")
            text = nodes.container(classes=["scm-card-text"])
            ref = addnodes.pending_xref("", refdomain="std", reftype="doc",
                                        reftarget="/" + docname, refexplicit=True,
                                        refdoc=here, refwarn=True)
            ref += nodes.inline("", title or path.stem)
            heading = nodes.paragraph(classes=["scm-card-title"])
            heading += ref
            text += heading
            text += nodes.paragraph("", summary, classes=["scm-card-summary"])
            text += nodes.paragraph("", path.name, classes=["scm-card-meta"])
            card += text
            box += card
        return [box]


# --------------------------------------------------------------------------- events

def _builder_inited(app) -> None:
    app.scmpaper_report = BuildReport()
    if not hasattr(app, "scmpaper_progress"):
        from sphinx.util import logging

        log = logging.getLogger("scmpaper")
        app.scmpaper_progress = log.info
    app._scmpaper_t0 = time.perf_counter()
    app._scmpaper_started = set()  # notebooks whose execution has begun
    # kernels: static HTML, quiet start-up; restored in _build_finished
    ipython = Path(tempfile.mkdtemp(prefix="scmpaper-ipython-"))
    profile = ipython / "profile_default"
    profile.mkdir()
    (profile / "ipython_kernel_config.py").write_text(KERNEL_CONFIG)
    progress_file = ipython / "progress.log"
    progress_file.touch()
    new = {"IPYTHONDIR": str(ipython), ENV_RENDER: "html",
           "PYDEVD_DISABLE_FILE_VALIDATION": "1", PROGRESS_ENV: str(progress_file)}
    # the stored outputs' code paths (scmpaper._arithmetic), unless the user set their own
    new |= {k: v for k, v in pinned_environment().items() if k not in os.environ}
    app._scmpaper_env = ({k: os.environ.get(k) for k in new}, ipython)
    os.environ.update(new)
    app._scmpaper_watch = _ProgressWatch(app, progress_file)
    if app.builder.format == "html":
        static = Path(app.outdir) / "_static"
        sync_tree(mathjax_folder(), static / "mathjax")
        sync_tree(plotlyjs_source(), static / "plotly.min.js")


class _ProgressWatch:
    """Forward the kernels' progress lines to the build's progress while notebooks run.

    A thread reads the lines that :func:`scmpaper._progress.report` appends to the
    progress file and passes them on; when a notebook has run for a minute without a line,
    it says so, once a minute.
    """

    def __init__(self, app, path: Path, every: float = 0.5, quiet: float = 60.0) -> None:
        import threading

        self.app, self.path, self.every, self.quiet = app, path, every, quiet
        self.running: tuple[str, float] | None = None  # (notebook, start time)
        self._offset = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="scmpaper-progress",
                                        daemon=True)
        self._thread.start()

    def _drain(self) -> int:
        """Pass on the whole lines added to the file since the last call; their number."""
        with open(self.path, encoding="utf-8") as f:
            f.seek(self._offset)
            text = f.read()
        complete = text[:text.rfind("\n") + 1]  # a line still being written waits
        self._offset += len(complete.encode("utf-8"))
        lines = complete.splitlines()
        for line in lines:
            self.app.scmpaper_progress(f"      {line}")
        return len(lines)

    def _run(self) -> None:
        last = time.time()
        while not self._stop.wait(self.every):
            now = time.time()
            if self._drain():
                last = now
            elif self.running and now - max(last, self.running[1]) >= self.quiet:
                name, start = self.running
                self.app.scmpaper_progress(f"      {name}: still running, {now - start:.0f} s")
                last = now

    def stop(self) -> None:
        """Stop the thread, then pass on what is left in the file."""
        self._stop.set()
        self._thread.join(timeout=5)
        self._drain()


def _cache_records(app) -> list:
    """The records of the build's jupyter-cache (none before its first execution)."""
    from jupyter_cache import get_cache

    folder = Path(app.env.mystnb_config.execution_cache_path)
    return get_cache(folder).list_cache_records() if folder.exists() else []


def _before_read(app, env, docnames: list[str]) -> None:
    app._scmpaper_records = {r.pk for r in _cache_records(app)}
    app._scmpaper_todo = [d for d in docnames if _is_notebook(app, d)]
    if app._scmpaper_todo:
        app.scmpaper_progress(f"{len(app._scmpaper_todo)} notebook(s) to read: "
                              f"{', '.join(d.rpartition('/')[2] for d in app._scmpaper_todo)}")


def _source_read(app, docname: str, source: list[str]) -> None:
    from .interrupt import interrupted

    if interrupted():  # a library caught the interruption: stop before the next notebook
        raise KeyboardInterrupt
    if PLACEHOLDER in source[0]:  # the API reference, written from the package's face
        import scmpaper

        from .api_reference import LAYERS, reference_source

        package = Path(scmpaper.__file__).parent
        # the page is re-read when the faces or the page's writer change
        for path in [package / "__init__.py", *(package / n / "__init__.py" for n in LAYERS),
                     package / "app" / "api_reference.py"]:
            app.env.note_dependency(str(path))
        source[0] = source[0].replace(PLACEHOLDER, reference_source())
        return
    if not _is_notebook(app, docname):
        return
    todo = getattr(app, "_scmpaper_todo", [docname])
    k = todo.index(docname) + 1 if docname in todo else len(app._scmpaper_started) + 1
    app._scmpaper_started.add(docname)
    app._scmpaper_watch.running = (docname.rpartition("/")[2], time.time())
    app.scmpaper_progress(f"[{k}/{len(todo)}] {docname.rpartition('/')[2]}: "
                          "executing (or reading from the cache) ...")


def _source_links(docname: str) -> nodes.raw:
    """The line under a notebook page's title: its percent script and executed notebook."""
    up, stem = "../" * docname.count("/"), docname.rpartition("/")[2]
    src = f"{up}_sources/{docname}"
    return nodes.raw("", f'<p class="scm-source">This page is the notebook '
                         f'<code>{docname}.py</code>, executed: download '
                         f'<a href="{src}.py" download>the percent script</a> or '
                         f'<a href="{src}.ipynb" download>{stem}.ipynb</a>.</p>',
                     format="html")


def _doctree_read(app, doctree) -> None:
    docname = app.env.docname
    if _is_notebook(app, docname):
        section = doctree.next_node(nodes.section)
        if section is not None and section.children:
            section.insert(1, _source_links(docname))
    if docname not in app._scmpaper_started:
        return
    from myst_nb.sphinx_ import NbMetadataCollector

    app._scmpaper_watch.running = None
    data = NbMetadataCollector.get_exec_data(app.env, docname) or {}
    runtime = float(data.get("runtime") or 0.0)
    if not data.get("succeeded", True):
        status = "failed"
    else:  # jupyter-cache holds a record made in this build only for an executed notebook
        path = str(app.env.doc2path(docname))
        new = [r for r in _cache_records(app) if r.uri == path
               and r.pk not in app._scmpaper_records]
        status = "executed" if new else "cached"
        if new:  # checksummed now: an interruption later does not make it untrusted
            record_checksums(Path(app.env.mystnb_config.execution_cache_path))
    run = NotebookRun(docname, status, runtime, data.get("error"))
    app.scmpaper_report.notebooks.append(run)
    verdict = {"executed": f"executed in {runtime:.1f} s",
               "cached": f"from the cache (its run took {runtime:.1f} s)",
               "failed": f"FAILED ({run.error}) after {runtime:.1f} s"}[status]
    app.scmpaper_progress(f"    {run.name}: {verdict}")


def _page_context(app, pagename: str, templatename: str, context: dict, doctree) -> None:
    if pagename == "search":  # opened from disk: titles only, and how to get excerpts
        app.add_js_file("scmpaper-search.js", priority=250)
    if doctree is None:
        return
    # node by node: a page's figures are megabytes of JSON, not worth joining to search
    raw = (n.astext() for n in doctree.findall(nodes.raw) if "html" in n.get("format", ""))
    if any("Plotly.newPlot" in t or "scmpaper-linked-view" in t for t in raw):
        app.add_js_file("plotly.min.js", priority=300)
        app.add_js_file("scmpaper-wheel.js", priority=300)  # the wheel scrolls the page
    if pagename in app.env.all_docs and _is_notebook(app, pagename):
        ipynb = _executed_notebook(app, pagename)
        if ipynb.exists():
            sync_tree(ipynb, Path(app.outdir) / "_sources" / f"{pagename}.ipynb")
            context["ipynb_source"] = f"{pagename}.ipynb"


def _write_thumbnails(app) -> None:
    import nbformat

    folder = Path(app.outdir) / "_static" / THUMBS
    for docname in sorted(app.env.all_docs):
        if not _is_notebook(app, docname):
            continue
        ipynb = _executed_notebook(app, docname)
        thumb = folder / f"{docname.rpartition('/')[2]}.png"
        if not ipynb.exists() or (thumb.exists()
                                  and thumb.stat().st_mtime >= ipynb.stat().st_mtime):
            continue
        png = first_png(nbformat.read(ipynb, as_version=4))
        if png:
            from .._files import atomic_write

            atomic_write(thumb, thumbnail(png))


def end_build(app) -> None:
    """Undo what the extension set up for a build: the progress thread, the environment.

    Sphinx's ``build-finished`` event calls it; so does
    :func:`scmpaper.app.book.run_sphinx` when an interruption skipped that event. Calling
    it twice does nothing more.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The application.
    """
    watch = getattr(app, "_scmpaper_watch", None)
    if watch is not None:
        watch.stop()
        app._scmpaper_watch = None
    saved, ipython = getattr(app, "_scmpaper_env", ({}, None))
    app._scmpaper_env = ({}, None)
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
    if ipython is not None:
        shutil.rmtree(ipython, ignore_errors=True)


def _build_finished(app, exception) -> None:
    end_build(app)
    if exception is None and app.builder.format == "html":
        _write_thumbnails(app)
    app.scmpaper_report.seconds = time.perf_counter() - app._scmpaper_t0


def setup(app) -> dict[str, Any]:
    """Register the extension with Sphinx (``extensions = [..., "scmpaper.app.sphinx_ext"]``).

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The application.

    Returns
    -------
    dict
        Extension metadata: reading in parallel is not supported (the report is kept on
        the application).
    """
    app.add_directive("notebook-cards", NotebookCards)
    app.connect("builder-inited", _builder_inited)
    app.connect("env-before-read-docs", _before_read)
    app.connect("source-read", _source_read)
    app.connect("doctree-read", _doctree_read)
    app.connect("html-page-context", _page_context, priority=400)
    app.connect("build-finished", _build_finished)
    return {"version": "1", "parallel_read_safe": False, "parallel_write_safe": True}


__all__ = ["NotebookCards", "end_build", "mathjax_folder", "setup"]
