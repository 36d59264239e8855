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

import os
import time
from collections.abc import Callable
from pathlib import Path

IGNORE = "NBVAL_IGNORE_OUTPUT"
ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
REFERENCES = NOTEBOOKS / "reference"


def scripts(notebooks: Path = NOTEBOOKS, only: str | None = None) -> list[Path]:
    """The percent scripts ``NN_*.py`` of `notebooks`, sorted, optionally filtered by a glob."""
    found = sorted(notebooks.glob(only + ".py" if only and not only.endswith(".py") else
                                  only or "[0-9][0-9]_*.py"))
    return [p for p in found if p.name[:2].isdigit()]


def reference_for(script: Path, references: Path = REFERENCES) -> Path:
    """Path of the reference notebook of `script`."""
    return references / (script.stem + ".ipynb")


def _ignored(cell) -> bool:
    return any(line.strip() == f"# {IGNORE}" for line in cell.source.splitlines())


def strip_for_reference(nb):
    """Drop what nbval does not compare: PNG data, ignored cells' outputs, run metadata.

    The saved widget state (the live linked views, megabytes each) goes too.
    """
    nb.metadata.pop("widgets", None)
    for i, cell in enumerate(nb.cells):
        cell.id = f"cell-{i:03d}"  # stable ids: a refreshed reference diffs only where it moved
        cell.metadata.pop("execution", None)
        if cell.cell_type != "code":
            continue
        if _ignored(cell):
            cell.outputs = []
            continue
        for out in cell.outputs:
            data = out.get("data", {})
            for key in ("image/png", "image/jpeg"):
                data.pop(key, None)
    return nb


def build_reference(script: Path, references: Path = REFERENCES, timeout: int = 1800) -> Path:
    """Execute `script` in a fresh kernel (cwd = its folder) and write its reference, atomically."""
    import jupytext
    import nbformat
    from nbclient import NotebookClient

    nb = jupytext.read(script)
    nb.metadata.pop("jupytext", None)
    NotebookClient(nb, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(script.parent)}}).execute()
    strip_for_reference(nb)
    path = reference_for(script, references)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        nbformat.write(nb, tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def build_references(only: str | None = None, progress: Callable[[str], None] = print,
                     notebooks: Path = NOTEBOOKS, references: Path = REFERENCES) -> list[Path]:
    """Refresh the references of all scripts (or those matching `only`), reporting each time."""
    done = []
    for script in scripts(notebooks, only):
        start = time.perf_counter()
        progress(f"executing {script.name} ...")
        done.append(build_reference(script, references))
        progress(f"  wrote {done[-1].relative_to(notebooks.parent)} "
                 f"in {time.perf_counter() - start:.1f} s")
    return done


def source_mismatches(script: Path, reference: Path) -> list[str]:
    """Differences between the code cells of `script` and of its reference notebook."""
    import jupytext
    import nbformat

    if not reference.exists():
        return [f"{reference} does not exist"]
    ours = [c.source for c in jupytext.read(script).cells if c.cell_type == "code"]
    ref = [c.source for c in nbformat.read(reference, as_version=4).cells
           if c.cell_type == "code"]
    problems = []
    if len(ours) != len(ref):
        problems.append(f"{len(ours)} code cells in {script.name}, {len(ref)} in the reference")
    for i, (a, b) in enumerate(zip(ours, ref, strict=False)):
        if a != b:
            problems.append(f"code cell {i} differs:\n--- script\n{a}\n--- reference\n{b}")
    return problems
