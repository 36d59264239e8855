"""Result files: round trip, metadata, atomic write."""

import os

import numpy as np
import pytest

from scmpaper import __version__
from scmpaper.app.results import load_table, save_table


def test_round_trip(tmp_path):
    values = np.random.default_rng(1).normal(size=(7, 3))
    path = save_table(tmp_path / "sub" / "r.csv", ["a", "b", "c"], values,
                      {"grid": [20, 30, 10], "note": "x"})
    meta, cols, back = load_table(path)
    assert cols == ["a", "b", "c"]
    assert meta["grid"] == [20, 30, 10] and meta["scmpaper_version"] == __version__
    np.testing.assert_allclose(back, values, rtol=1e-6)  # 7 significant digits are written


def test_interrupted_write_leaves_old_file_intact(tmp_path, monkeypatch):
    path = save_table(tmp_path / "r.csv", ["a"], np.ones((2, 1)), {"run": 1})

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        save_table(path, ["a"], np.zeros((2, 1)), {"run": 2})
    assert os.listdir(tmp_path) == ["r.csv"]
    assert load_table(path)[0]["run"] == 1


def test_shape_error(tmp_path):
    with pytest.raises(ValueError, match="values"):
        save_table(tmp_path / "r.csv", ["a", "b"], np.ones((3, 3)), {})
