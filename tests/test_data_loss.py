"""Nothing of the user's is ever lost (issue 23): the site, the results, the build's cache.

The book build is tested here with Sphinx replaced by a stand-in that writes a small HTML
tree (``run_sphinx`` is the one step that runs Sphinx; ``tests/test_render.py`` builds real
books). Every test names the failure it guards against; each failed on the code before
the fix.
"""

from __future__ import annotations

import copy
import errno
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from disks import fill_disk, tmpfs, unmount  # noqa: F401 - unmount: a fixture
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_cli import VALID, run_cli, to_toml

from scmpaper import _files
from scmpaper.app import book, execution_cache
from scmpaper.app.build_report import BuildReport

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])
#: What the stand-in build writes into build/html.
PAGES = ("index.html", "notebooks/a.html", "_static/style.css", "_sources/a.py")


def fake_sphinx(pages=PAGES):
    """A stand-in for :func:`scmpaper.app.book.run_sphinx`: writes `pages` into build/html."""
    def run(source, build, *, fresh, timeout, progress):
        html = build / "html"
        shutil.rmtree(html, ignore_errors=True)
        html.mkdir(parents=True)
        for page in pages:
            (html / page).parent.mkdir(parents=True, exist_ok=True)
            (html / page).write_text(f"page {page}")
        return BuildReport(), []
    return run


@pytest.fixture
def fake_book(tmp_path, monkeypatch):
    return make_fake_book(tmp_path, monkeypatch)


def make_fake_book(tmp_path: Path, monkeypatch) -> Path:
    """A book source folder (a conf.py) built by :func:`fake_sphinx`."""
    monkeypatch.setattr(book, "run_sphinx", fake_sphinx())
    src = tmp_path / "src"
    src.mkdir()
    (src / "conf.py").write_text("project = 'x'\n")
    return src


def snapshot(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*")
            if p.is_file()}


def render(src: Path, out: Path, build: Path, *extra: str) -> tuple[int, str, str]:
    return run_cli(["render", "--source", str(src), "--out", str(out), "--build", str(build),
                    *extra])


# ----------------------------------------------------------------- render owns its files

def test_render_keeps_the_users_files_in_out(fake_book, tmp_path):
    """It removed every file in --out that the build did not make (thesis.txt, sub/)."""
    out = tmp_path / "u"
    (out / "sub").mkdir(parents=True)
    (out / "thesis.txt").write_text("x")
    code, _, err = render(fake_book, out, tmp_path / "b")
    assert code == 2 and "--force" in err and "thesis.txt" in err
    assert (out / "thesis.txt").read_text() == "x" and (out / "sub").is_dir()
    assert not (out / "index.html").exists()  # refused before anything was written
    code, stdout, err = render(fake_book, out, tmp_path / "b", "--force")
    assert code == 0, err
    assert (out / "thesis.txt").read_text() == "x" and (out / "sub").is_dir()
    assert (out / "index.html").exists() and "0 removed" in stdout
    # once the manifest is there, later builds need no --force and still keep the rest
    (out / "notes.txt").write_text("mine")
    code, _, err = render(fake_book, out, tmp_path / "b")
    assert code == 0, err
    assert (out / "notes.txt").read_text() == "mine" and (out / "thesis.txt").exists()


def test_render_removes_only_what_an_earlier_build_wrote(tmp_path, monkeypatch, fake_book):
    out, build = tmp_path / "site", tmp_path / "b"
    assert render(fake_book, out, build)[0] == 0
    monkeypatch.setattr(book, "run_sphinx", fake_sphinx(PAGES[:2]))
    (out / "_static" / "mine.css").write_text("mine")
    code, stdout, _ = render(fake_book, out, build)
    assert code == 0 and "2 removed" in stdout
    assert sorted(snapshot(out)) == sorted([book.MANIFEST, "index.html", "notebooks/a.html",
                                            "_static/mine.css"])


@pytest.mark.parametrize("layout", ["out is build", "out inside build", "build inside out",
                                    "out is source", "out inside source"])
def test_render_refuses_out_and_build_that_overlap(fake_book, tmp_path, layout):
    """With --out set to the build folder, it removed 266 files, the cache among them."""
    build = tmp_path / "b"
    (build / ".jupyter_cache" / "executed").mkdir(parents=True)
    (build / ".jupyter_cache" / "global.db").write_bytes(b"db")
    out = {"out is build": build, "out inside build": build / "site",
           "build inside out": tmp_path, "out is source": fake_book,
           "out inside source": fake_book / "site"}[layout]
    before = snapshot(tmp_path)
    code, _, err = render(fake_book, out, build, "--force")
    assert code == 2 and "must be apart" in err, err
    assert snapshot(tmp_path) == before


def test_render_refuses_an_out_that_is_a_file_before_building(fake_book, tmp_path, monkeypatch):
    """--out naming an existing file failed only after the whole build."""
    calls = []
    monkeypatch.setattr(book, "run_sphinx", lambda *a, **k: calls.append(a))
    (tmp_path / "f").write_text("x")
    code, _, err = render(fake_book, tmp_path / "f", tmp_path / "b")
    assert code == 2 and "is a file" in err and calls == []
    code, _, err = render(fake_book, tmp_path / "site", tmp_path / "f")
    assert code == 2 and "--build" in err and "is a file" in err and calls == []


@st.composite
def site_layouts(draw):
    """A folder for --out: absent, empty, the user's files, or an earlier site plus them."""
    kind = draw(st.sampled_from(["absent", "empty", "user files", "earlier site",
                                 "earlier site and user files", "user file named like a page"]))
    names = st.lists(st.sampled_from(["a.txt", "sub/b.txt", "sub/deep/c.txt", ".hidden",
                                      "index.htm", "notebooks/mine.html", "_static/x.css"]),
                     max_size=4, unique=True)
    return kind, draw(names), draw(st.booleans()), draw(st.sampled_from(
        ["none", "earlier build", "stale stamp", "empty cache"]))


@SETTINGS
@given(layout=site_layouts())
def test_no_file_the_build_did_not_write_is_ever_removed(tmp_path_factory, layout):
    """Property over --out targets, folder contents and build states (issue 23)."""
    kind, user_files, force, build_state = layout
    root = tmp_path_factory.mktemp("render")
    src = root / "src"
    src.mkdir()
    (src / "conf.py").write_text("")
    out, build = root / "site", root / "build"
    original = book.run_sphinx
    book.run_sphinx = fake_sphinx()
    try:
        if "earlier" in kind or build_state == "earlier build":
            book.build_book(src, out if "earlier" in kind else root / "other", build,
                            progress=lambda s: None)
        if build_state == "stale stamp":
            build.mkdir(exist_ok=True)
            (build / execution_cache.STAMP).write_text("0" * 64 + "\n")
            (build / execution_cache.CACHE).mkdir()
            (build / execution_cache.CACHE / "keep").write_text("cache")
        if build_state == "empty cache":
            from jupyter_cache import get_cache

            get_cache(build / execution_cache.CACHE).list_cache_records()
            (build / execution_cache.STAMP).write_text(execution_cache.package_fingerprint() + "\n")
        if kind != "absent":
            out.mkdir(exist_ok=True)
        for name in user_files if "user" in kind else []:
            (out / name).parent.mkdir(parents=True, exist_ok=True)
            (out / name).write_text("the user's")
        if kind == "user file named like a page":
            (out / "index.html").write_text("the user's page")
        owned = book.site_files(out) if out.exists() else None
        before = snapshot(root)
        try:
            book.build_book(src, out, build, force=force, progress=lambda s: None)
            ok = True
        except book.BookError:
            ok = False
        after = snapshot(root)
    finally:
        book.run_sphinx = original
    mine = {f"site/{f}" for f in owned or ()} | {f"site/{book.MANIFEST}"}
    for name, data in before.items():
        if name in mine or name.startswith("build/"):
            continue  # the builds' own files
        assert name in after, f"{name} was removed ({kind}, force={force})"
        if after[name] != data:  # only --force writes over a file of the book's name
            assert ok and force and name.removeprefix("site/") in PAGES, name
    if not ok:
        assert after == before  # a refusal changes nothing
    if build_state == "empty cache":
        assert f"build/{execution_cache.CACHE}/global.db" in after  # the cache survives the build


# ------------------------------------------------------------- results replaced by results

@pytest.fixture(scope="module")
def first_result(tmp_path_factory):
    """A good first run of the small problem of test_cli: its folder and CSV bytes."""
    tmp = tmp_path_factory.mktemp("good")
    (tmp / "good.toml").write_text(to_toml(VALID))
    code, _, err = run_cli(["solve", str(tmp / "good.toml"), "--out", str(tmp / "o")])
    assert code == 0, err
    return (tmp / "o" / "pareto.csv").read_bytes()


def _second_run(kind: str, tmp: Path, monkeypatch) -> list[str]:
    """The argv of a failing second run of kind `kind` (patching what makes it fail)."""
    d = copy.deepcopy(VALID)
    if kind == "no stable design":
        d["design"]["bounds"] = [[-200.0, -100.0], [-300.0, -200.0], [0.1, 10.0]]
    elif kind == "bad field":
        d["objectives"]["t_final"] = -1.0
    elif kind == "memory":
        d["design"]["divisions"] = [4000, 3000, 3000]
    elif kind == "interrupted":
        from scmpaper.cellmapping import scm

        def interrupted(*args, **kwargs):
            raise KeyboardInterrupt
        monkeypatch.setattr(scm, "solve", interrupted)
    elif kind == "full disk at the end":
        def full(path, data):
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        monkeypatch.setattr(_files, "atomic_write", full)
    elif kind == "a bug in the objectives":
        from scmpaper.problems import PIDProblem

        def bug(self, X):
            raise RuntimeError("a bug")
        monkeypatch.setattr(PIDProblem, "_evaluate_batch", bug)
    (tmp / "second.toml").write_text(to_toml(d))
    return ["solve", str(tmp / "second.toml"), "--out", str(tmp / "o")]


FAILURES = ["no stable design", "bad field", "memory", "interrupted", "full disk at the end",
            "a bug in the objectives"]


@settings(max_examples=12, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(kind=st.sampled_from(FAILURES))
def test_a_failed_second_solve_leaves_the_first_result_byte_identical(
        tmp_path_factory, monkeypatch, first_result, kind):
    """A failed solve replaced a good earlier result (an empty table, exit 2)."""
    tmp = tmp_path_factory.mktemp("second")
    (tmp / "o").mkdir()
    (tmp / "o" / "pareto.csv").write_bytes(first_result)
    with monkeypatch.context() as m:
        argv = _second_run(kind, tmp, m)
        try:
            code, _, err = run_cli(argv)
        except RuntimeError:  # a bug keeps its traceback, and the old file
            code, err = None, ""
    assert code in (2, 130, None), (kind, code, err)
    assert (tmp / "o" / "pareto.csv").read_bytes() == first_result, kind
    assert sorted(os.listdir(tmp / "o")) == ["pareto.csv"]  # no temporary file left


def test_no_stable_design_writes_nothing(tmp_path, monkeypatch):
    argv = _second_run("no stable design", tmp_path, monkeypatch)
    code, _, err = run_cli(argv)
    assert code == 2 and "nothing was written" in err
    assert not (tmp_path / "o" / "pareto.csv").exists()


def test_a_result_that_cannot_be_written_goes_to_a_named_fallback(tmp_path, monkeypatch):
    """A finished solve was lost (a traceback) when its output could not be written."""
    path = tmp_path / "p.toml"
    path.write_text(to_toml(VALID))
    real = _files.atomic_write

    def full_disk_at_the_target(target, data):
        if Path(target).parent == tmp_path / "o":
            raise OSError(errno.ENOSPC, "No space left on device", str(target))
        return real(target, data)

    monkeypatch.setattr(_files, "atomic_write", full_disk_at_the_target)
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", None)
    code, _, err = run_cli(["solve", str(path), "--out", str(tmp_path / "o")])
    assert code == 2 and "No space left on device" in err, err
    saved = list((tmp_path / "tmp").glob("scmpaper-pareto-*.csv"))
    assert len(saved) == 1 and str(saved[0]) in err
    from scmpaper.app.results import load_table

    meta, _, values = load_table(saved[0])
    assert values.shape[0] == meta["n_pareto"] > 0


@pytest.mark.parametrize("kind", ["name too long", "dangling link", "read-only"])
def test_the_output_is_truly_probed_before_the_solve(tmp_path, monkeypatch, kind):
    """The probe only created an empty file: long names and dangling links got through."""
    from scmpaper.problems import PIDProblem

    calls = []
    monkeypatch.setattr(PIDProblem, "_evaluate_batch", lambda self, X: calls.append(X))
    path = tmp_path / "p.toml"
    path.write_text(to_toml(VALID))
    if kind == "name too long":  # over the 255 bytes of a name
        argv = ["--out", str(tmp_path / ("x" * 300))]
        with pytest.raises(ValueError, match="out: cannot write .*File name too long"):
            _files.check_writable(tmp_path / ("y" * 250 + ".csv"), "out")  # its temporary
    elif kind == "dangling link":
        (tmp_path / "o").symlink_to(tmp_path / "nowhere" / "deeper")
        argv = ["--out", str(tmp_path / "o")]
    else:
        ro = tmpfs(tmp_path / "ro", readonly=True)
        argv = ["--out", str(ro / "o")]
    code, _, err = run_cli(["solve", str(path), *argv])
    assert code == 2 and "--out" in err and calls == [], err
    assert len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------- lock and stamp

def test_a_second_render_on_the_same_build_folder_is_refused(fake_book, tmp_path):
    """A second render deleted the first's live cache (readonly database, then a crash)."""
    build = tmp_path / "b"
    build.mkdir()
    cache = build / execution_cache.CACHE
    cache.mkdir()
    (cache / "live").write_text("the first render's")
    with book.build_lock(build):
        assert (build / book.LOCK).read_text().strip() == str(os.getpid())
        code, _, err = render(fake_book, tmp_path / "site", build, "--fresh")
    assert code == 2 and f"in use by another render (PID {os.getpid()})" in err, err
    assert (cache / "live").read_text() == "the first render's"
    assert render(fake_book, tmp_path / "site", build)[0] == 0  # released


def test_the_stamp_is_written_before_execution(fake_book, tmp_path, monkeypatch):
    """After an interrupted build the next said 'the package changed' and ran everything."""
    build = tmp_path / "b"

    def interrupted(source, build, **kw):
        stamp = (build / execution_cache.STAMP).read_text().strip()
        assert stamp == execution_cache.package_fingerprint()
        (build / execution_cache.CACHE).mkdir()
        (build / execution_cache.CACHE / "one finished notebook").write_text("kept")
        raise KeyboardInterrupt

    monkeypatch.setattr(book, "run_sphinx", interrupted)
    code, _, err = render(fake_book, tmp_path / "site", build)
    assert code == 130 and "interrupted;" in err and "kept in the cache" in err
    lines = []
    monkeypatch.setattr(book, "run_sphinx", fake_sphinx())
    book.build_book(fake_book, tmp_path / "site", build, progress=lines.append)
    assert not any("package changed" in line for line in lines), lines
    assert (build / execution_cache.CACHE / "one finished notebook").exists()


# ------------------------------------------------------------------------- the disk fills

def test_full_disk_solve_is_refused_before_it_runs(tmp_path):
    disk = tmpfs(tmp_path / "disk", fill=True)
    path = tmp_path / "p.toml"
    path.write_text(to_toml(VALID))
    code, _, err = run_cli(["solve", str(path), "--out", str(disk / "o")])
    assert code == 2 and "--out" in err and "No space left" in err, err
    assert sorted(os.listdir(disk)) == ["filler"]


def test_full_disk_during_solve_keeps_the_result(tmp_path, monkeypatch):
    disk = tmpfs(tmp_path / "disk")
    path = tmp_path / "p.toml"
    path.write_text(to_toml(VALID))
    from scmpaper.cellmapping import scm

    solve = scm.solve

    def filling(*args, **kwargs):
        res = solve(*args, **kwargs)
        fill_disk(disk)
        return res

    monkeypatch.setattr(scm, "solve", filling)
    code, _, err = run_cli(["solve", str(path), "--out", str(disk / "o")])
    assert code == 2 and "No space left" in err and "saved to" in err, err
    fallback = Path(err.rsplit("saved to ", 1)[1].split()[0])
    assert fallback.is_file() and "k_p,k_i,k_d" in fallback.read_text()
    fallback.unlink()
    assert not any(p.name.startswith(".") for p in (disk / "o").iterdir())


def test_full_disk_solve_blocked_returns_the_result_with_the_error(tmp_path, monkeypatch):
    """solve_blocked(out=) on a full disk raised after the whole run and returned nothing."""
    from scmpaper.cellmapping.blocked import solve_blocked
    from scmpaper.evaluation.testproblems import segment_problem

    disk = tmpfs(tmp_path / "disk")
    p = segment_problem()
    fun = p.evaluate

    def filling(X):
        if X.shape[0] > 1:  # the first block, after the probe: the disk fills mid-run
            fill_disk(disk)
        return fun(X)

    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", None)
    with pytest.raises(_files.NotWritten) as info:
        solve_blocked(filling, p.bounds, (12, 12), out=disk / "r.json", progress=False)
    exc = info.value
    assert exc.result is not None and exc.result.pareto_set.shape[0] > 0
    assert exc.fallback is not None and exc.fallback.parent == tmp_path
    saved = json.loads(exc.fallback.read_text())
    assert np.array_equal(np.array(saved["cells"]), exc.result.cells)
    with pytest.raises(ValueError, match="out: cannot write .*No space left"):
        solve_blocked(fun, p.bounds, (12, 12), out=disk / "r2.json", progress=False)


def test_full_disk_render_and_reproduce_say_so_in_one_line(fake_book, tmp_path):
    disk = tmpfs(tmp_path / "disk", fill=True)
    code, _, err = render(fake_book, disk / "site", tmp_path / "b")
    assert code == 2 and "--out" in err and "No space left" in err, err
    code, _, err = render(fake_book, tmp_path / "site", disk / "b")
    assert code == 2 and "--build" in err and "No space left" in err, err
    code, _, err = run_cli(["reproduce", "sect41", "--data", str(disk / "data")])
    assert code == 2 and "--data" in err and "No space left" in err, err
    assert sorted(os.listdir(disk)) == ["filler"]


def test_render_full_disk_during_the_build_is_one_line(fake_book, tmp_path, monkeypatch):
    def full(source, build, **kw):
        raise OSError(errno.ENOSPC, "No space left on device", str(build / "html" / "x"))

    monkeypatch.setattr(book, "run_sphinx", full)
    code, _, err = render(fake_book, tmp_path / "site", tmp_path / "b")
    assert code == 2 and "No space left" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1



# ------------------------------------------------------------ Ctrl-C keeps what finished

def test_reproduce_interrupted_keeps_the_examples_that_finished(tmp_path, monkeypatch):
    from scmpaper.paper import reproduce

    def interrupted(**kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(reproduce, "sect42", interrupted)
    code, _, err = run_cli(["reproduce", "sect41", "sect42", "--data", str(tmp_path)])
    assert code == 130 and "interrupted; wrote" in err and "sect41_lqr_pareto.csv" in err
    assert len([line for line in err.splitlines() if "scmpaper" in line]) == 1  # and tqdm's
    assert sorted(os.listdir(tmp_path)) == ["sect41_lqr_pareto.csv"]


def test_references_interrupted_say_how_many_were_written(tmp_path, monkeypatch):
    from scmpaper.app import references

    scripts = [tmp_path / "01_a.py", tmp_path / "02_b.py"]
    for s in scripts:
        s.write_text("# %%\nprint(1)\n")
    written = []

    def build(script, refs=references.REFERENCES, timeout=1800):
        if written:
            raise KeyboardInterrupt
        written.append(refs / (script.stem + ".ipynb"))
        return written[-1]

    monkeypatch.setattr(references, "NOTEBOOKS", tmp_path)
    monkeypatch.setattr(references, "build_reference", build)
    monkeypatch.setattr(references, "scripts", lambda notebooks, only: scripts)
    code, _, err = run_cli(["references"])
    assert code == 130 and "interrupted; 1 reference(s) written" in err, err
