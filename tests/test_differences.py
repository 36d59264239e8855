"""The book's page "Differences from the paper": every printed number, nothing cited outside.

The paper's printed numbers live in :mod:`scmpaper.paper.printed`; the page must show each
of them beside ours. The repository must not cite or link a file outside itself: every
document it names is one of its own files, every link in the reader's text reaches one of
its files, and no relative path climbs out of it.
"""

from __future__ import annotations

import re
import subprocess
import tempfile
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


TEXT = (".py", ".md", ".toml", ".txt", ".ipynb", ".cfg", ".js", ".css")
READER = (".md", ".ipynb")  # and the notebooks' percent scripts


def test_nothing_cites_a_file_outside_the_repository():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    own = {Path(name).name for name in files}
    # what lies beside the checkout: no absolute path may reach into it (unless the checkout
    # sits in the system's temporary folder, where the examples' outputs go too, or at /)
    shared_parent = ROOT.parent in (Path(tempfile.gettempdir()).resolve(), Path(ROOT.anchor))
    beside = [] if shared_parent else [
        f"{ROOT.parent / p.name}" for p in ROOT.parent.iterdir() if p.name != ROOT.name]
    offenders = []
    for name in files:
        path = ROOT / name
        if path.is_symlink() or path.suffix not in TEXT:
            continue
        text = path.read_text(errors="replace")
        # a document named by its file name is one of ours (notes kept beside the checkout
        # are not)
        offenders += [(name, doc) for doc in re.findall(r"\b[\w.-]+\.(?:md|pdf|tex)\b", text)
                      if doc not in own]
        # a relative path never climbs above the repository's root
        offenders += [(name, rel) for rel in re.findall(r"(?:\.\./)+[\w.-]+", text)
                      if not (path.parent / rel).resolve().is_relative_to(ROOT)]
        offenders += [(name, far) for far in beside
                      if re.search(re.escape(far) + r"(?![\w.-])", text)]
        # a link in the reader's text reaches one of our files
        if path.suffix in READER or (name.startswith("notebooks/") and path.suffix == ".py"):
            for link in re.findall(r"\]\(([^)#\s]+)", text):
                target = (path.parent / link).resolve()
                if not re.match(r"[a-z]+:", link) and not (target.is_relative_to(ROOT)
                                                           and target.exists()):
                    offenders.append((name, link))
    assert not offenders, f"citing something outside the repository: {offenders}"
