"""The notebooks: jupytext percent scripts, read and executed in a fresh kernel.

The nbval references (:mod:`scmpaper.app.references`) are executed here; the book
(:mod:`scmpaper.app.book`) is executed by MyST-NB through jupyter-cache, with its kernels
set up by :mod:`scmpaper.app.sphinx_ext`. Both kernels log only errors: ipykernel's
"running over TCP without encryption" warning concerns kernels reachable over a network,
and these run on this machine for the length of one notebook.
"""

from __future__ import annotations

import os
from pathlib import Path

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
