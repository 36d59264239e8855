"""The book's page "Differences from the paper": every printed number, nothing cited outside.

The paper's printed numbers live in :mod:`scmpaper.paper.printed`; the page must show each
of them beside ours. The repository must not cite or link a file outside itself: no
mention of the notes that lived beside it (``NOTES.md``), no link out of the book's folder.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from scmpaper.paper import printed

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "book" / "differences.md"


def _numbers(value) -> list[float]:
    if isinstance(value, tuple):
        return [x for v in value for x in _numbers(v)]
    return [float(value)]


def _on_page(text: str) -> set[float]:
    found = set()
    for token in re.findall(r"-?\d[\d,]*\.?\d*", text.replace("−", "-")):
        try:
            found.add(float(token.replace(",", "")))
        except ValueError:
            pass
    return found


def test_every_printed_number_is_on_the_page():
    on_page = _on_page(PAGE.read_text())
    missing = {f"{sect}.{key}": value for sect, table in (("SECT41", printed.SECT41),
                                                        ("SECT42", printed.SECT42))
               for key, value in table.items()
               if not all(x in on_page for x in _numbers(value))}
    assert not missing, f"printed numbers missing from {PAGE.name}: {missing}"


def test_the_page_is_in_the_book():
    assert "differences" in (ROOT / "book" / "index.md").read_text()


def test_nothing_cites_a_file_outside_the_repository():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    offenders = []
    for name in files:
        path = ROOT / name
        if path.is_symlink() or path.suffix not in (".py", ".md", ".toml", ".txt", ".ipynb",
                                                    ".cfg", ".js", ".css"):
            continue
        text = path.read_text(errors="replace")
        if "NOTES.md" in text or re.search(r"\]\((?:\.\./){2,}|/work/shared|\.\./shared/",
                                           text):
            offenders.append(name)
    offenders = [n for n in offenders if n != "tests/test_differences.py"]
    assert not offenders, f"files citing something outside the repository: {offenders}"
