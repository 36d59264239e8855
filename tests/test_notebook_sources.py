"""The notebooks as typed: their references, their headers, and nbval on the scripts.

* Every notebook has an nbval reference whose code is exactly its percent script's (a
  unified diff shows where not). nbval runs the scripts themselves against the stored
  outputs (``scmpaper.app.nbval_scripts``), so a stale reference fails there too; this
  test says so in seconds, without executing anything.
* Every script is stored as jupytext writes it, with the kernel JupyterLab starts for
  it, so that opening it with *Open With -> Jupytext Notebook* changes nothing.
* The plugin itself, on a small script in a folder of its own: ``pytest --nbval`` on the
  script passes against its reference, collects the script and not the reference, and
  fails with a unified diff of the output after an edit.

After an intended change to a notebook, refresh its reference on purpose:
``scmpaper references --only NN_name`` (see CONTRIBUTING.md).
"""

import difflib
import os
import re
import subprocess
import sys
import textwrap

import pytest

from scmpaper.app.references import (
    REFERENCES,
    build_reference,
    reference_for,
    scripts,
    source_mismatches,
)

SCRIPTS = scripts()


def test_there_are_notebooks():
    assert len(SCRIPTS) >= 3, "expected the notebooks of Sects. 2.1, 4.1 and 4.2"


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_reference_matches_script(script):
    problems = source_mismatches(script, reference_for(script))
    assert not problems, "\n".join(problems) + (
        f"\n(after an intended change: scmpaper references --only {script.stem})")


def test_a_stale_reference_is_shown_as_a_diff(tmp_path):
    import nbformat

    script = tmp_path / "01_demo.py"
    script.write_text("# %%\nx = 1\nprint(x + 1)\n")
    (tmp_path / "reference").mkdir()
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x = 1\nprint(x)")])
    nbformat.write(nb, tmp_path / "reference" / "01_demo.ipynb")
    (problem,) = source_mismatches(script, reference_for(script, tmp_path / "reference"))
    assert "--- reference" in problem and "+++ script" in problem
    assert "-print(x)" in problem and "+print(x + 1)" in problem


def test_no_orphan_references():
    names = {s.stem for s in SCRIPTS}
    orphans = [p.name for p in REFERENCES.glob("*.ipynb") if p.stem not in names]
    assert not orphans, f"references without a script: {orphans}"


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_the_script_is_stored_as_jupytext_writes_it(script):
    """JupyterLab opens the script unmodified: its text is what jupytext would write back,
    and its kernel is the one JupyterLab starts (same name and display name)."""
    import jupytext
    from jupyter_client.kernelspec import KernelSpecManager

    # the version of jupytext that wrote the file is no part of the notebook
    text = re.sub(r"jupytext_version: .*", "jupytext_version: any", script.read_text())
    nb = jupytext.reads(text, fmt="py:percent")
    again = re.sub(r"jupytext_version: .*", "jupytext_version: any",
                   jupytext.writes(nb, fmt="py:percent"))
    diff = "\n".join(difflib.unified_diff(text.splitlines(), again.splitlines(),
                                          "as stored", "as jupytext writes it",
                                          lineterm="", n=1))
    assert text == again, diff
    spec = KernelSpecManager().get_kernel_spec("python3")
    kernel = nb.metadata["kernelspec"]
    assert (kernel["name"], kernel["display_name"], kernel["language"]) == (
        "python3", spec.display_name, spec.language), kernel


# --------------------------------------------------------------------------- the plugin

SCRIPT = textwrap.dedent('''\
    # %% [markdown]
    # # A tiny notebook

    # %%
    import math
    zeta = 0.5
    m_p = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    print(f"overshoot at zeta = {zeta}: {m_p:.4f}")

    # %% tags=["nbval-ignore-output"]
    import time
    print(time.time())
    ''')


def _pytest(*args, cwd):
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "scmpaper.app.nbval_scripts",
                           "-p", "no:cacheprovider", "--nbval-current-env", *args],
                          cwd=cwd, capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_nbval_runs_the_script_as_typed_and_shows_a_diff_when_an_output_moves(tmp_path):
    folder = tmp_path / "notebooks"
    (folder / "reference").mkdir(parents=True)
    script = folder / "01_tiny.py"
    script.write_text(SCRIPT)
    before = dict(os.environ)
    build_reference(script, folder / "reference")
    assert dict(os.environ) == before  # its kernel ran pinned; this process is as it was
    # the script passes against its stored outputs, and a folder run collects the script,
    # not its reference
    ok = _pytest("--nbval", "notebooks", cwd=tmp_path)
    assert ok.returncode == 0, ok.stdout[-3000:]
    assert "2 passed" in ok.stdout and "reference" not in ok.stdout.split("passed")[0]
    # the reader's edit reaches nbval: the output moved, and the report is a diff
    script.write_text(SCRIPT.replace("zeta = 0.5", "zeta = 0.3"))
    bad = _pytest("--nbval", "notebooks/01_tiny.py", cwd=tmp_path)
    assert bad.returncode == 1, bad.stdout[-3000:]
    assert "--- stored stdout" in bad.stdout and "+++ this run's stdout" in bad.stdout
    assert "-overshoot at zeta = 0.5: 0.1630" in bad.stdout
    assert "+overshoot at zeta = 0.3: 0.3723" in bad.stdout
    assert "scmpaper references --only 01_tiny" in bad.stdout
    assert "this cell's code is not the reference's" in bad.stdout
    # a script that no longer has its reference's cells does not collect, and says why
    script.write_text(SCRIPT + "\n# %%\nprint(1)\n")
    broken = _pytest("--nbval", "notebooks/01_tiny.py", cwd=tmp_path)
    assert broken.returncode != 0
    assert "3 code cells, its reference 2" in broken.stdout + broken.stderr
    # an edit above a cell: its own code is the reference's, and the report names the
    # edited cell instead of blaming the package
    two = SCRIPT.replace("zeta = 0.5\n", "zeta = 0.5\n\n# %%\n")  # zeta in a cell above
    script.write_text(two)
    build_reference(script, folder / "reference")
    script.write_text(two.replace("zeta = 0.5", "zeta = 0.3"))
    above = _pytest("--nbval", "notebooks/01_tiny.py", cwd=tmp_path)
    assert above.returncode == 1, above.stdout[-3000:]
    assert "+overshoot at zeta = 0.3: 0.3723" in above.stdout
    assert "but Cell 0's is not (an edit above this cell)" in above.stdout
