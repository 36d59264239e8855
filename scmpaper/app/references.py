"""Notebook regression: executed reference notebooks for nbval, kept from the percent scripts.

The notebooks are versioned as jupytext percent scripts (``notebooks/NN_name.py``).
nbval collects only ``.ipynb`` files and compares a fresh run with stored outputs,
so each script has an executed reference, ``notebooks/reference/NN_name.ipynb``,
produced by :func:`build_reference` (``scmpaper references``). A reference keeps
exactly what nbval compares: the text outputs of the cells. PNG images (which
nbval skips) are dropped to keep the files small, and so are the outputs of cells
marked ``# NBVAL_IGNORE_OUTPUT`` (timings, interactive views).

:func:`source_mismatches` tells whether a reference's code still matches its
script; a test fails when it does not, so a reference cannot silently go stale.
"""

from __future__ import annotations

import difflib
import time
from collections.abc import Callable
from pathlib import Path

from .._arithmetic import pinned
from .._files import atomic_write
from .notebooks import execute, is_ignored, read_notebook

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
REFERENCES = NOTEBOOKS / "reference"


def scripts(notebooks: Path = NOTEBOOKS, only: str | None = None) -> list[Path]:
    """The percent scripts ``NN_*.py`` of `notebooks`, sorted, optionally filtered by a glob.

    Parameters
    ----------
    notebooks : Path
        Folder of the percent scripts (default: the repository's ``notebooks/``).
    only : str, optional
        Glob on the file name, ``.py`` appended if missing, e.g. ``"03*"``; all
        ``NN_*.py`` scripts if None. Only names starting with two digits are kept.

    Returns
    -------
    list of Path
    """
    found = sorted(notebooks.glob(only + ".py" if only and not only.endswith(".py") else
                                  only or "[0-9][0-9]_*.py"))
    return [p for p in found if p.name[:2].isdigit()]


def reference_for(script: Path, references: Path = REFERENCES) -> Path:
    """Path of the reference notebook of `script`.

    Parameters
    ----------
    script : Path
        A percent script ``NN_name.py``.
    references : Path
        Folder of the references (default: ``notebooks/reference/``).

    Returns
    -------
    Path
        ``references / "NN_name.ipynb"`` (which need not exist).
    """
    return references / (script.stem + ".ipynb")


def strip_for_reference(nb):
    """Drop what nbval does not compare: PNG data, ignored cells' outputs, run metadata.

    The saved widget state (the live linked views, megabytes each) goes too, and the cell
    ids are renumbered ``cell-000``, ``cell-001``, ... so that they are stable.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An executed notebook; modified in place.

    Returns
    -------
    nbformat.NotebookNode
        `nb` itself.
    """
    nb.metadata.pop("widgets", None)
    for i, cell in enumerate(nb.cells):
        cell.id = f"cell-{i:03d}"  # stable ids: a refreshed reference diffs only where it moved
        cell.metadata.pop("execution", None)
        if cell.cell_type != "code":
            continue
        if is_ignored(cell):
            cell.outputs = []
            continue
        for out in cell.outputs:
            data = out.get("data", {})
            for key in ("image/png", "image/jpeg"):
                data.pop(key, None)
    return nb


def build_reference(script: Path, references: Path = REFERENCES, timeout: int = 1800) -> Path:
    """Execute `script` in a fresh kernel (cwd = its folder) and write its reference, atomically.

    The kernel starts in :func:`scmpaper._arithmetic.pinned_environment` (a variable
    already set keeps its value), as the notebook regression's kernels do; this process's
    environment is as it was afterwards.

    Parameters
    ----------
    script : Path
        A percent script ``NN_name.py``.
    references : Path
        Folder of the references.
    timeout : int
        Seconds allowed for one cell.

    Returns
    -------
    Path
        The reference written, see :func:`reference_for`.
    """
    import nbformat

    from .interrupt import in_thread

    nb = read_notebook(script)
    nb.metadata.pop("jupytext", None)
    with pinned():  # the kernel takes the code paths of every CPU (scmpaper._arithmetic)
        in_thread(execute, nb, script.parent, timeout=timeout)  # Ctrl-C stays the command's
    strip_for_reference(nb)
    text = nbformat.writes(nb)
    return atomic_write(reference_for(script, references),
                        text if text.endswith("\n") else text + "\n")


def build_references(only: str | None = None, progress: Callable[[str], None] = print,
                     notebooks: Path = NOTEBOOKS, references: Path = REFERENCES,
                     done: list[Path] | None = None) -> list[Path]:
    """Refresh the references of all scripts (or those matching `only`), reporting each time.

    Parameters
    ----------
    only : str, optional
        Glob on the script names, as in :func:`scripts`; all scripts if None.
    progress : callable
        Receives one line before and one after each script.
    notebooks : Path
        Folder of the percent scripts.
    references : Path
        Folder of the references.
    done : list, optional
        Receives each reference as it is written, so that a caller interrupted half way
        knows which were (each is written whole, :func:`build_reference`).

    Returns
    -------
    list of Path
        The references written, in script order; empty when no script matches.
    """
    done = [] if done is None else done
    for script in scripts(notebooks, only):
        start = time.perf_counter()
        progress(f"executing {script.name} ...")
        done.append(build_reference(script, references))
        progress(f"  wrote {done[-1].relative_to(notebooks.parent)} "
                 f"in {time.perf_counter() - start:.1f} s")
    return done


def source_mismatches(script: Path, reference: Path) -> list[str]:
    """Differences between the code cells of `script` and of its reference notebook.

    Parameters
    ----------
    script : Path
        A percent script.
    reference : Path
        Its reference notebook, e.g. ``reference_for(script)``.

    Returns
    -------
    list of str
        One message per difference (a missing reference, a different number of code cells,
        each code cell whose source differs, as a unified diff from the reference's code to
        the script's); empty when they match.
    """
    import nbformat

    if not reference.exists():
        return [f"{reference} does not exist"]
    ours = [c.source for c in read_notebook(script).cells if c.cell_type == "code"]
    ref = [c.source for c in nbformat.read(reference, as_version=4).cells
           if c.cell_type == "code"]
    problems = []
    if len(ours) != len(ref):
        problems.append(f"{len(ours)} code cells in {script.name}, {len(ref)} in the reference")
    for i, (a, b) in enumerate(zip(ours, ref, strict=False)):
        if a != b:
            diff = difflib.unified_diff(b.splitlines(), a.splitlines(), "reference", "script",
                                        lineterm="")
            problems.append(f"code cell {i} differs:\n" + "\n".join(diff))
    return problems
