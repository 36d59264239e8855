"""Every notebook has an nbval reference whose code is exactly its percent script's.

If this fails after editing a notebook, refresh the reference on purpose:
``scmpaper references --only NN_name`` (see CONTRIBUTING.md).
"""

import pytest

from scmpaper.app.references import REFERENCES, reference_for, scripts, source_mismatches

SCRIPTS = scripts()


def test_there_are_notebooks():
    assert len(SCRIPTS) >= 3, "expected the notebooks of Sects. 2.1, 4.1 and 4.2"


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_reference_matches_script(script):
    problems = source_mismatches(script, reference_for(script))
    assert not problems, "\n".join(problems)


def test_no_orphan_references():
    names = {s.stem for s in SCRIPTS}
    orphans = [p.name for p in REFERENCES.glob("*.ipynb") if p.stem not in names]
    assert not orphans, f"references without a script: {orphans}"
