"""The comparison tables: who leads, by what factor, and a reference's parts as counted."""

from pathlib import Path

import numpy as np
import pytest

from scmpaper.app.results import load_table
from scmpaper.evaluation.quality import Quality
from scmpaper.evaluation.reference import PartCost
from scmpaper.paper.comparison_tables import (
    QualityRow,
    ladder_quality_table,
    lead_table,
    quality_table,
    reference_table,
    rows_from_values,
)
from scmpaper.paper.explore_tables import ablation_table, budget_curves, goal_table


def _rows():
    return [QualityRow.single("ours", 100, Quality(0.9990, 1.0e-3, 2.0e-5, 50)),
            QualityRow("A (10 seeds)", 100, 60, 0.9995, 5.0e-4, 4.0e-5, 1e-4, 1e-5, 1e-6),
            QualityRow("B (10 seeds)", 100, 70, 0.9980, 2.0e-3, 1.0e-5, 1e-4, 1e-5, 1e-6)]


def test_the_lead_table_names_the_best_baseline_per_indicator_and_the_factor():
    t = lead_table({"case": (_rows(), "ours")})
    (sf, igd) = t.rows
    assert sf[4] == "A (10 seeds)" and sf[6] == pytest.approx(2.0) and sf[7] == "A (10 seeds)"
    assert igd[4] == "B (10 seeds)" and igd[6] == pytest.approx(2.0) and igd[7] == "B (10 seeds)"
    rows = _rows()
    rows[0] = QualityRow.single("ours", 100, Quality(0.9999, 1.0e-4, 5.0e-6, 50))
    (sf, igd) = lead_table({"case": (rows, "ours")}).rows
    assert sf[6] == pytest.approx(0.2) and sf[7] == "ours"
    assert igd[6] == pytest.approx(0.5) and igd[7] == "ours"
    rows[0] = QualityRow.single("ours", 100, Quality(1.0001, -1.0e-4, 0.0, 50))  # beats it
    (sf, igd) = lead_table({"case": (rows, "ours")}).rows
    assert sf[6] is None and sf[7] == "ours" and igd[6] is None


def test_the_goal_judges_both_indicators_against_the_baseline_with_the_smaller_shortfall():
    # A has the smaller median shortfall, B the smaller IGD+: the goal takes A for both
    # (lead_table would take B for IGD+), so ours' IGD+ factor is 2.0e-5 / 4.0e-5 = 0.5
    rows = _rows()
    (row,) = goal_table({"case": (rows, "ours", 0.5)}).rows
    assert row[1] == "A (10 seeds)"
    assert row[6] == pytest.approx(2.0) and row[7] == pytest.approx(0.5)
    assert row[-1] == "does not hold"  # its shortfall is twice A's
    rows[0] = QualityRow.single("ours", 100, Quality(0.9996, 4.0e-4, 2.0e-5, 50))
    (row,) = goal_table({"case": (rows, "ours", 0.5)}).rows
    assert row[6] == pytest.approx(0.8) and row[-1] == "holds"  # IGD+ at the factor: holds
    (row,) = goal_table({"case": (rows, "ours", 0.25)}).rows
    assert row[-1] == "does not hold"


def test_budget_curves_follow_each_method_over_its_budgets():
    rows = [QualityRow("NSGA-II pop 400 (10 seeds) @ 58,083", 58_083, 1, 0.99, 3e-3, 2e-3,
                       1e-4, 1e-4, 1e-5),
            QualityRow("NSGA-II pop 100 (10 seeds)", 15_700, 1, 0.98, 5e-3, 4e-3, 1e-4, 1e-4,
                       1e-5),
            QualityRow("explore @ 15,700", 15_623, 1, 0.99, 2e-3, 1e-3),
            QualityRow("NSGA-II seed 0, archive", 15_700, 1, 0.98, 9.0, 9.0),
            QualityRow("without strata @ 15,700", 15_600, 1, 0.9, 0.1, 0.1)]
    curves = budget_curves(rows, ["explore", "NSGA-II", "SCM"])
    assert list(curves) == ["explore", "NSGA-II"]  # SCM has no row; the rest are not asked
    n, sf, igd = curves["NSGA-II"]
    assert n.tolist() == [15_700, 58_083]  # rising, the single seed left out
    assert sf.tolist() == [[5e-3, 3e-3]] and igd.tolist() == [[4e-3, 2e-3]]
    assert rows[3].method == "NSGA-II seed 0, archive" and rows[4].method == "without strata"


def test_the_ablation_factors_are_over_the_full_method():
    q = {"explore": Quality(0.99, 1e-2, 4e-3, 10), "without strata": Quality(0.9, 1e-1, 2e-3, 9)}
    (full, ablated) = ablation_table({"case": q}).rows
    assert full[4:] == [1.0, 1.0]
    assert ablated[4] == pytest.approx(10.0) and ablated[5] == pytest.approx(0.5)


def test_a_quality_table_prints_median_and_iqr_for_seeds_only():
    text = str(quality_table(_rows(), caption="region"))
    lines = text.splitlines()
    assert lines[0] == "region" and "HV shortfall" in lines[1]
    assert "1.000e-03" in lines[2] and "[" not in lines[2]
    assert "5.000e-04 [1.0e-05]" in lines[3]


def test_a_reference_table_counts_every_part_and_the_union():
    class Ref:
        costs = [PartCost("Sobol 2^4", "16 designs", 16, 0.1, 3),
                 PartCost("face x1 = 0", "a lattice", 9, 0.2, 5)]
        sources = {"Sobol 2^4": 1, "face x1 = 0": 4}
        front = np.zeros((5, 2))
        n_evaluations, seconds = 25, 0.3

    t = reference_table(Ref())
    assert [r[4] for r in t.rows] == [1, 4, 5] and t.rows[-1][2] == 25
    assert [round(r[5]) for r in t.rows] == [20, 80, 100]


def test_the_ladder_table_gives_nsga2s_median_and_the_factors():
    q = {("SCM", 3, 0): Quality(0.99, 0.01, 0.02, 10)}
    q |= {("NSGA-II", 3, s): Quality(0.995, sf, igd, 20)
          for s, (sf, igd) in enumerate([(0.004, 0.01), (0.005, 0.02), (0.006, 0.03)])}
    (row,) = ladder_quality_table({3: 1000}, q).rows
    assert row[4] == 3 and row[5].startswith("5.000e-03") and row[6].startswith("2.000e-02")
    assert row[7] == pytest.approx(2.0) and row[8] == pytest.approx(1.0)


def test_rows_go_to_numbers_and_back():
    from scmpaper.paper.comparison_tables import rows_from_values, rows_to_values

    rows = {"region": _rows(), "full range": _rows()[:2]}
    columns, values, meta = rows_to_values(rows)
    assert values.shape == (5, len(columns)) and meta["scales"].count("region") == 3
    assert rows_from_values(meta, columns, values) == rows


DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.mark.parametrize("path", sorted(DATA.glob("comparison_*.csv")), ids=lambda p: p.stem)
def test_each_comparison_file_holds_what_its_header_says(path):
    """Notebook 04 reads these files: both scales, every method at the header's budget, the
    baselines with the header's seeds, shortfall = 1 - ratio, and the command that wrote it."""
    meta, columns, values = load_table(path)
    _, problem, level = path.stem.split("_")
    assert meta["regenerate"].endswith(f"--problem {problem} --level {level}")
    assert meta["level"] == level and meta["seeds"] == 10
    rows = rows_from_values(meta, columns, values)
    assert set(rows) == {"region", "full range"}
    for scale, rs in rows.items():
        names = [r.name for r in rs]
        assert "SCM + descent" in names and "NSGA-II seed 0, res.F (last population)" in names
        seeded = [r for r in rs if r.seeded]
        assert sorted(r.name.split()[0] for r in seeded) == ["MOEA/D", "NSGA-II"]
        assert all(r.name.endswith(f"({meta['seeds']} seeds)") for r in seeded)
        for r in rs:
            assert r.name == "SCM" or r.n_evaluations == meta["n_evaluations"], (scale, r.name)
            assert r.shortfall == pytest.approx(1 - r.hv, abs=1e-6)
            assert 0 < r.igd and r.n_points > 0
