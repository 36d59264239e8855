"""Every mistake is one line naming the file or the argument (issue 23), never a traceback.

One test per item of the issue's "Tracebacks and unclear messages" and "Wrong results,
silently": through the command line (exit 2, one line on stderr) and through the API (an
exception naming the argument), each raised before any evaluation where it depends only
on the problem. Each failed on the code before the fix.
"""

from __future__ import annotations

import copy
import subprocess
import sys
import tomllib
from pathlib import Path

import control
import numpy as np
import pytest
from disks import tmpfs, unmount  # noqa: F401 - unmount: a fixture
from test_cli import VALID, run_cli, to_toml
from test_data_loss import make_fake_book, render

from scmpaper.app import book, execution_cache
from scmpaper.app.problem_files import load_spec, spec_from_dict
from scmpaper.app.results import load_table, save_table
from scmpaper.cellmapping.memory import MemoryBudgetError, check_memory
from scmpaper.cellmapping.scm import solve
from scmpaper.problems import PIDProblem, pid_problem

SCMPAPER = Path(sys.executable).parent / "scmpaper"


@pytest.fixture
def fake_book(tmp_path, monkeypatch):
    return make_fake_book(tmp_path, monkeypatch)


def one_line(code: int, err: str, *words: str) -> str:
    assert code == 2, err
    line = err.strip()
    assert "\n" not in line and "Traceback" not in line, err
    for w in words:
        assert w in line, line
    return line


def solve_file(tmp_path: Path, text: str | bytes, *extra: str) -> tuple[int, str, str]:
    path = tmp_path / "p.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return run_cli(["solve", str(path), "--out", str(tmp_path / "o"), *extra])


def changed(**fields) -> str:
    d = copy.deepcopy(VALID)
    for dotted, value in fields.items():
        section, key = dotted.split("__")
        d.setdefault(section, {})[key] = value
    return to_toml(d)


# ------------------------------------------------------------------------ problem files

@pytest.mark.parametrize(("field", "text"), [
    ("objectives.t_final", changed(objectives__t_final=10**400)),
    ("plant.num", changed(plant__num=[10**400])),
    ("controller.filter_N", changed(controller__filter_N=-(10**400))),
])
def test_a_400_digit_integer(tmp_path, field, text):
    """TypeError: ufunc 'isfinite' not supported, or OverflowError."""
    code, _, err = solve_file(tmp_path, text)
    one_line(code, err, field, "401 digits")  # 10^400


def test_a_loop_of_links(tmp_path):
    (tmp_path / "a.toml").symlink_to(tmp_path / "b.toml")
    (tmp_path / "b.toml").symlink_to(tmp_path / "a.toml")
    code, _, err = run_cli(["solve", str(tmp_path / "a.toml")])
    one_line(code, err, "a.toml", "cannot be read", "symbolic links")


def test_arrays_nested_5000_deep(tmp_path):
    """RecursionError."""
    text = changed().replace("divisions = [4, 3, 3]",
                             "divisions = " + "[" * 5000 + "1" + "]" * 5000)
    code, _, err = solve_file(tmp_path, text)
    one_line(code, err, "nested too deeply")
    with pytest.raises(ValueError, match="nested too deeply"):
        deep: list = [1.0, 2.0]
        for _ in range(5000):
            deep = [deep]
        spec_from_dict({**copy.deepcopy(VALID), "design": {"bounds": deep,
                                                           "divisions": [1, 1, 1]}})


def test_a_utf8_byte_order_mark_is_read(tmp_path):
    """'Invalid statement (at line 1, column 1)' for a file an editor saved with a BOM."""
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + to_toml(VALID).encode())
    plain = tmp_path / "plain.toml"
    plain.write_text(to_toml(VALID))
    a, b = load_spec(path).problem, load_spec(plain).problem
    assert a.objective_names == b.objective_names and np.array_equal(a.bounds, b.bounds)


def test_too_many_objectives_are_refused_before_any_evaluation(tmp_path, monkeypatch):
    """11 objectives failed after the first round, naming an internal function and an
    option the problem file cannot set."""
    calls = []
    monkeypatch.setattr(PIDProblem, "_evaluate_batch",
                        lambda self, X: calls.append(X) or np.zeros((X.shape[0], 11)))
    names = ["t_p", "M_p", "e_IAE", "ISE", "ITAE", "t_r", "t_s", "u_max", "gain_margin",
             "phase_margin", "M_s"]
    code, _, err = solve_file(tmp_path, changed(objectives__names=names,
                                                objectives__n_samples=2001))
    line = one_line(code, err, "objectives.names", "at most 10", "solver.cell_map")
    assert "fliege_svaiter" not in line and calls == []
    # the API: a function's count is known from its probe, refused before the first round
    probes = []

    def eleven(X):
        probes.append(X.shape[0])
        return np.tile(X[:, :1], (1, 11))

    with pytest.raises(ValueError, match="at most 10 objectives; got 11"):
        solve(eleven, [[0, 1], [0, 1]], (10, 10), progress=False)
    assert probes == [1]


# --------------------------------------------------------------------------------- render

def test_render_timeout_must_be_a_positive_number_of_seconds(fake_book, tmp_path):
    """--timeout 0 or -5 was silently 'no timeout'."""
    for value in ("0", "-5"):
        code, _, err = render(fake_book, tmp_path / "s", tmp_path / "b", "--timeout", value)
        assert code == 2 and "--timeout" in err and "at least 1 second" in err
    with pytest.raises(book.BookError, match="timeout must be a whole number of seconds"):
        book.build_book(fake_book, tmp_path / "s", tmp_path / "b", timeout=0)


def test_render_a_read_only_build_folder(fake_book, tmp_path):
    ro = tmpfs(tmp_path / "ro", readonly=True)
    code, _, err = render(fake_book, tmp_path / "site", ro / "build")
    one_line(code, err, "--build", "Read-only file system")


def _cache_with_records(build: Path) -> Path:
    """A real jupyter-cache in build/ holding two executed notebooks, checksummed."""
    import nbformat
    from jupyter_cache import get_cache
    from jupyter_cache.cache.main import CacheBundleIn

    cache = get_cache(build / execution_cache.CACHE)
    for name, value in (("nb", 1), ("other", 2)):
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
            f"print({value})", execution_count=1,
            outputs=[nbformat.v4.new_output("stream", text=f"{value}\n")])])
        cache.cache_notebook_bundle(CacheBundleIn(nb, str(build / f"{name}.ipynb")),
                                    check_validity=False)
    (build / execution_cache.STAMP).write_text(execution_cache.package_fingerprint() + "\n")
    execution_cache.record_checksums(build / execution_cache.CACHE)
    return build / execution_cache.CACHE


@pytest.mark.parametrize("damage", ["global.db empty", "global.db garbage", "executed/ deleted",
                                    "an output edited"])
def test_render_a_damaged_execution_cache(fake_book, tmp_path, damage):
    """Raw sqlite / KeyError tracebacks, even when nothing changed; and an edited cached
    output went straight into the site."""
    import shutil

    build = tmp_path / "b"
    cache = _cache_with_records(build)
    notebook = next(p for p in cache.glob("executed/*/base.ipynb") if "print(1)" in
                    p.read_text())
    if damage == "global.db empty":
        (cache / "global.db").write_bytes(b"")
    elif damage == "global.db garbage":
        (cache / "global.db").write_bytes(b"not a database at all" * 100)
    elif damage == "executed/ deleted":
        shutil.rmtree(cache / "executed")
    else:
        notebook.write_text(notebook.read_text().replace('"1\\n"', '"forged\\n"'))
    code, out, err = render(fake_book, tmp_path / "site", build)
    assert code == 0 and not err, err
    said = [line for line in out.splitlines() if "cache" in line]
    if damage.startswith("global.db"):
        if damage == "global.db empty":  # sqlite reads an empty file as an empty database
            assert "nb" not in " ".join(said)
        else:
            assert any("damaged" in line and "global.db" in line for line in said), out
    else:
        assert any(str(notebook) in line and "runs again" in line for line in said), out
    from jupyter_cache import get_cache

    records = get_cache(cache).list_cache_records() if cache.exists() else []
    kept = sorted(Path(r.uri).stem for r in records)
    # never used: the notebook runs again; an intact one stays cached
    assert kept == ([] if damage.startswith("global.db") or damage == "executed/ deleted"
                    else ["other"]), kept


# --------------------------------------------------------------------------------- output

def _solve_subprocess(tmp_path: Path, **popen) -> subprocess.CompletedProcess:
    d = copy.deepcopy(VALID)
    d["name"] = "Motör – speed"  # not ASCII
    (tmp_path / "p.toml").write_text(to_toml(d), encoding="utf-8")
    return subprocess.run([str(SCMPAPER), "solve", str(tmp_path / "p.toml"), "--out",
                           str(tmp_path / "o")], timeout=300, **popen)


@pytest.mark.slow
def test_summary_under_an_ascii_terminal(tmp_path):
    import os

    env = {**os.environ, "PYTHONIOENCODING": "ascii"}
    r = _solve_subprocess(tmp_path, env=env, capture_output=True)
    assert r.returncode == 0, r.stderr.decode()
    assert b"Traceback" not in r.stderr and b"Mot\\xf6r" in r.stdout
    assert (tmp_path / "o" / "pareto.csv").is_file()


@pytest.mark.slow
def test_summary_to_a_full_device(tmp_path):
    with open("/dev/full", "w") as full:
        r = _solve_subprocess(tmp_path, stdout=full, stderr=subprocess.PIPE, text=True)
    one_line(r.returncode, r.stderr, "standard output", "No space left on device")
    meta, _, values = load_table(tmp_path / "o" / "pareto.csv")
    assert values.shape[0] == meta["n_pareto"] > 0


@pytest.mark.slow
def test_summary_into_a_closed_pipe(tmp_path):
    """``| head -c1``: the reader goes away after one byte."""
    d = copy.deepcopy(VALID)
    (tmp_path / "p.toml").write_text(to_toml(d))
    proc = subprocess.Popen([str(SCMPAPER), "solve", str(tmp_path / "p.toml"), "--out",
                             str(tmp_path / "o")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    proc.stdout.read(1)
    proc.stdout.close()
    err = proc.stderr.read()
    proc.wait(timeout=300)
    if proc.returncode != 0:  # the summary was longer than the pipe's buffer
        one_line(proc.returncode, err, "standard output")
    assert "Traceback" not in err
    assert (tmp_path / "o" / "pareto.csv").is_file()


# ------------------------------------------------------------------------------------ API

def test_objectives_as_a_string_is_refused_by_name():
    """objectives="ISE" was read as ['I', 'S', 'E']."""
    with pytest.raises(ValueError, match="objectives must be a sequence .* not the string "
                                         "'ISE'"):
        pid_problem(control.tf([1], [1, 1]), [[1, 2], [1, 2]], (3, 3), controller="pi",
                    objectives="ISE", t_final=5.0)


def test_an_improper_plant_is_named():
    """python-control's message, which did not name plant."""
    with pytest.raises(ValueError, match="plant must be a proper transfer function"):
        pid_problem(control.tf([1, 2, 3], [1, 1]), [[1, 2], [1, 2]], (3, 3),
                    controller="pi", t_final=5.0)


def test_a_closed_dask_client_is_named():
    """IOLoop is closed."""
    from distributed import Client, LocalCluster

    from scmpaper.cellmapping.blocked import solve_blocked

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        client = Client(cluster)
        client.close()
        with pytest.raises(ValueError, match="client: the Dask client is closed"):
            solve_blocked(lambda X: X, [[0, 1], [0, 1]], (4, 4), client=client,
                          progress=False)


def test_tiny_budgets_are_printed_in_bytes():
    """'0.0 KiB'."""
    with pytest.raises(MemoryBudgetError, match="about 2.0 KiB .* budget of 100 bytes"):
        check_memory(2048, 100, "a round", "raise it")


@pytest.mark.slow
def test_library_warnings_do_not_precede_the_one_line_error(tmp_path):
    """scipy's BadCoefficients warning was printed before the error line (in a subprocess:
    pytest records the warnings of the tests it runs in its own process)."""
    (tmp_path / "p.toml").write_text(changed(plant__num=[1e-17, 0.01],
                                             objectives__names=["ITAE", "M_p"],
                                             objectives__n_samples=3))
    r = subprocess.run([str(SCMPAPER), "solve", str(tmp_path / "p.toml"), "--out",
                        str(tmp_path / "o")], capture_output=True, text=True, timeout=300)
    one_line(r.returncode, r.stderr, "objectives.n_samples")


def test_the_dask_workers_baseline_is_in_the_block_budget():
    """Workers with memory_limit=300 MB were all killed by their nanny (KilledWorker)."""
    from scmpaper.cellmapping.memory import WORKER_BASELINE, worker_budget

    assert worker_budget(300e6, 205 * 2**20, 1) < 0  # refused, not run into the nanny
    assert worker_budget(2**31, 0, 2) == (0.6 * 2**31 - WORKER_BASELINE) / 2


# ---------------------------------------------------------------------------------- tables

@pytest.mark.parametrize(("columns", "meta", "words"), [
    (["a,b", "c"], {}, "columns[0]"),
    (["a", "b\nc"], {}, "columns[1]"),
    (["a", "b"], {"k: v": 1}, "meta keys"),
    (["a", "b"], {"two\nlines": 1}, "meta keys"),
    (["a", "b"], {"x": np.ones(2)}, "meta['x'] must be a JSON value"),
])
def test_tables_refuse_what_they_could_not_read_back(tmp_path, columns, meta, words):
    with pytest.raises(ValueError) as info:
        save_table(tmp_path / "t.csv", columns, np.ones((1, 2)), meta)
    assert words in str(info.value)
    assert not (tmp_path / "t.csv").exists()


def test_a_corrupt_header_names_the_file_and_line(tmp_path):
    """A raw JSONDecodeError without the file name."""
    path = save_table(tmp_path / "t.csv", ["a", "b"], np.ones((1, 2)), {"grid": [1, 2]})
    text = path.read_text().replace("# grid: [1, 2]", "# grid: [1, 2")
    path.write_text(text)
    with pytest.raises(ValueError, match=r"t\.csv: line 2: a damaged header line"):
        load_table(path)


# ------------------------------------------------------------------- wrong results silently

def test_complex_objective_values_are_refused():
    """They were cut to their real part with only a ComplexWarning."""
    with pytest.raises(ValueError, match="returned complex values"):
        solve(lambda X: X.astype(complex) * (1 + 1j), [[0, 1], [0, 1]], (4, 4),
              progress=False)
    res = solve(lambda X: X.astype(complex) + X ** 2, [[0.1, 1], [0.1, 1]], (4, 4),
                progress=False)  # complex in type only: the real values are used
    assert res.pareto_front.dtype == float


def test_a_box_narrower_than_its_grid_is_refused(tmp_path):
    """bounds = [0, 5e-324] gave 70 'Pareto cells' that were 14 distinct designs."""
    text = changed(design__bounds=[[1.0, 200.0], [1.0, 300.0], [0.0, 5e-324]])
    code, _, err = solve_file(tmp_path, text)
    one_line(code, err, "design.bounds[2]", "too narrow")
    with pytest.raises(ValueError, match=r"bounds\[0\] is too narrow for 20 cells"):
        pid_problem(control.tf([1], [1, 1]), [[1.0, 1.0 + 1e-15], [1, 2]], (10, 3),
                    controller="pi", refine=[(2, 2)], t_final=5.0)


def test_a_horizon_beyond_the_objectives_resolution_is_refused(tmp_path):
    """t_final = 1e12 was accepted and the backends disagreed (1.2307 against 1.2314)."""
    code, _, err = solve_file(tmp_path, changed(objectives__t_final=1e12))
    one_line(code, err, "objectives.t_final", "at most 1e+06", "slowest time scale")
    assert solve_file(tmp_path, changed(objectives__t_final=100.0,
                                        objectives__n_samples=40001))[0] == 0


def _split_by(tmp_path: Path, d: dict, column: str, reading, name: str) -> None:
    """Solve `d`, then again with ``name >= median`` of the column read by `reading`: the
    count of designs the summary says meet it is the count in the written CSV."""
    d = copy.deepcopy(d)
    d.setdefault("decision", {})["constraints"] = []
    code, out, err = solve_file(tmp_path, to_toml(d))
    assert code == 0, err
    _, columns, values = load_table(tmp_path / "o" / "pareto.csv")
    quantity = reading(values[:, columns.index(column)])
    bound = float(np.median(quantity))
    d["decision"]["constraints"] = [f"{name} >= {bound!r}"]
    code, out, err = solve_file(tmp_path, to_toml(d))
    assert code == 0, err
    meeting = int(np.sum(quantity >= bound))
    assert 0 < meeting < values.shape[0]
    assert f"  {meeting} of {values.shape[0]} designs meet" in out, out


def test_margin_constraints_in_a_problem_file_are_in_the_units_printed(tmp_path):
    """'0 of 235 designs meet phase_margin >= 45' while the summary showed PM 40.9..140.6."""
    d = copy.deepcopy(VALID)
    d["objectives"]["names"] = ["ITAE", "M_p", "phase_margin"]
    d["decision"]["constraints"] = []
    code, out, err = solve_file(tmp_path, to_toml(d))
    assert code == 0, err
    meta, columns, values = load_table(tmp_path / "o" / "pareto.csv")
    pm = -values[:, columns.index("phase_margin")]  # the CSV holds the minimised -PM
    ranges = dict(line.strip().split(": ", 1) for line in out.splitlines() if " .. " in line)
    low, high = (float(v) for v in ranges["PM [deg]"].split(" .. "))
    assert low == pytest.approx(pm.min(), rel=1e-3)
    assert high == pytest.approx(pm.max(), rel=1e-3)
    assert meta["readings"] == {"ITAE": "ITAE [s^2]", "M_p": "M_p",
                                "phase_margin": "PM [deg] = -phase_margin"}
    _split_by(tmp_path, d, "phase_margin", lambda v: -v, "phase_margin")
    _split_by(tmp_path, d, "phase_margin", lambda v: -v, "PM")
    # the gain margin: a ratio, or in dB by that name (a delayed loop, whose GM is finite)
    g = tomllib.loads((Path(__file__).parent / "data" / "foptd_pi_delay.toml").read_text())
    _split_by(tmp_path, g, "gain_margin", lambda v: 1 / v, "gain_margin")
    _split_by(tmp_path, g, "gain_margin", lambda v: 20 * np.log10(1 / v), "GM_dB")
    meta, _, _ = load_table(tmp_path / "o" / "pareto.csv")
    assert meta["readings"]["gain_margin"] == "GM = 1 / gain_margin"
