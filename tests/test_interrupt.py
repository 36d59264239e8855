"""Ctrl-C at a random moment (issue 23): exit 130, one line, no partial file, no process left.

``scmpaper solve``, ``solve_blocked`` on a Dask cluster and ``scmpaper render`` run in a
subprocess; a SIGINT comes after a delay drawn by hypothesis. Whatever the moment, the
command ends with status 130 and one line (or 0, if it finished first), leaves no
temporary or half-written file, and no process it started (kernels, workers: their PIDs
are read from ``/proc`` just before the signal) is still running.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from test_cli import VALID, to_toml

from scmpaper.app import interrupt

SCMPAPER = Path(sys.executable).parent / "scmpaper"
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")]
SLOW = settings(max_examples=2, deadline=None, derandomize=True, phases=[Phase.generate],
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


def _interrupt_after(proc: subprocess.Popen, delay: float) -> list[int]:
    """SIGINT `proc` after `delay` seconds; the PIDs of its descendants just before."""
    time.sleep(delay)
    started = interrupt.descendants(proc.pid)
    proc.send_signal(signal.SIGINT)
    return started


def _no_partial_files(folder: Path) -> None:
    assert not [p for p in folder.rglob(".*") if p.is_file()
                and not p.name.startswith(".scmpaper-site")], list(folder.rglob(".*"))


def _assert_ended(pids: list[int]) -> None:
    deadline = time.monotonic() + 10
    while any(interrupt.alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [p for p in pids if interrupt.alive(p)], "processes still running"


def _one_line_130(code: int, err: str) -> None:
    assert code == 130, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "interrupted; " in lines[0], err


def _imports_started(proc: subprocess.Popen) -> None:
    """Wait until the command imports numpy: its first second of work (the problem file).

    Before that, the interpreter itself starts (about 0.15 s on an idle machine): a SIGINT
    then is Python's own (its traceback of ``site`` or of the package's import) and the
    command has done nothing.
    """
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if "_multiarray_umath" in Path(f"/proc/{proc.pid}/maps").read_text():
                return
        except OSError:
            pass
        time.sleep(0.01)


@SLOW
@given(delay=st.floats(0.0, 3.0))
def test_sigint_during_solve(tmp_path_factory, delay):
    """A SIGINT in the first seconds of solve showed a KeyboardInterrupt traceback."""
    tmp = tmp_path_factory.mktemp("solve")
    (tmp / "p.toml").write_text(to_toml(VALID))
    proc = subprocess.Popen([str(SCMPAPER), "solve", str(tmp / "p.toml"), "--out",
                             str(tmp / "o")], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    _imports_started(proc)
    started = _interrupt_after(proc, delay)
    out, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # it finished first
        assert (tmp / "o" / "pareto.csv").is_file()
    else:
        _one_line_130(proc.returncode, err)
    _assert_ended(started)
    if (tmp / "o").exists():
        _no_partial_files(tmp / "o")


BLOCKED = r"""
import signal, sys
from distributed import Client, LocalCluster
from scmpaper.cellmapping.blocked import solve_blocked
from scmpaper.evaluation.testproblems import triangle_problem
p, out = triangle_problem(), sys.argv[1]
with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                  dashboard_address=None) as cluster, Client(cluster) as client:
    print("cluster up", flush=True)
    try:
        solve_blocked(p, p.bounds, (60, 60, 60), client=client, refine=[(2, 2, 2)],
                      min_blocks=40, progress=False, out=out)
        code = 0
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the cluster closes in peace
        print("interrupted", flush=True)
        code = 130
sys.exit(code)
"""


@SLOW
@given(delay=st.floats(0.0, 3.0))
def test_sigint_during_solve_blocked_on_dask(tmp_path_factory, delay):
    tmp = tmp_path_factory.mktemp("blocked")
    proc = subprocess.Popen([sys.executable, "-c", BLOCKED, str(tmp / "r.json")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "cluster up"
    started = _interrupt_after(proc, delay)
    assert started, "the cluster's workers should be running"
    out, err = proc.communicate(timeout=180)
    assert proc.returncode in (0, 130), err
    if proc.returncode == 130:
        assert "interrupted" in out and not (tmp / "r.json").exists()
    else:
        assert json.loads((tmp / "r.json").read_text())["cells"]
    _assert_ended(started)
    _no_partial_files(tmp)


def test_sigint_during_render_stops_at_once_and_keeps_the_cache(tmp_path):
    """One SIGINT marked the running notebook FAILED and went on with the next."""
    from test_render import small_book

    from scmpaper.app import execution_cache

    src = small_book(tmp_path)
    site, build = tmp_path / "site", tmp_path / "build"
    proc = subprocess.Popen([str(SCMPAPER), "render", "--source", str(src), "--out", str(site),
                             "--build", str(build)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    lines = []
    for line in proc.stdout:  # wait for the second notebook: the first is then cached
        lines.append(line)
        if "[2/2]" in line:
            break
    started = _interrupt_after(proc, 1.0)
    assert started, "a kernel should be running"
    rest, err = proc.communicate(timeout=120)
    _one_line_130(proc.returncode, err)
    assert "1 notebook(s) kept in the cache" in err, err
    assert "FAILED" not in "".join(lines) + rest  # stopped, not marked failed and gone on
    _assert_ended(started)
    stamp = (build / execution_cache.STAMP).read_text().strip()
    assert stamp == execution_cache.package_fingerprint()
    sums = json.loads((build / execution_cache.CHECKSUMS).read_text())["notebooks"]
    assert len(sums) == 1  # the finished notebook, ready for the next build
    _no_partial_files(build)
    assert not site.exists() or not list(site.rglob("*.html"))  # no half-synced site
    assert os.listdir(tmp_path)  # the folders stay


def test_descendants_and_end_processes():
    proc = subprocess.Popen([sys.executable, "-c", "import subprocess, sys, time; "
                             "subprocess.Popen([sys.executable, '-c', 'import time; "
                             "time.sleep(60)']); time.sleep(60)"])
    deadline = time.monotonic() + 20
    while len(interrupt.descendants(proc.pid)) < 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    tree = [proc.pid] + interrupt.descendants(proc.pid)
    assert len(tree) == 2
    interrupt.end_processes(tree, grace=1.0)
    proc.wait(timeout=10)
    _assert_ended(tree)
