"""pytest's hooks for the whole repository (the unit tests and the notebook regression).

The notebooks that nbval runs (``scmpaper.app.nbval_scripts``) take minutes each, so their
cells are marked ``slow`` like every test over 5 s: ``pytest -m "not slow"`` is the inner
loop and leaves them out; a plain ``pytest`` runs them. The hook lives here, at the root,
so that it applies however the notebooks are named on the command line.
"""

from __future__ import annotations

import pytest
from nbval.plugin import IPyNbCell


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark every notebook cell that nbval collected ``slow``."""
    for item in items:
        if isinstance(item, IPyNbCell):
            item.add_marker(pytest.mark.slow)
