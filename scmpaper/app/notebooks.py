"""The notebooks: jupytext percent scripts, read, executed in a fresh kernel, summarised.

:func:`notebook_summary`, :func:`first_png` and :func:`thumbnail` give the title, the
one-line lead and the thumbnail of a notebook's card on the book's landing page. The nbval
references (:mod:`scmpaper.app.references`) are executed here; the book
(:mod:`scmpaper.app.book`) is executed by MyST-NB through jupyter-cache, with its kernels
set up by :mod:`scmpaper.app.sphinx_ext`. Both kernels log only errors: ipykernel's
"running over TCP without encryption" warning concerns kernels reachable over a network,
and these run on this machine for the length of one notebook.
"""

from __future__ import annotations

import io
import os
import re
from pathlib import Path

#: Width in pixels of a notebook's thumbnail on the book's landing page.
THUMB_WIDTH = 320
#: nbval's marker of a cell whose output legitimately changes from run to run.
IGNORE = "NBVAL_IGNORE_OUTPUT"
#: nbval's cell tag for the same.
IGNORE_TAG = "nbval-ignore-output"


def read_notebook(path: str | os.PathLike):
    """A jupytext percent script (or an .ipynb) as an nbformat notebook.

    Parameters
    ----------
    path : path-like
        The script.

    Returns
    -------
    nbformat.NotebookNode
    """
    import jupytext

    return jupytext.read(str(path))


def is_ignored(cell) -> bool:
    """Whether nbval ignores the output of `cell` (its tag, or the marker comment).

    Parameters
    ----------
    cell : nbformat.NotebookNode
        A notebook cell.

    Returns
    -------
    bool
    """
    if IGNORE_TAG in cell.get("metadata", {}).get("tags", []):
        return True
    return any(line.strip() == f"# {IGNORE}" for line in cell.source.splitlines())


def execute(nb, cwd: str | os.PathLike, *, timeout: int = 1800, kernel_name: str = "python3"):
    """Execute `nb` in place in a fresh kernel whose working directory is `cwd`.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    cwd : path-like
        Working directory of the kernel (the notebook's folder).
    timeout : int
        Seconds allowed for one cell.
    kernel_name : str
        Jupyter kernel.

    Returns
    -------
    nbformat.NotebookNode
        `nb`, executed.
    """
    from nbclient import NotebookClient

    client = NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(Path(cwd))}},
                            extra_arguments=["--IPKernelApp.log_level=ERROR"])
    client.execute()
    return nb


def notebook_summary(nb) -> tuple[str, str]:
    """Title (first markdown heading) and summary (first paragraph after it) of a notebook.

    A leading ``*In one line:*`` marker of that paragraph is dropped from the summary and
    the summary starts with a capital letter.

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
    summary = re.sub(r"^\*In one line:\*\s*", "", summary)
    return title, summary[:1].upper() + summary[1:]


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
    import base64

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
