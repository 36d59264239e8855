"""The command line as a careless or hostile user meets it: one line and exit 2, never a traceback.

Problem files are generated (a valid one, then mutated: wrong types, missing and unknown
fields, values out of range, options the chosen problem ignores) and so are bad ``--out``
targets; whatever the input, ``scmpaper solve`` exits 0 or 2, the only exception it lets out
is argparse's exit, and it never leaves a partial output file.
"""

from __future__ import annotations

import copy
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scmpaper.app import cli
from scmpaper.app.results import load_table
from scmpaper.problems import PIDProblem

EXAMPLES = Path(__file__).parents[2] / "examples"

# A small valid file: 36 cells, a second to solve.
VALID = {
    "name": "motor",
    "plant": {"num": [0.01], "den": [0.005, 0.06, 0.1001]},
    "controller": {"structure": "pidf", "filter_N": 100.0},
    "design": {"bounds": [[1.0, 200.0], [1.0, 300.0], [0.1, 10.0]], "divisions": [4, 3, 3]},
    "objectives": {"names": ["ITAE", "M_p", "phase_margin"], "t_final": 3.0},
    "decision": {"constraints": ["M_p <= 0.1"]},
}


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, float):
        if np.isnan(v):
            return "nan"
        if np.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    return str(v)


def to_toml(d: dict) -> str:
    lines = [f"{k} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for section, table in d.items():
        if isinstance(table, dict):
            lines.append(f"[{section}]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """Run the CLI in this process; any exception but argparse's exit fails the test."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as exc:  # argparse: a usage error, exit 2
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def assert_clean(folder: Path) -> None:
    """No temporary file, and a pareto.csv that is there is complete."""
    leftovers = [p.name for p in folder.rglob(".*") if p.is_file()]
    assert not leftovers, leftovers
    target = folder / "pareto.csv"
    if target.is_file():
        meta, columns, values = load_table(target)
        assert values.shape == (meta["n_pareto"], len(columns))


# --------------------------------------------------------------- generated problem files

# Junk of every type; its floats avoid moderate positive values, which would be valid delays
# (a delayed plant's CTA loops take the slow exact path: seconds per file, not milliseconds).
JUNK = st.one_of(st.booleans(), st.integers(-10**20, 10**20),
                 st.sampled_from([-1.0, 0.0, 1e300, -1e-300, float("nan"), float("inf")]),
                 st.text(max_size=8), st.lists(st.integers(-5, 5), max_size=4),
                 st.lists(st.floats(-1e3, 1e3), max_size=4), st.just({"a": 1}))
FIELDS = [(s, k) for s, t in VALID.items() if isinstance(t, dict) for k in t]
OPTIONAL = [("plant", "delay"), ("controller", "cta_order"), ("controller", "cta_scheme"),
            ("objectives", "n_samples"), ("design", "refine"), ("solver", "cell_map")]
# Values of the right type, in range or just out of it: they reach the deeper checks.
PLAUSIBLE = {
    ("plant", "num"): [[1.0], [0.0], [1.0, 2.0, 3.0], [1e-300]],
    ("plant", "den"): [[1.0, 1.0], [0.0, 1.0], [1.0], [1.0, 2.0, 1.0, 0.5]],
    ("plant", "delay"): [0.0, -0.1],
    ("controller", "structure"): ["pid", "pid_error", "pi", "pd", "PID"],
    ("controller", "filter_N"): [10.0, 0.0, -1.0, 1e12],
    ("controller", "cta_order"): [1, 8, 0, 201],
    ("controller", "cta_scheme"): ["upwind1", "upwind2", "chebyshev", "spline"],
    ("design", "bounds"): [[[1.0, 2.0]] * 3, [[2.0, 1.0]] * 3, [[1.0, 2.0]] * 2,
                           [[-1e308, 1e308]] * 3],
    ("design", "divisions"): [[2, 2, 2], [0, 2, 2], [2, 2], [10**7, 10**7, 10**7]],
    ("design", "refine"): [[], [[2, 2, 2]], [[1, 1, 1], [2, 1, 1]], [2, 2, 2], [[0, 2, 2]]],
    ("objectives", "names"): [["t_p", "M_p", "e_IAE"], ["M_p"], ["M_p", "M_p"],
                              ["t_s", "u_max", "gain_margin", "M_s"], ["speed", "M_p"]],
    ("objectives", "t_final"): [1.0, 0.0, -3.0, 1e9],
    ("objectives", "n_samples"): [101, 2001, 3, 10**7],
    ("decision", "constraints"): [[], ["ITAE <= 1"], ["M_p < 1"], ["foo <= 1"],
                                  ["M_p >= -inf"]],
    ("solver", "cell_map"): ["descent", "dominance", "Descent"],
}


@st.composite
def mutated_files(draw) -> dict:
    d = copy.deepcopy(VALID)
    for _ in range(draw(st.sampled_from([0, 1, 1, 1, 2]))):
        kind = draw(st.sampled_from(["plausible", "plausible", "replace", "delete", "add",
                                     "unknown", "section"]))
        pool = {"plausible": list(PLAUSIBLE), "replace": FIELDS, "delete": FIELDS}
        pair = draw(st.sampled_from(pool.get(kind, OPTIONAL)))
        section, key = pair
        if kind != "section" and not isinstance(d.setdefault(section, {}), dict):
            continue  # an earlier mutation replaced the whole section
        if kind == "plausible":
            d[section][key] = copy.deepcopy(draw(st.sampled_from(PLAUSIBLE[pair])))
        elif kind == "replace":
            d[section][key] = draw(JUNK)
        elif kind == "delete":
            d[section].pop(key, None)
        elif kind == "add":
            d[section][key] = draw(st.one_of(JUNK, st.sampled_from(
                [12, "upwind1", "dominance", 2001, [[2, 2, 2]], [[20000, 20000, 2]]])))
        elif kind == "unknown":
            d[section][draw(st.sampled_from(["map", "N", "x"]))] = 1
        else:
            d[draw(st.sampled_from(["plant", "design", "extra"]))] = draw(JUNK)
    return d


OUT_KINDS = ["fresh", "existing file", "pareto.csv is a folder", "below a file", "proc"]
OUT_WEIGHTED = ["fresh"] * 4 + OUT_KINDS[1:]


def out_target(tmp: Path, kind: str) -> Path:
    if kind == "existing file":
        (tmp / "afile").write_text("x")
        return tmp / "afile"
    if kind == "pareto.csv is a folder":
        (tmp / "o" / "pareto.csv").mkdir(parents=True, exist_ok=True)
        return tmp / "o"
    if kind == "below a file":
        (tmp / "afile").write_text("x")
        return tmp / "afile" / "sub"
    if kind == "proc":
        return Path("/proc/scmpaper-cannot-write-here")
    return tmp / "fresh"


@pytest.mark.slow
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(d=mutated_files(), kind=st.sampled_from(OUT_WEIGHTED))
def test_generated_files_exit_0_or_2_and_leave_no_partial_file(tmp_path_factory, d, kind):
    tmp = tmp_path_factory.mktemp("cli")
    path = tmp / "problem.toml"
    path.write_text(to_toml(d))
    out = out_target(tmp, kind)
    code, stdout, stderr = run_cli(["solve", str(path), "--out", str(out)])
    assert code in (0, 2), (code, stderr, d)
    assert "Traceback" not in stderr
    if code == 2:
        assert stderr.strip(), "an error must say what was wrong"
        assert len(stderr.strip().splitlines()) <= 2  # one line (argparse adds its usage)
    if kind == "fresh" and code == 0:
        assert (out / "pareto.csv").is_file()
    assert_clean(tmp)


def test_the_valid_file_solves(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(to_toml(VALID))
    assert tomllib.loads(to_toml(VALID)) == VALID
    code, stdout, _ = run_cli(["solve", str(path), "--out", str(tmp_path / "o")])
    assert code == 0 and "Pareto cells" in stdout
    assert_clean(tmp_path)


# --------------------------------------------------- each failure found, one test each

def _write(tmp_path: Path, **changes) -> Path:
    d = copy.deepcopy(VALID)
    for dotted, value in changes.items():
        section, key = dotted.split("__")
        if value is None:
            d[section].pop(key)
        else:
            d.setdefault(section, {})[key] = value
    path = tmp_path / "p.toml"
    path.write_text(to_toml(d))
    return path


@pytest.mark.parametrize(("changes", "field", "words"), [
    ({"solver__cell_map": "dominanse"}, "solver.cell_map", "one of"),
    ({"controller__structure": ["pi"]}, "controller.structure", "one of"),
    ({"plant__delay": 0.5, "controller__cta_order": True}, "controller.cta_order",
     "whole number"),
    ({"plant__delay": 0.5, "controller__cta_order": "12"}, "controller.cta_order",
     "whole number"),
    ({"controller__filter_N": True}, "controller.filter_N", "number"),
    ({"controller__structure": "pi", "controller__filter_N": 10.0,
      "design__bounds": [[1.0, 2.0], [1.0, 2.0]], "design__divisions": [2, 2]},
     "controller.filter_N", "only structure 'pidf'"),
    ({"objectives__names": ["ITAE", "M_p"], "objectives__n_samples": 1e9},
     "objectives.n_samples", "integer"),
    ({"objectives__names": ["ITAE", "M_p"], "objectives__n_samples": 3},
     "objectives.n_samples", "at least"),
    ({"objectives__names": ["t_p", "M_p"], "objectives__n_samples": 2001},
     "objectives.n_samples", "none is chosen"),
    ({"decision__constraints": ["M_p <= nan"]}, "decision.constraints", "finite"),
    ({"design__divisions": [2000, 2000, 2000]}, "design", "memory"),
    ({"design__refine": [[20000, 20000, 1]]}, "design", "memory"),
    ({"design__bounds": [[-1e308, 1e308], [1.0, 300.0], [0.1, 10.0]]}, "design.bounds[0]",
     "too wide"),
    ({"objectives__t_final": float("inf")}, "objectives.t_final", "finite"),
])
def test_bad_fields_are_one_line_naming_the_field(tmp_path, changes, field, words):
    path = _write(tmp_path, **changes)
    code, _, stderr = run_cli(["solve", str(path), "--out", str(tmp_path / "o")])
    assert code == 2
    line = stderr.strip()
    assert "\n" not in line and line.startswith(f"scmpaper solve: {path}: {field}"), line
    assert words in line, line
    assert not (tmp_path / "o").exists()


def test_a_folder_is_not_a_problem_file(tmp_path):
    code, _, stderr = run_cli(["solve", str(tmp_path)])
    assert code == 2 and "is a folder" in stderr


@pytest.mark.parametrize("kind", OUT_KINDS[1:])
def test_out_problems_are_reported_before_the_solve_runs(tmp_path, monkeypatch, kind):
    calls = []
    monkeypatch.setattr(PIDProblem, "evaluate", lambda self, X: calls.append(X))
    path = _write(tmp_path)
    code, _, stderr = run_cli(["solve", str(path), "--out", str(out_target(tmp_path, kind))])
    assert code == 2 and "--out" in stderr, stderr
    assert calls == []  # the objectives were never called


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux /proc")
def test_a_huge_grid_is_refused_at_once_with_little_memory(tmp_path):
    # in a subprocess, so that its peak memory is its own (process_memory: the kernel's VmHWM
    # of the new process image, not ru_maxrss, which a child inherits from pytest)
    code = (
        "import time\n"
        "from scmpaper.cellmapping.scm import solve\n"
        "from scmpaper.cellmapping.memory import MemoryBudgetError, process_memory\n"
        "t1 = time.perf_counter()\n"
        "try:\n"
        "    solve(lambda X: X ** 2, [[-1, 1]] * 3, (500, 500, 500), progress=False)\n"
        "except MemoryBudgetError as e:\n"
        "    print('refused', time.perf_counter() - t1, process_memory()['VmHWM'])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout.split()
    assert out[0] == "refused"
    assert float(out[1]) < 2.0  # seconds from the call to the refusal (0.02 s when idle)
    assert int(out[2]) < 400 * 2**20  # bytes: the imports, not 125 million cells


def test_the_result_is_written_before_the_summary(tmp_path, monkeypatch):
    # a failure after the solve (here in the knee point) must not lose the result
    from scmpaper.evaluation import decision

    def broken(F):
        raise RuntimeError("a bug in the summary")

    monkeypatch.setattr(decision, "knee_point", broken)
    path = _write(tmp_path)
    with pytest.raises(RuntimeError, match="a bug"):  # a bug still shows its traceback
        cli.main(["solve", str(path), "--out", str(tmp_path / "o")])
    meta, _, values = load_table(tmp_path / "o" / "pareto.csv")
    assert values.shape[0] == meta["n_pareto"] > 0


def test_reproduce_writes_to_data_of_the_current_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, _ = run_cli(["reproduce", "sect41"])
    written = tmp_path / "data" / "sect41_lqr_pareto.csv"
    assert code == 0 and written.is_file()
    assert str(written) in stdout  # it says where it wrote
    code, _, stderr = run_cli(["reproduce", "sect41", "--data", str(written)])
    assert code == 2 and "--data" in stderr


def test_close_designs_stay_apart_in_the_csv(tmp_path):
    from scmpaper.app.results import save_table

    X = np.array([[1000.0, 1.0], [1000.0 + 1e-6, 1.0]])
    save_table(tmp_path / "t.csv", ["a", "b"], X, {})
    _, _, values = load_table(tmp_path / "t.csv")
    assert np.array_equal(values, X)  # exact round trip, not 7 digits


def test_the_example_file_runs(tmp_path):
    code, stdout, stderr = run_cli(["solve", str(EXAMPLES / "dc_motor.toml"),
                                    "--out", str(tmp_path)])
    assert code == 0, stderr
    assert "knee point" in stdout
    # the summary shows the phase margin as a reader knows it: positive, in degrees
    ranges = dict(line.strip().split(": ", 1) for line in stdout.splitlines()
                  if line.startswith("  ") and " .. " in line)
    low, high = (float(v) for v in ranges["PM [deg]"].split(" .. "))
    assert 0 < low < high <= 180
    assert "phase_margin:" not in stdout
