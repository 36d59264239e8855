"""Small, documented result files under ``data/``.

A result file is a CSV table (one row per Pareto cell: design parameters, then
objectives) preceded by ``# key: value`` header lines that record what produced
it: the problem, the grid and refinement, the package version and the date.
Files are written atomically (a temporary file in the same folder, then
``os.replace``), so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__


def save_table(path: str | os.PathLike, columns: Sequence[str], values: np.ndarray,
               meta: Mapping[str, Any], *, digits: int = 7) -> Path:
    """Write `values` (m, len(columns)) with a metadata header to `path`, atomically.

    Parameters
    ----------
    path : path-like
        Target file; its folder is created if needed.
    columns : sequence of str
        Column names.
    values : ndarray, shape (m, len(columns))
    meta : mapping
        Header entries; values are stored as JSON. ``scmpaper_version`` is added.
    digits : int
        Significant digits written (cell centres and objective values: 7 digits
        are far finer than the grid resolution).
    """
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != len(columns):
        raise ValueError(f"values must have shape (m, {len(columns)}); got {values.shape}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = {"scmpaper_version": __version__, **meta}
    lines = [f"# {key}: {json.dumps(val)}" for key, val in header.items()]
    lines.append(",".join(columns))
    lines += [",".join(f"{v:.{digits}g}" for v in row) for row in values]
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write("\n".join(lines) + "\n")
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; a data file is for everyone to read
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path


def load_table(path: str | os.PathLike) -> tuple[dict[str, Any], list[str], np.ndarray]:
    """Read a file written by :func:`save_table`: (meta, columns, values)."""
    meta: dict[str, Any] = {}
    with open(path) as fh:
        line = fh.readline()
        while line.startswith("# "):
            key, _, val = line[2:].partition(": ")
            meta[key] = json.loads(val)
            line = fh.readline()
        columns = line.strip().split(",")
        values = np.loadtxt(fh, delimiter=",", ndmin=2)
    return meta, columns, values.reshape(-1, len(columns))
