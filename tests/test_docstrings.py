"""Every public function, class and method documents each of its parameters (numpydoc).

In the spirit of python-control's ``tests/docstrings_test.py``: the docstring of every
public callable of the package parses as numpydoc without warnings, and every parameter of
its signature is named in its ``Parameters`` section (for a dataclass, ``Attributes`` will
do; ``a, b : float`` documents both). Private names (a leading underscore) are exempt,
and so are ``self``, ``cls`` and the ``**kwargs`` / ``*args`` collectors when the docstring
mentions them. The doctests of the ``Examples`` sections run in ``test_doctests``.
"""

from __future__ import annotations

import dataclasses
import doctest
import importlib
import inspect
import pkgutil
import warnings

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

import scmpaper


def _modules() -> list:
    return [importlib.import_module(m.name)
            for m in pkgutil.walk_packages(scmpaper.__path__, "scmpaper.")]


MODULES = _modules()


def _public(module) -> list[tuple[str, object]]:
    """The public functions and classes defined in `module` (not re-exported ones)."""
    out = []
    for name, obj in vars(module).items():
        if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        if getattr(obj, "__module__", None) != module.__name__:
            continue
        out.append((f"{module.__name__}.{name}", obj))
        if inspect.isclass(obj):
            for mname, meth in vars(obj).items():
                if mname.startswith("_") or not inspect.isfunction(meth):
                    continue
                out.append((f"{module.__name__}.{name}.{mname}", meth))
    return out


CALLABLES = [item for m in MODULES for item in _public(m)]


def _documented(sections) -> set[str]:
    names = set()
    for section in sections:
        for p in section:
            for part in p.name.split(","):
                names.add(part.strip().lstrip("*"))
    return names


def _needed(obj) -> list[str]:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):  # builtins without a signature
        return []
    names = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls"):
            continue
        names.append(p.name)
    return names


@pytest.mark.parametrize(("name", "obj"), CALLABLES, ids=[n for n, _ in CALLABLES])
def test_parameters_documented(name, obj):
    doc = inspect.getdoc(obj)
    assert doc, f"{name} has no docstring"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a section numpydoc cannot parse is an error
        parsed = ClassDoc(obj, doc=doc) if inspect.isclass(obj) else FunctionDoc(obj, doc=doc)
    sections = [parsed["Parameters"], parsed["Other Parameters"]]
    target = obj
    if inspect.isclass(obj):
        if dataclasses.is_dataclass(obj):
            sections.append(parsed["Attributes"])
        target = obj.__init__ if "__init__" in vars(obj) or dataclasses.is_dataclass(obj) \
            else None
    needed = _needed(target) if target is not None else []
    documented = _documented(sections)
    missing = [p for p in needed if p not in documented]
    assert not missing, f"{name}: parameters {missing} are not documented"
    if target is not None and not inspect.isclass(obj):  # a stale entry misleads as much
        stale = sorted(documented - set(needed))
        assert not stale, f"{name}: documents {stale}, which it does not take"


@pytest.mark.parametrize("module", MODULES, ids=[m.__name__ for m in MODULES])
def test_doctests(module):
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE
                                   | doctest.ELLIPSIS)
    tests = finder.find(module, module.__name__, extraglobs={"np": __import__("numpy")})
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {module.__name__}"


def test_main_functions_have_examples():
    """The functions a user meets first show how they are called."""
    from scmpaper import paper, problems
    from scmpaper.cellmapping import pareto, scm

    for fn in (scm.solve, pareto.nondominated, pareto.dominates, problems.pid_problem,
               paper.pid_oscillator, paper.lqr_foptd):
        assert ">>>" in (fn.__doc__ or ""), f"{fn.__qualname__} has no Examples section"
