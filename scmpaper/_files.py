"""Files written whole or not at all, and results that are never lost.

Every file the package writes (result tables, pages of the book, nbval references, linked
views, the copied plotly.js) goes through :func:`atomic_write` or :func:`atomic_copy`: the
data go to a uniquely named temporary file in the target's folder, flushed to the disk,
which is renamed over the target only once complete (``os.replace`` is atomic on one file
system). An interrupted or failed write leaves the old file, or none, and never a
temporary file behind: a result is replaced only by a complete result.

Before a long computation, :func:`check_writable` verifies its target for real: it makes
the folder, then creates, writes and flushes a probe of the same name shape as the
temporary file of :func:`atomic_write` in it, which catches a full disk, a name too long
for the file system, a dangling link and a folder without write permission. When the
final write fails all the same (the disk filled up during the run),
:func:`write_result` puts the result in a fallback file and raises :class:`NotWritten`,
which names both.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

#: Bytes the probe of :func:`check_writable` writes and flushes (one block of most disks).
PROBE_BYTES = 4096


class NotWritten(OSError):
    """A finished result could not be written to its target; where it went instead.

    Parameters
    ----------
    path : Path
        The target.
    reason : str
        Why it failed.
    fallback : Path or None
        Where the result went instead.
    result : object, optional
        The result in memory.

    Attributes
    ----------
    path : Path
        The target that could not be written.
    reason : str
        Why (the system's message, e.g. ``"No space left on device"``).
    fallback : Path or None
        The file that holds the result instead, or None when no fallback could be
        written either.
    result : object
        The result itself, when the writer has one to hand back (e.g. the
        :class:`scmpaper.cellmapping.scm.SCMResult` of ``solve_blocked(out=...)``); None
        otherwise.
    """

    def __init__(self, path: Path, reason: str, fallback: Path | None,
                 result: object = None) -> None:
        self.path, self.reason, self.fallback, self.result = path, reason, fallback, result
        where = (f"the result was saved to {fallback} instead" if fallback is not None else
                 "no fallback file could be written either")
        super().__init__(f"could not write {path} ({reason}); {where}")


@contextmanager
def _temporary(path: Path) -> Iterator[str]:
    """A new empty file named like ``.<name>.XXXX.tmp`` next to `path`, removed on the way
    out unless the body renamed it; removed too when an interruption or an error ends the
    body (the name is held from the moment the file exists)."""
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        os.close(fd)
        yield tmp
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)


def _replace_with(path: Path, fill: Callable[[str], None]) -> Path:
    """Create a temporary file next to `path`, let `fill(name)` write it, rename it over."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with _temporary(path) as tmp:
        fill(tmp)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; these files are for everyone to read
        os.replace(tmp, path)
    return path


def _write_synced(name: str, raw: bytes) -> None:
    """Write `raw` to the file `name` and flush it to the disk (a full disk fails here)."""
    with open(name, "wb") as fh:
        fh.write(raw)
        fh.flush()
        os.fsync(fh.fileno())


def atomic_write(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write `data` to `path` atomically; its folder is created if needed.

    Parameters
    ----------
    path : path-like
        Target file.
    data : bytes or str
        Content; a str is written as UTF-8.

    Returns
    -------
    Path
    """
    raw = data.encode("utf-8") if isinstance(data, str) else data
    return _replace_with(Path(path), lambda tmp: _write_synced(tmp, raw))


def atomic_copy(source: str | os.PathLike, path: str | os.PathLike) -> Path:
    """Copy the file `source` to `path` atomically.

    Parameters
    ----------
    source : path-like
        File to copy.
    path : path-like
        Target file.

    Returns
    -------
    Path
    """
    return _replace_with(Path(path), lambda tmp: shutil.copyfile(source, tmp))


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _make_folder(folder: Path, what: str) -> list[Path]:
    """Make `folder` and its missing parents; the folders made, outermost first."""
    missing = []
    probe = folder
    while not probe.exists():
        if probe.is_symlink():  # exists() follows the link: this one points nowhere
            raise ValueError(f"{what}: {probe} is a link to {os.readlink(probe)}, which does "
                             f"not exist")
        missing.append(probe)
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise ValueError(f"{what}: {probe} is a file, so {folder} cannot be made")
    made = []
    for d in reversed(missing):
        try:
            d.mkdir()
        except OSError as exc:
            _remove_folders(made)
            raise ValueError(f"{what}: cannot make the folder {d} ({_reason(exc)})") from None
        made.append(d)
    return made


def _remove_folders(folders: list[Path]) -> None:
    for d in reversed(folders):
        try:
            d.rmdir()
        except OSError:
            pass


def check_writable(path: str | os.PathLike, what: str) -> Path:
    """`path` as a file that :func:`atomic_write` can write later, verified before any work.

    The folder of `path` is made (with its parents) if missing; a probe named like the
    temporary file of :func:`atomic_write` is created there, written
    (:data:`PROBE_BYTES`), flushed to the disk and removed. A folder made here is removed
    again when the probe fails.

    Parameters
    ----------
    path : path-like
        The file to be written.
    what : str
        The argument's name, for the messages (``"--out"``, ``"out"``).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        If `path` is a folder, its folder cannot be made (a file or a dangling link in the
        way, no permission), its name is too long, or nothing can be written there (a full
        disk, a read-only file system).
    """
    path = Path(path)
    try:
        if path.is_dir():
            raise ValueError(f"{what}: {path} is a folder; the result cannot be written there")
        made = _make_folder(path.parent, what)
    except OSError as exc:  # a name too long for the file system, a loop of links
        raise ValueError(f"{what}: cannot write {path} ({_reason(exc)})") from None
    try:
        with _temporary(path) as probe:
            _write_synced(probe, b"\0" * PROBE_BYTES)
    except OSError as exc:
        _remove_folders(made)
        raise ValueError(f"{what}: cannot write {path} ({_reason(exc)})") from None
    return path


def fallback_path(path: Path, folder: Path | None = None) -> Path:
    """Where :func:`write_result` puts a result that `path` could not take.

    Parameters
    ----------
    path : Path
        The target that failed.
    folder : Path, optional
        The fallback folder (default: the system's temporary folder).

    Returns
    -------
    Path
        ``folder / "scmpaper-<name>-<date>-<time>-<pid><suffix>"``: a new name, never an
        existing file.
    """
    folder = Path(tempfile.gettempdir()) if folder is None else folder
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return folder / f"scmpaper-{path.stem}-{stamp}-{os.getpid()}{path.suffix}"


def write_result(path: str | os.PathLike, data: bytes | str, result: object = None) -> Path:
    """Write a finished result to `path` atomically; if that fails, keep it in a fallback.

    Parameters
    ----------
    path : path-like
        Target file (checked with :func:`check_writable` before the computation).
    data : bytes or str
        The result as written.
    result : object, optional
        The result in memory, handed back in :attr:`NotWritten.result`.

    Returns
    -------
    Path
        `path`.

    Raises
    ------
    NotWritten
        If `path` cannot be written; the result was then written to
        :func:`fallback_path` in the temporary folder or, failing that, in the current
        folder (``fallback`` None when neither could be written).
    """
    path = Path(path)
    try:
        return atomic_write(path, data)
    except OSError as exc:
        reason = _reason(exc)
    for folder in (None, Path.cwd()):
        target = fallback_path(path, folder)
        try:
            atomic_write(target, data)
        except OSError:
            continue
        raise NotWritten(path, reason, target, result)
    raise NotWritten(path, reason, None, result)


def sync_tree(src: Path, dest: Path) -> int:
    """Copy the files of `src` into `dest` that are missing there or differ in size or time.

    Parameters
    ----------
    src : Path
        Folder (or file) to copy.
    dest : Path
        Where it goes.

    Returns
    -------
    int
        Number of files copied.
    """
    pairs = ([(src, dest)] if src.is_file() else
             [(p, dest / p.relative_to(src)) for p in src.rglob("*") if p.is_file()])
    copied = 0
    for a, b in pairs:
        sa = a.stat()
        if b.exists() and (b.stat().st_size, int(b.stat().st_mtime)) == (sa.st_size,
                                                                          int(sa.st_mtime)):
            continue
        atomic_copy(a, b)
        os.utime(b, (sa.st_atime, sa.st_mtime))
        copied += 1
    return copied


__all__ = ["PROBE_BYTES", "NotWritten", "atomic_copy", "atomic_write", "check_writable",
           "fallback_path", "sync_tree", "write_result"]
