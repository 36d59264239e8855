"""The notebooks: jupytext percent scripts, read and executed in a fresh kernel.

One executor serves both users of executed notebooks: the nbval references
(:mod:`scmpaper.app.references`) and the rendered book (:mod:`scmpaper.app.book`). For the
book, the kernel is set up to write static HTML (``static_html=True``): it runs
:func:`scmpaper.show.views.use_static_renderer` before the first cell and has
``SCMPAPER_RENDER=html`` in its environment, so the same notebook code that shows a widget
live writes HTML there.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..show.views import ENV_RENDER

#: nbval's marker of a cell whose output legitimately changes from run to run.
IGNORE = "NBVAL_IGNORE_OUTPUT"
#: nbval's cell tag for the same.
IGNORE_TAG = "nbval-ignore-output"

_KERNEL_SETUP = "import scmpaper.show.views as _scmv; _scmv.use_static_renderer(); del _scmv"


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


def execute(nb, cwd: str | os.PathLike, *, static_html: bool = False, timeout: int = 1800,
            kernel_name: str = "python3"):
    """Execute `nb` in place in a fresh kernel whose working directory is `cwd`.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    cwd : path-like
        Working directory of the kernel (the notebook's folder).
    static_html : bool
        Set the kernel up to write static HTML (for the book).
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

    extra = [f"--IPKernelApp.exec_lines={_KERNEL_SETUP}"] if static_html else []
    client = NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(Path(cwd))}},
                            extra_arguments=extra)
    old = os.environ.get(ENV_RENDER)
    if static_html:
        os.environ[ENV_RENDER] = "html"  # inherited by the kernel process
    try:
        client.execute()
    finally:
        if static_html:
            if old is None:
                os.environ.pop(ENV_RENDER, None)
            else:
                os.environ[ENV_RENDER] = old
    return nb
