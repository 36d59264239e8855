"""pytest's hooks for the whole repository (the unit tests and the notebook regression).

The notebooks that nbval runs (``scmpaper.app.nbval_scripts``) take minutes each, so their
cells are marked ``slow`` like every test over 5 s: ``pytest -m "not slow"`` is the inner
loop and leaves them out; a plain ``pytest`` runs them. The hooks live here, at the root,
so that they apply however the notebooks are named on the command line.

A notebook's kernel starts in the environment of the code paths its stored outputs were
executed on, every CPU's (``scmpaper._arithmetic``): without it, a long evolutionary run
on another CPU ends elsewhere. Only the kernels: this process and the children of the unit
tests keep one set of paths, so that a test comparing a worker's run with the same run made
here compares like with like.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import nullcontext

import pytest
from nbval.plugin import IPyNbCell

from scmpaper._arithmetic import pinned


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item: pytest.Item) -> Iterator[None]:
    """Set up a notebook's cell (the first starts its kernel) in the pinned environment."""
    with pinned() if isinstance(item, IPyNbCell) else nullcontext():
        yield


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark every notebook cell that nbval collected ``slow``."""
    for item in items:
        if isinstance(item, IPyNbCell):
            item.add_marker(pytest.mark.slow)
