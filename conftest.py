"""pytest's hooks for the whole repository (the unit tests and the notebook regression).

The notebooks that nbval runs (``scmpaper.app.nbval_scripts``) take minutes each, so their
cells are marked ``slow`` like every test over 5 s: ``pytest -m "not slow"`` is the inner
loop and leaves them out; a plain ``pytest`` runs them. The hook lives here, at the root,
so that it applies however the notebooks are named on the command line.

The notebooks' kernels inherit this process's environment, pinned at start-up to the code
paths that the stored outputs were executed on, every CPU's (``scmpaper._arithmetic``):
without it, a long evolutionary run on another CPU can end elsewhere.
"""

from __future__ import annotations

import pytest
from nbval.plugin import IPyNbCell

from scmpaper._arithmetic import pin


def pytest_configure(config: pytest.Config) -> None:
    """Pin the environment the notebooks' kernels (and every child process) start in."""
    pin()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark every notebook cell that nbval collected ``slow``."""
    for item in items:
        if isinstance(item, IPyNbCell):
            item.add_marker(pytest.mark.slow)
