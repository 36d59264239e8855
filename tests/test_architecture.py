"""The layers of the package and the rule between them, read off the import statements.

The layers form a DAG, not a ladder (siblings on one floor do not import each other)::

    app                          everything below
    paper  |  show               problems, evaluation, the two halves
    problems  |  evaluation      the two halves
    control  |  cellmapping      nothing of each other
    bottom: _arithmetic, _backend, _checks, _files, _progress   no layer

and beside ``app`` the module ``testing`` (the tests' oracles and toy problem, which
imports the layers below ``show`` and which nothing of the package imports).

Rules checked on every import statement of every module (lazy imports inside functions
included): a module imports only its own layer, the layers :data:`ALLOWED` for it, and
the bottom modules; the bottom modules import no layer; nothing below ``show`` and
``paper`` imports a plotting library; no module below ``app`` builds imports from strings
(``importlib``, ``__import__``), which would hide an edge from this test (the package
face imports its names lazily, and ``app`` may import every layer, so its API page
imports what it documents by name without hiding a forbidden edge); and the module graph
has no cycle. The paper's printed numbers (:mod:`scmpaper.paper.printed`) are data with
no imports, read by the paper's layer alone: the layers below it know nothing of the
paper. The rules are one function, :func:`violations`, run
on the package and on probes that break each rule once.
"""

from __future__ import annotations

import ast
from collections.abc import Mapping
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "scmpaper"
BOTTOM = {"_arithmetic", "_backend", "_checks", "_files", "_progress"}
#: Which layers each layer may import (besides its own and the bottom modules).
ALLOWED = {
    "cellmapping": set(),
    "control": set(),
    "problems": {"cellmapping", "control"},
    "evaluation": {"cellmapping", "control"},
    "show": {"cellmapping", "control", "problems", "evaluation"},
    "paper": {"cellmapping", "control", "problems", "evaluation"},
    "app": {"cellmapping", "control", "problems", "evaluation", "show", "paper"},
    # the tests' oracles (scmpaper/testing.py, a module): nothing of the package imports it
    "testing": {"cellmapping", "control", "problems", "evaluation"},
}
PLOTTING = ("matplotlib", "plotly", "ipywidgets")
NO_PLOTTING = BOTTOM | {"cellmapping", "control", "problems", "evaluation", "testing"}
FACE = "scmpaper"


def module_name(path: Path, root: Path = PACKAGE) -> str:
    """Dotted name of a file of the package."""
    parts = path.relative_to(root.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(name: str, source: str, is_package: bool, modules: set[str]) -> list[str]:
    """Absolute names a module imports; ``from x import y`` gives ``x.y`` when that is a module."""
    package = name if is_package else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            subs = [f"{mod}.{a.name}" for a in node.names
                    if f"{mod}.{a.name}" in modules or mod == FACE]
            out += subs or [mod]
    return out


def dynamic_imports(source: str) -> list[str]:
    """Calls that import from a string: ``importlib.*``, ``__import__``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
            found += [n for n in names if n.split(".")[0] == "importlib"]
        elif isinstance(node, ast.Name) and node.id == "__import__":
            found.append("__import__")
    return found


def layer(module: str) -> str | None:
    """The layer (or bottom module) a name of the package belongs to; None for the face."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ALLOWED.keys() | BOTTOM else None


def cycles(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def violations(sources: Mapping[str, tuple[str, bool]]) -> list[str]:
    """Every broken rule, one line each, for modules given as ``name: (source, is_package)``."""
    names = set(sources)
    graph: dict[str, set[str]] = {}
    found = []
    for me, (source, is_package) in sorted(sources.items()):
        mine = layer(me)
        targets = imports(me, source, is_package, names)
        graph[me] = {t for t in targets if t in names and t != me}
        if me != FACE and mine != "app":
            found += [f"{me} imports from a string ({d})" for d in dynamic_imports(source)]
        for target in targets:
            if mine in NO_PLOTTING and target.split(".")[0] in PLOTTING:
                found.append(f"{me} (below show) imports {target}")
            if not target.startswith(FACE) or mine is None:
                continue
            theirs = layer(target)
            if theirs is None:  # the face: only its version string
                if target not in (FACE, f"{FACE}.__version__"):
                    found.append(f"{me} imports the package face: {target}")
                continue
            if mine in BOTTOM and theirs not in BOTTOM:
                found.append(f"{me} (bottom) imports a layer: {target}")
            elif mine not in BOTTOM and theirs not in BOTTOM | {mine} | ALLOWED[mine]:
                found.append(f"{me} ({mine}) may not import {theirs}: {target}")
    found += [f"import cycle: {' -> '.join(c)}" for c in cycles(graph)]
    return found


def package_sources() -> dict[str, tuple[str, bool]]:
    """Every module of the package: its dotted name, source and whether it is a package."""
    return {module_name(p): (p.read_text(), p.name == "__init__.py")
            for p in sorted(PACKAGE.rglob("*.py"))}


def test_the_package_keeps_the_rules():
    assert violations(package_sources()) == []


def test_every_folder_is_a_layer_and_every_loose_module_a_bottom_module():
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and not p.name.startswith("_")}
    assert folders == set(ALLOWED) - {"testing"}, folders
    loose = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    assert loose == BOTTOM | {"testing"}, loose


# ---------------------------------------------------------------- the rules catch probes

def _probe(**modules: str) -> list[str]:
    sources = {"scmpaper": ("", True), "scmpaper.control": ("", True),
               "scmpaper.cellmapping": ("", True), "scmpaper.problems": ("", True),
               "scmpaper.show": ("", True), "scmpaper.app": ("", True),
               "scmpaper._checks": ("", False)}
    sources.update({name.replace("__", "."): (src, False) for name, src in modules.items()})
    return violations(sources)


@pytest.mark.parametrize("modules, expected", [
    ({"scmpaper__control__x": "from ..problems import base"}, "may not import problems"),
    ({"scmpaper__problems__x": "from ..show import views"}, "may not import show"),
    ({"scmpaper__cellmapping__x": "from ..control import plants"}, "may not import control"),
    ({"scmpaper__show__x": "from ..paper import printed"}, "may not import paper"),
    ({"scmpaper___checks": "import plotly"}, "below show"),
    ({"scmpaper___checks": "from .problems import base"}, "(bottom) imports a layer"),
    ({"scmpaper__problems__x": "import matplotlib.pyplot as plt"}, "below show"),
    ({"scmpaper__control__x": "import importlib\nimportlib.import_module('x')"},
     "imports from a string"),
    ({"scmpaper__control__x": "m = __import__('scmpaper.problems')"}, "imports from a string"),
    ({"scmpaper__show__x": "from importlib import import_module"}, "imports from a string"),
    ({"scmpaper__problems__x": "from ..paper import printed"}, "may not import paper"),
    ({"scmpaper__app__a": "from . import b", "scmpaper__app__b": "from . import a"},
     "import cycle"),
    ({"scmpaper__control__x": "from .. import solve"}, "imports the package face"),
])
def test_each_rule_catches_its_probe(modules, expected):
    found = _probe(**modules)
    assert any(expected in line for line in found), found


def test_a_clean_probe_passes():
    assert _probe(scmpaper__problems__x="from ..control import plants\nfrom .. import "
                  "__version__\nimport numpy",
                  scmpaper__app__x="import importlib\nimportlib.import_module('x')") == []


def test_printed_numbers_are_data_only():
    tree = ast.parse((PACKAGE / "paper" / "printed.py").read_text())
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)]
