"""Progress of a long computation, for the terminal of a book build.

A notebook cell that runs for minutes (the evolutionary runs of notebook 04) prints nothing
to the terminal of ``scmpaper render``: its kernel's output goes into the notebook. Such a
computation calls :func:`report` with one line per step it finishes; when the environment
variable ``SCMPAPER_PROGRESS`` names a file (the book build sets it for its kernels, see
:mod:`scmpaper.app.sphinx_ext`), the line is appended there and the build prints it as it
comes. Elsewhere (a live kernel, the nbval regression) :func:`report` does nothing, so the
notebook's output is the same with or without it.
"""

from __future__ import annotations

import os

ENV = "SCMPAPER_PROGRESS"


def report(line: str) -> None:
    """Append `line` to the progress file of a book build, if one is set up; else nothing.

    Parameters
    ----------
    line : str
        One line of progress, e.g. ``"nsga2, seed 3, budget 157001: done in 14.2 s"``.
    """
    path = os.environ.get(ENV)
    if not path:
        return
    with open(path, "a", encoding="utf-8") as f:  # one short append: whole lines
        f.write(line.replace("\n", " ") + "\n")


__all__ = ["ENV", "report"]
