"""What a book build did: each notebook read, executed or taken from the cache.

:class:`BuildReport` is filled by the book's Sphinx extension
(:mod:`scmpaper.app.sphinx_ext`) as the build goes, and returned by
:func:`scmpaper.app.book.build_book`, which writes it as ``report.json``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field


@dataclass
class NotebookRun:
    """What the build did with one notebook.

    Attributes
    ----------
    docname : str
        Sphinx document name, e.g. ``"notebooks/03_pid_oscillator"``.
    status : str
        ``"executed"`` (run in this build), ``"cached"`` (outputs from jupyter-cache) or
        ``"failed"`` (executed in this build, with an error; the page shows the partial
        notebook).
    seconds : float
        Execution time: of this build's run, or of the run the cache recorded.
    error : str or None
        Exception name of a failed execution.
    """

    docname: str
    status: str
    seconds: float
    error: str | None = None

    @property
    def name(self) -> str:
        """The notebook's file stem, e.g. ``"03_pid_oscillator"``."""
        return self.docname.rpartition("/")[2]


@dataclass
class BuildReport:
    """The notebooks one build read, in reading order, and how long the build took.

    Attributes
    ----------
    notebooks : list of NotebookRun
        Every notebook (re)read in this build; a notebook Sphinx did not read (its page
        was up to date) is not listed.
    seconds : float
        Wall time from the start of reading to the end of the build.
    warnings : list of str
        Sphinx's warnings of this build (filled in by :func:`scmpaper.app.book.build_book`).
    """

    notebooks: list[NotebookRun] = field(default_factory=list)
    seconds: float = 0.0
    warnings: list[str] = field(default_factory=list)

    @property
    def executed(self) -> list[str]:
        """Names of the notebooks executed in this build (failed ones included)."""
        return [r.name for r in self.notebooks if r.status in ("executed", "failed")]

    @property
    def failed(self) -> list[str]:
        """Names of the notebooks whose execution failed."""
        return [r.name for r in self.notebooks if r.status == "failed"]

    def to_json(self) -> str:
        """The report as JSON (what ``scmpaper render`` writes beside the build)."""
        return json.dumps({"seconds": round(self.seconds, 2),
                           "notebooks": [asdict(r) for r in self.notebooks],
                           "warnings": self.warnings}, indent=1)


__all__ = ["BuildReport", "NotebookRun"]
