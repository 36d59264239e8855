"""The ``[plant_family]`` table of a problem file, and ``scmpaper solve`` on it."""

import copy
from pathlib import Path

import control
import numpy as np
import pytest

from scmpaper.app import cli
from scmpaper.app.problem_files import load_spec, spec_from_dict
from scmpaper.app.results import load_table
from scmpaper.problems import pid_problem
from scmpaper.problems.family import FamilyProblem

EXAMPLES = Path(__file__).parents[2] / "examples"


def _base(**family):
    return {"name": "t",
            "plant": {"num": [1.0], "den": [1.0, 1.0]},
            "plant_family": family,
            "controller": {"structure": "pi"},
            "design": {"bounds": [[0.1, 2.0], [0.1, 2.0]], "divisions": [4, 4]},
            "objectives": {"names": ["e_IAE", "M_p"], "t_final": 10.0}}


def test_the_example_file_is_a_worst_case_over_ten_motors():
    p = load_spec(EXAMPLES / "dc_motor_family.toml").problem
    assert isinstance(p, FamilyProblem) and p.aggregate == "worst"
    assert p.n_members == 10 and p.controller == "pidf" and p.filter_N == 100.0
    dens = sorted(tuple(np.round(control.tf(m.plant).den[0][0], 6)) for m in p.members[1:])
    expected = sorted((0.005, b, c) for b in (0.051, 0.06, 0.069)
                      for c in (0.0851, 0.1001, 0.1151))
    assert dens == [tuple(np.round(e, 6)) for e in expected]
    nominal = control.tf(p.members[0].plant)
    assert np.allclose(nominal.den[0][0], [0.005, 0.06, 0.1001])


def test_members_listed_explicitly_with_their_delays():
    spec = spec_from_dict(_base(members=[{"num": [2.0], "den": [1.0, 1.0]},
                                         {"num": [1.0], "den": [2.0, 1.0], "delay": 0.2}],
                                aggregate="quantile", level=0.5))
    p = spec.problem
    assert p.n_members == 3 and p.aggregate == "quantile" and p.level == 0.5
    assert [m.delay for m in p.members] == [0.0, 0.0, 0.2]
    X = np.array([[1.0, 0.5], [0.3, 0.2]])
    alone = [pid_problem(m.plant, m.bounds, m.divisions, controller="pi", delay=m.delay,
                         objectives=("e_IAE", "M_p"), t_final=10.0).evaluate(X)
             for m in p.members]
    F = np.stack(alone, axis=1)
    assert np.allclose(p.evaluate_members(X).F, F)


def test_coefficient_ranges_with_random_samplings():
    for sampling in ("random", "lhs"):
        spec = spec_from_dict(_base(den=[[0.8, 1.2], 1.0], sampling=sampling, samples=5,
                                    seed=2))
        p = spec.problem
        assert p.n_members == 6
        leads = [control.tf(m.plant).den[0][0][0] for m in p.members[1:]]
        assert all(0.8 <= v <= 1.2 for v in leads)


@pytest.mark.parametrize("family, field, words", [
    ({"den": [[1.2, 0.8], 1.0]}, "plant_family.den[0]", "lo <= hi"),
    ({"den": [1.0, 1.0]}, "plant_family", "at least one coefficient as a range"),
    ({"den": [[0.8, 1.2]]}, "plant_family.den", "one entry per coefficient"),
    ({"den": [[0.8, 1.2], 1.0], "samples": 3}, "plant_family.samples", "only the random"),
    ({"den": [[0.8, 1.2], 1.0], "sampling": "random", "points": 3}, "plant_family.points",
     "only sampling 'grid'"),
    ({"den": [[0.8, 1.2], 1.0], "points": 0}, "plant_family.points", "whole number"),
    ({"den": [[0.8, 1.2], 1.0], "aggregate": "max"}, "plant_family.aggregate", "one of"),
    ({"den": [[0.8, 1.2], 1.0], "level": 0.5}, "plant_family.level", "only aggregate"),
    ({"members": [{"num": [1.0, 0.0], "den": [1.0, 1.0]}]}, "plant_family.members[0]",
     "strictly proper"),
    ({"members": [{"num": [1.0], "den": [[1.0, 2.0], 1.0]}]}, "plant_family.members[0].den",
     "not ranges"),
    ({"members": [{"num": [1.0]}]}, "plant_family.members[0]", "num, den"),
    ({"members": [{"num": [1.0], "den": [1.0, 1.0]}], "den": [[1, 2], 1]},
     "plant_family.den", "not both"),
    ({"colour": "red"}, "plant_family.colour", "unknown field"),
])
def test_bad_fields_name_the_field(family, field, words):
    with pytest.raises(ValueError) as info:
        spec_from_dict(_base(**family), source="f.toml")
    message = str(info.value)
    assert message.startswith(f"f.toml: {field}: ") and words in message


def test_scmpaper_solve_on_a_family_file(tmp_path):
    text = (EXAMPLES / "dc_motor_family.toml").read_text()
    small = text.replace("divisions = [10, 10, 8]", "divisions = [4, 4, 3]") \
                .replace("refine = [[2, 2, 2]]", "refine = []").replace("points = 3",
                                                                        "points = 2")
    path = tmp_path / "fam.toml"
    path.write_text(small)
    assert cli.main(["solve", str(path), "--out", str(tmp_path / "o")]) == 0
    meta, columns, values = load_table(tmp_path / "o" / "pareto.csv")
    assert meta["plant_family"] == {"members": 5, "aggregate": "worst"}
    p = load_spec(path).problem
    X = values[:, :3]
    k = len(p.objective_names)
    assert columns[3 + k:] == [f"worst_member_{n}" for n in p.objective_names]
    # the file's objectives are the worst case over the members, and it names the worst
    M = p.evaluate_members(X)
    assert np.allclose(values[:, 3:3 + k], M.aggregate, rtol=1e-6)
    assert np.array_equal(values[:, 3 + k:], M.worst)
    assert np.all(np.isfinite(M.F))


def test_a_base_without_the_table_is_unchanged():
    d = _base()
    del d["plant_family"]
    p = spec_from_dict(copy.deepcopy(d)).problem
    assert not isinstance(p, FamilyProblem)
