"""TOML problem files and the ``scmpaper solve`` command."""

from pathlib import Path

import control
import numpy as np
import pytest

from scmpaper.app import cli
from scmpaper.app.problem_files import load_spec, spec_from_dict
from scmpaper.app.results import load_table

DATA = Path(__file__).parents[1] / "data"
EXAMPLES = Path(__file__).parents[2] / "examples"


def _base():
    return {"name": "t",
            "plant": {"num": [1.0], "den": [1.0, 1.0]},
            "controller": {"structure": "pi"},
            "design": {"bounds": [[0.1, 2.0], [0.1, 2.0]], "divisions": [4, 4]},
            "objectives": {"names": ["e_IAE", "M_p"], "t_final": 10.0}}


def test_example_files_build_the_problems_they_describe():
    spec = load_spec(EXAMPLES / "dc_motor.toml")
    p = spec.problem
    assert p.controller == "pidf" and p.filter_N == 100.0
    assert p.objective_names == ("ITAE", "M_p", "u_max", "phase_margin")
    assert p.variable_names == ("k_p", "k_i", "k_d")
    assert spec.constraints == [("M_p", "<=", 0.05), ("PM", ">=", 45.0)]  # PM in degrees
    # the plant is the CTMS motor: K / ((J s + b)(L s + R) + K^2)
    J, b, K, R, L = 0.01, 0.1, 0.01, 1.0, 0.5
    ref = control.tf([K], [J * L, J * R + b * L, b * R + K * K])
    w = np.logspace(-1, 2, 7)
    np.testing.assert_allclose(p.plant(1j * w), ref(1j * w), rtol=1e-12)
    delayed = load_spec(DATA / "foptd_pi_delay.toml").problem
    assert delayed.delay == 0.5 and delayed.controller == "pi"


def test_cli_solve_writes_the_front(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text((DATA / "foptd_pi_delay.toml").read_text())
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "out")]) == 0
    meta, cols, values = load_table(tmp_path / "out" / "pareto.csv")
    assert cols == ["k_p", "k_i", "e_IAE", "M_p", "gain_margin"]
    assert values.shape[0] == meta["n_pareto"] > 0
    out = capsys.readouterr().out
    assert "Pareto cells" in out and "knee point" in out
    # the written front is non-dominated and re-evaluates to itself
    p = load_spec(path).problem
    np.testing.assert_allclose(p.evaluate(values[:, :2]), values[:, 2:], rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["plant"].pop("den"), "plant.den: missing field"),
    (lambda d: d["plant"].update(num=[1.0, 2.0], den=[1.0, 1.0]), "plant.den: .*strictly proper"),
    (lambda d: d["plant"].update(den=["a", 1.0]), "plant.den: must hold numbers"),
    (lambda d: d["plant"].update(delay=-1.0), "plant.delay"),
    (lambda d: d["design"].update(bounds=[[0.1, 2.0]]), "design.bounds: .*needs 2 rows"),
    (lambda d: d["design"].update(bounds=[[2.0, 0.1], [0.1, 2.0]]), r"design.bounds\[0\]"),
    (lambda d: d["design"].update(divisions=[4]), "design.divisions"),
    (lambda d: d["objectives"].update(names=["e_IAE", "bogus"]),
     r"objectives.names: unknown objective\(s\) \['bogus'\]; valid names are"),
    (lambda d: d["objectives"].pop("t_final"), "objectives.t_final: missing field"),
    (lambda d: d["controller"].update(structure="lead"), "controller.structure"),
    (lambda d: d["controller"].update(structure="pid"), "design.bounds: .*3 variables"),
    (lambda d: d.update(extra={}), "extra: unknown section"),
    (lambda d: d["plant"].update(zeros=[1]), "plant.zeros: unknown field"),
    (lambda d: d.update(decision={"constraints": ["ISE <= 1"]}), "decision.constraints"),
])
def test_bad_files_name_the_field(edit, message):
    d = _base()
    edit(d)
    with pytest.raises(ValueError, match=message):
        spec_from_dict(d)


def test_pid_on_relative_degree_one_plant_is_reported():
    d = _base()
    d["controller"]["structure"] = "pid"
    d["design"].update(bounds=[[0.1, 2.0]] * 3, divisions=[2, 2, 2])
    with pytest.raises(ValueError, match="relative degree >= 2"):
        spec_from_dict(d)


def test_cli_exit_code_2_on_bad_input(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[plant]\nnum = [1.0]\n')
    assert cli.main(["solve", str(bad)]) == 2
    assert "plant.den: missing field" in capsys.readouterr().err
    bad.write_text("not = [toml")
    assert cli.main(["solve", str(bad)]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert cli.main(["solve", str(tmp_path / "missing.toml")]) == 2
