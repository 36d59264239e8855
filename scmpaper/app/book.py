"""Build the book: the notebooks as an executable book (Sphinx + MyST-NB), offline.

The book's sources are ``book/`` in the repository: ``conf.py``, the landing page
``index.md``, ``differences.md`` and ``notebooks`` (a link to the percent scripts of
``notebooks/``). :func:`build_book` runs Sphinx on them in this process (MyST-NB reads
each percent script with jupytext and executes it through jupyter-cache;
:mod:`scmpaper.app.sphinx_ext` does the rest), then copies the HTML into the site folder.

The build folder (default ``build/book/``, git-ignored) keeps what makes a rebuild cheap:

* ``.jupyter_cache/`` -- jupyter-cache's executed notebooks, keyed by their code: a
  notebook whose code cells did not change is not executed again;
* ``doctrees/`` -- Sphinx's environment: a page whose source did not change is not read
  again, so a rebuild with nothing changed executes nothing and reads nothing;
* ``html/`` and ``jupyter_execute/`` -- Sphinx's and MyST-NB's output;
* ``package.sha256`` -- a fingerprint of the installed package and ``data/``
  (:func:`scmpaper.app.execution_cache.package_fingerprint`), written before any
  execution. The cache knows only the notebooks' code, but their outputs also depend on
  the package, so when the fingerprint changes the cache is emptied and every notebook
  executed again; an interrupted build leaves the stamp of the package its cache entries
  were made with, so the next build resumes it;
* ``cache-checksums.json`` -- the SHA-256 of every executed notebook in the cache, written
  as each is executed: before a build, a cached notebook that is missing or differs is
  executed again (one line names it), and a cache whose database cannot be read is rebuilt
  (:func:`scmpaper.app.execution_cache.verify_cache`);
* ``render.lock`` -- held by the one ``render`` using the folder, with its PID
  (:func:`build_lock`); a second one is refused;
* ``report.json`` -- the last build's :class:`scmpaper.app.build_report.BuildReport`.

The site folder (default ``site/``) receives the HTML file by file, each written whole
(:func:`scmpaper._files.atomic_copy`). Its manifest (:data:`MANIFEST`) lists the files the
builds wrote, and only those are ever replaced or removed (:func:`sync_site`): a folder
that is not empty and has no manifest is refused unless ``force``, and the site folder may
neither hold nor lie inside the build folder or the sources (:func:`check_folders`). On
Ctrl-C the build stops, its kernels are ended, and the cache keeps every notebook that
finished (:mod:`scmpaper.app.interrupt`).
"""

from __future__ import annotations

import io
import json
import os
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from .._files import atomic_write, sync_tree
from .build_report import BuildReport
from .execution_cache import CACHE, record_checksums, verify_cache

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "book"


class BookError(ValueError):
    """A build that cannot start or finish for a reason the user can fix (one line)."""


class BuildLocked(BookError):
    """Another ``render`` is using the build folder."""


#: The site folder's manifest: the files the builds wrote there, the only ones they touch.
MANIFEST = ".scmpaper-site.json"
#: The build folder's lock (the PID of the render holding it).
LOCK = "render.lock"


def _inside(a: Path, b: Path) -> bool:
    """Whether `a` is `b` or lies inside it (both resolved)."""
    return a == b or b in a.parents


def check_folders(source: Path, out: Path, build: Path) -> tuple[Path, Path, Path]:
    """The book's three folders, resolved, refused where one would harm another.

    Parameters
    ----------
    source : Path
        Book sources (with ``conf.py``).
    out : Path
        Site folder.
    build : Path
        Build folder (the execution cache).

    Returns
    -------
    source, out, build : Path
        Resolved; `out` and `build` are made if missing.

    Raises
    ------
    BookError
        If `source` has no ``conf.py``; if `out` or `build` is a file, cannot be written, or
        holds (or lies inside) another of the three folders; if `out` holds a repository or
        a book source.
    """
    try:
        return _check_folders(source, out, build)
    except OSError as exc:  # a name too long, a loop of links
        raise BookError(f"cannot use the folder {exc.filename} ({exc.strerror or exc})"
                        ) from None


def _check_folders(source: Path, out: Path, build: Path) -> tuple[Path, Path, Path]:
    from .._files import check_writable

    source, out, build = (Path(p).resolve() for p in (source, out, build))
    if not (source / "conf.py").is_file():
        raise BookError(f"source must be a folder with a conf.py; got {str(source)!r}")
    for a, what_a, b, what_b in ((out, "--out", build, "--build"), (out, "--out", source,
                                                                     "--source"),
                                 (build, "--build", source, "--source")):
        if _inside(a, b) or _inside(b, a):
            raise BookError(f"{what_a} {a} and {what_b} {b} must be apart (neither inside "
                            f"the other): the site is synced file by file, the build keeps "
                            f"the execution cache")
    for folder, what in ((out, "--out"), (build, "--build")):
        if folder.exists() and not folder.is_dir():
            raise BookError(f"{what}: {folder} is a file, not a folder")
    if (out / ".git").exists() or (out / "conf.py").exists():
        raise BookError(f"out must be a site folder, not a source folder; got {str(out)!r}")
    try:
        check_writable(build / "report.json", "--build")
        check_writable(out / MANIFEST, "--out")
    except ValueError as exc:
        raise BookError(str(exc)) from None
    return source, out, build


def site_files(out: Path) -> set[str] | None:
    """The files of `out` that earlier builds wrote (its manifest), or None without one.

    Parameters
    ----------
    out : Path
        The site folder.

    Returns
    -------
    set of str or None
        Paths relative to `out`, POSIX style.

    Raises
    ------
    BookError
        If the manifest is there but cannot be read.
    """
    path = out / MANIFEST
    if not path.exists():
        return None
    try:
        files = json.loads(path.read_text(encoding="utf-8"))["files"]
        return {str(f) for f in files}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise BookError(f"--out: the manifest {path} of the site is damaged ({exc}); remove "
                        f"the folder's files yourself, or pass --force") from None


def _files(folder: Path) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*")
            if p.is_file() or p.is_symlink()}


def check_site(out: Path, force: bool = False) -> None:
    """Refuse to write into `out` if it holds files that no build of the book wrote.

    Parameters
    ----------
    out : Path
        The site folder.
    force : bool
        Accept such files: they are kept, never removed (only a file with the name of a
        page of the book is overwritten).

    Raises
    ------
    BookError
        If `out` is not empty and has no manifest, unless `force`.
    """
    if force or not out.exists() or site_files(out) is not None:
        return
    others = sorted(_files(out)) or sorted(p.name + "/" for p in out.iterdir())
    if others:
        raise BookError(f"--out: {out} is not empty and no build of the book wrote it (no "
                        f"{MANIFEST}; it holds {others[0]!r}"
                        + (f" and {len(others) - 1} more" if len(others) > 1 else "")
                        + "): choose a new or empty folder, or pass --force to write into "
                          "it (its other files are kept)")


def _write_manifest(out: Path, files: set[str]) -> None:
    atomic_write(out / MANIFEST, json.dumps({"format": 1, "files": sorted(files)}, indent=0)
                 + "\n")


def sync_site(html: Path, out: Path, *, force: bool = False) -> tuple[int, int]:
    """Make the site folder `out` hold the built `html` folder, touching only its own files.

    The files of `html` are copied (each written whole); files that earlier builds wrote
    (the manifest) and this one does not have are removed, with the folders they leave
    empty; every other file of `out` is left alone. The manifest is written before the
    copy (listing old and new files) and after the removal (the new ones).

    Parameters
    ----------
    html : Path
        Sphinx's output folder.
    out : Path
        The site folder; created if missing.
    force : bool
        Write into a folder that holds files no build wrote, and over such a file where
        the book has one of the same name.

    Returns
    -------
    copied, removed : int
        Numbers of files written and removed.

    Raises
    ------
    BookError
        If `out` holds a ``.git`` folder or a ``conf.py`` (a repository or a book source);
        without `force`, if it holds files that no build wrote (see :func:`check_site`) or
        a file that no build wrote has the name of one of the book's.
    """
    if (out / ".git").exists() or (out / "conf.py").exists():
        raise BookError(f"out must be a site folder, not a source folder; got {str(out)!r}")
    check_site(out, force)
    owned = site_files(out) or set()
    new = _files(html)
    clash = sorted(f for f in new - owned if (out / f).exists() or (out / f).is_symlink())
    if clash and not force:
        raise BookError(f"--out: {out / clash[0]} is not a file of an earlier build, and the "
                        f"book has one of that name; move it, or pass --force to overwrite "
                        f"it (the build is kept in --build: rerunning costs little)")
    out.mkdir(parents=True, exist_ok=True)
    _write_manifest(out, owned | new)
    copied = sync_tree(html, out)
    removed = 0
    for rel in sorted(owned - new, reverse=True):
        p = out / rel
        if p.is_file() or p.is_symlink():
            p.unlink()
            removed += 1
        for parent in p.parents:  # the folders this removal left empty, never out itself
            if parent == out or not _inside(parent, out):
                break
            try:
                parent.rmdir()
            except OSError:  # not empty, or gone already
                break
    _write_manifest(out, new)
    return copied, removed


@contextmanager
def build_lock(build: Path) -> Iterator[None]:
    """Hold the build folder for one ``render``: a lock file with this process's PID.

    The lock is an advisory ``flock`` on :data:`LOCK`, released by the system when the
    process ends however it ends, so a crashed build leaves no stale lock.

    Parameters
    ----------
    build : Path
        The build folder (made before).

    Yields
    ------
    None

    Raises
    ------
    BuildLocked
        If another process holds it; the message names its PID.
    """
    import fcntl

    fd = os.open(build / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        pid = os.read(fd, 32).decode(errors="replace").strip() or "unknown"
        os.close(fd)
        raise BuildLocked(f"--build: {build} is in use by another render (PID {pid}); wait "
                          f"for it to end, or use another --build") from None
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.ftruncate(fd, 0)
        os.close(fd)  # releases the lock


def _os_error(exc: BaseException | None) -> OSError | None:
    """The OSError behind `exc` (Sphinx wraps the errors of extensions), if any."""
    seen = 0
    while exc is not None and seen < 10:
        if isinstance(exc, OSError):
            return exc
        exc = getattr(exc, "orig_exc", None) or exc.__cause__ or exc.__context__
        seen += 1
    return None


def run_sphinx(source: Path, build: Path, *, fresh: bool, timeout: int,
               progress: Callable[[str], None]) -> tuple[BuildReport, list[str]]:
    """Run Sphinx on `source` into ``build/html``, executing through the cache in `build`.

    Parameters
    ----------
    source : Path
        Book sources.
    build : Path
        Build folder.
    fresh : bool
        Read every page again.
    timeout : int
        Seconds allowed for one cell.
    progress : callable
        Receives one line per step (see :func:`build_book`).

    Returns
    -------
    report : BuildReport
        What was read and executed (:mod:`scmpaper.app.sphinx_ext`).
    warnings : list of str
        Sphinx's warning and error lines.
    """
    from sphinx.application import Sphinx
    from sphinx.util.docutils import docutils_namespace, patch_docutils

    from . import sphinx_ext

    warnings = io.StringIO()
    app = None
    # as sphinx-build does: docutils' registry of nodes and directives is global, so each
    # build in this process gets its own and leaves the next one a clean one
    with patch_docutils(str(source)), docutils_namespace():
        try:
            app = Sphinx(str(source), str(source), str(build / "html"),
                         str(build / "doctrees"), "html",
                         confoverrides={"nb_execution_cache_path": str(build / CACHE),
                                        "nb_execution_timeout": int(timeout)},
                         status=None, warning=warnings, freshenv=fresh, keep_going=True)
            app.scmpaper_progress = progress
            app.build()
        except BaseException:
            if app is not None:
                sphinx_ext.end_build(app)  # an interruption skips Sphinx's build-finished
            raise
    report: BuildReport = app.scmpaper_report
    lines = [re.sub(r"\x1b\[[0-9;]*m", "", w)  # Sphinx colours them
             for w in warnings.getvalue().splitlines() if "WARNING" in w or "ERROR" in w]
    return report, lines


def _check_timeout(timeout: object) -> int:
    if isinstance(timeout, bool) or not isinstance(timeout, int) or timeout < 1:
        raise BookError(f"timeout must be a whole number of seconds >= 1; got {timeout!r}")
    return timeout


def build_book(source: str | os.PathLike = BOOK, out: str | os.PathLike = "site",
               build: str | os.PathLike = "build/book", *, fresh: bool = False,
               timeout: int = 1800, force: bool = False,
               progress: Callable[[str], None] = print) -> BuildReport:
    """Build the book from `source` into the site folder `out`, executing what changed.

    Parameters
    ----------
    source : path-like
        Folder with the book's ``conf.py`` and pages (default: the repository's ``book/``).
    out : path-like
        Site folder, written file by file (keep it outside version control). Only files
        that builds of the book wrote there (its manifest, :data:`MANIFEST`) are ever
        replaced or removed.
    build : path-like
        Build folder: the execution cache, Sphinx's environment and output (git-ignored).
        One build at a time uses it (:func:`build_lock`).
    fresh : bool
        Empty the execution cache and read every page again.
    timeout : int
        Seconds allowed for one cell, >= 1.
    force : bool
        Write into an `out` that holds files no build wrote (see :func:`sync_site`).
    progress : callable
        Receives one line per step: the notebooks to read, each notebook as it starts and
        how it ended (executed, from the cache, failed), what the cache check found, the
        site written.

    Returns
    -------
    BuildReport
        What was executed; also written to ``build/report.json``.

    Raises
    ------
    BookError
        Before the build: a bad folder (see :func:`check_folders`), an `out` that holds
        files no build wrote (see :func:`check_site`), a `timeout` below 1, a build folder
        in use (:class:`BuildLocked`); during it, a write that failed (a full disk).
    scmpaper.app.interrupt.Interrupted
        On Ctrl-C: the cache keeps the notebooks executed so far; the message says how
        many it holds.
    """
    from .interrupt import Interrupted, in_thread, interrupted

    timeout = _check_timeout(timeout)
    source, out, build = check_folders(Path(source), Path(out), Path(build))
    check_site(out, force)  # before the long build, not after it
    with build_lock(build):
        try:
            fresh = verify_cache(build, fresh, progress)
            report, lines = in_thread(run_sphinx, source, build, fresh=fresh,
                                      timeout=timeout, progress=progress)
            if interrupted():  # the last notebook's kernel ended, reported as a failure
                raise KeyboardInterrupt
            record_checksums(build / CACHE)
            report.warnings = lines
            atomic_write(build / "report.json", report.to_json() + "\n")
        except BaseException as exc:
            if isinstance(exc, KeyboardInterrupt) or interrupted():
                kept = _kept(build / CACHE)
                raise Interrupted(f"{kept} notebook(s) kept in the cache") from None
            failed = _os_error(exc)
            if failed is None:
                raise
            raise BookError(f"--build: could not write {failed.filename or build} "
                            f"({failed.strerror or failed}); free some space or choose "
                            f"another --build") from None
    for line in lines:
        progress(f"  {line}")
    try:
        copied, removed = sync_site(build / "html", out, force=force)
    except OSError as exc:
        raise BookError(f"--out: could not write {exc.filename or out} ({exc.strerror or exc})"
                        f"; the build is kept in {build}/html") from None
    except KeyboardInterrupt:  # each file is whole; the manifest lists old and new ones
        raise Interrupted(f"the site {out} is partly updated (every file whole); the next "
                          f"render completes it from the cache") from None
    if not report.notebooks:
        progress("nothing changed: no notebook executed")
    progress(f"wrote {out / 'index.html'} ({copied} file(s) updated, {removed} removed, "
             f"{len(lines)} warning(s))")
    return report


def _kept(cache: Path) -> int:
    """The notebooks an interrupted build leaves in the cache, checksummed for the next."""
    try:
        return record_checksums(cache)
    except Exception:  # noqa: BLE001 - the count is for a message; the cache stays as it is
        return 0


__all__ = ["BOOK", "LOCK", "MANIFEST", "BookError", "BuildLocked", "build_book", "build_lock",
           "check_folders", "check_site", "run_sphinx", "site_files", "sync_site"]
