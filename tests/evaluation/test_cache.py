"""The reference cache is verified: a damaged, inconsistent or tampered file is rebuilt with
one line naming it, never used; an unwritable cache folder still returns the reference."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from scmpaper.evaluation import cache
from scmpaper.evaluation.reference import FaceGrids, Sobol, held_out_reference
from scmpaper.evaluation.testproblems import triangle_problem

PARTS = (Sobol(9), FaceGrids(400))


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def _built(folder):
    ref = held_out_reference(triangle_problem(), PARTS)
    (path,) = folder.glob("heldout-*.npz")
    return ref, path


def _same(a, b):
    for name in ("front", "designs", "origin"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def _rewrite(path, **change):
    """Rewrite a cache file with some arrays changed and its stored checksum kept."""
    with np.load(path) as z:
        arrays = {n: z[n] for n in z.files}
    arrays.update(change)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())


def test_a_cached_reference_is_read_back_as_built(folder, capsys):
    ref, path = _built(folder)
    again = held_out_reference(triangle_problem(), PARTS)
    assert again.from_cache and not ref.from_cache
    _same(ref, again)
    assert [c.seconds for c in again.costs] == [c.seconds for c in ref.costs]  # the build's
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty"])
def test_a_damaged_file_is_rebuilt_with_one_line(folder, capsys, damage):
    ref, path = _built(folder)
    raw = path.read_bytes()
    path.write_bytes({"truncated": raw[: len(raw) // 2], "garbage": b"not a zip file " * 50,
                      "empty": b""}[damage])
    again = held_out_reference(triangle_problem(), PARTS)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and str(path) in err[0] and "damaged" in err[0]
    assert "rebuilding" in err[0] and not again.from_cache
    _same(ref, again)
    assert held_out_reference(triangle_problem(), PARTS).from_cache  # rewritten whole


def test_designs_and_front_of_different_lengths_are_refused(folder, capsys):
    ref, path = _built(folder)
    with np.load(path) as z:
        meta = json.loads(str(z["_meta"]))
    designs = np.vstack([ref.designs, ref.designs[:5]])  # 5 rows more than the front
    arrays = {"front": ref.front, "designs": designs, "origin": ref.origin}
    assert cache.save(path, arrays, meta, meta["fingerprint"])  # a valid checksum
    again = held_out_reference(triangle_problem(), PARTS)
    (line,) = capsys.readouterr().err.splitlines()
    assert str(path) in line and "row counts disagree" in line and not again.from_cache
    _same(ref, again)


def test_a_changed_value_fails_the_checksum(folder, capsys):
    ref, path = _built(folder)
    front = ref.front.copy()
    front[0, 0] -= 1.0  # a better point than the build found
    _rewrite(path, front=front)
    again = held_out_reference(triangle_problem(), PARTS)
    (line,) = capsys.readouterr().err.splitlines()
    assert str(path) in line and "checksum mismatch" in line
    _same(ref, again)


def test_another_format_or_fingerprint_is_rebuilt(folder, capsys):
    ref, path = _built(folder)
    with np.load(path) as z:
        meta = json.loads(str(z["_meta"]))
    arrays = {"front": ref.front, "designs": ref.designs, "origin": ref.origin}
    _rewrite(path, _meta=np.array(json.dumps({**meta, "format": cache.FORMAT - 1})))
    held_out_reference(triangle_problem(), PARTS)
    assert "format" in capsys.readouterr().err
    cache.save(path, arrays, meta, "something else")
    assert cache.load(path, meta["fingerprint"]) is None
    assert "built from another problem or recipe" in capsys.readouterr().err


def test_an_unwritable_cache_folder_warns_once_and_returns_the_reference(tmp_path,
                                                                        monkeypatch, capsys):
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(cache.ENV, str(blocker / "cache"))  # works as root too
    ref = held_out_reference(triangle_problem(), PARTS)
    (line,) = capsys.readouterr().err.splitlines()
    assert "not written" in line and str(blocker / "cache") in line
    assert ref.front.shape[0] > 0 and not ref.from_cache
