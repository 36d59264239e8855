"""The book's execution cache and why it can be trusted: the package stamp and checksums.

jupyter-cache keys an executed notebook by its code only, but the outputs also depend on
the installed package and on ``data/``. Before a build, :func:`verify_cache` compares the
cache's stamp with :func:`package_fingerprint` (the package's files, ``data/`` and the
kernels' configuration :data:`KERNEL_CONFIG`) and empties a cache made by another package;
it drops every cached notebook that is missing or differs from the checksum
:func:`record_checksums` wrote when it was executed.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Callable
from pathlib import Path

from .._arithmetic import pinned_environment
from .._files import atomic_write

#: The jupyter-cache folder inside the build folder.
CACHE = ".jupyter_cache"
#: The package fingerprint the execution cache was made with, written before execution.
STAMP = "package.sha256"
#: Checksums of the executed notebooks in the execution cache, by their jupyter-cache key.
CHECKSUMS = "cache-checksums.json"
#: Kernel configuration of the book's kernels (``ipython_kernel_config.py``).
KERNEL_CONFIG = """\
c.IPKernelApp.exec_lines = ["import scmpaper.show.render as _r; _r.use_static_renderer(); del _r"]
c.IPKernelApp.log_level = "ERROR"
"""


#: The build's own machinery: no notebook imports it, so it does not enter the fingerprint
#: (the kernels' configuration, which does shape the outputs, enters it as text).
BUILD_MODULES = ("app/book.py", "app/sphinx_ext.py", "app/cli.py", "app/notebooks.py",
                 "app/references.py", "app/api_reference.py", "app/nbval_scripts.py",
                 "app/build_report.py", "app/execution_cache.py")


def package_fingerprint() -> str:
    """SHA-256 of what the notebooks' outputs depend on besides their own code.

    Returns
    -------
    str
        Hex digest over the relative path and content of every ``*.py`` and ``*.js`` file
        of the installed ``scmpaper`` package but the build's own (:data:`BUILD_MODULES`),
        the kernels' configuration (:data:`KERNEL_CONFIG`), their environment's code
        paths (:func:`scmpaper._arithmetic.pinned_environment`) and every file of ``data/``.
    """
    import scmpaper

    from .results import DATA

    h = hashlib.sha256(KERNEL_CONFIG.encode())
    h.update(json.dumps(pinned_environment(), sort_keys=True).encode())
    package = Path(scmpaper.__file__).parent
    files = [(p, p.relative_to(package)) for p in sorted(package.rglob("*"))
             if p.suffix in (".py", ".js")
             and p.relative_to(package).as_posix() not in BUILD_MODULES]
    files += [(p, Path("data") / p.name) for p in sorted(Path(DATA).glob("*")) if p.is_file()]
    for p, rel in files:
        h.update(rel.as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _cache_entries(cache: Path) -> list[tuple[int, str, Path]]:
    """(pk, uri, executed notebook) of every record of the jupyter-cache in `cache`."""
    from jupyter_cache import get_cache

    c = get_cache(cache)
    return [(r.pk, r.uri, c._get_notebook_path_cache(r.hashkey)) for r in
            c.list_cache_records()]


def record_checksums(cache: Path) -> int:
    """Write the checksums of the executed notebooks of the cache in `cache` beside it.

    Parameters
    ----------
    cache : Path
        The jupyter-cache folder (``build/.jupyter_cache``).

    Returns
    -------
    int
        The notebooks the cache holds.
    """
    if not cache.exists():
        return 0
    sums = {str(nb.relative_to(cache)): _sha256(nb) for _, _, nb in _cache_entries(cache)
            if nb.is_file()}
    atomic_write(cache.parent / CHECKSUMS, json.dumps({"format": 1, "notebooks": sums},
                                                      indent=1) + "\n")
    return len(sums)


def verify_cache(build: Path, fresh: bool, progress: Callable[[str], None]) -> bool:
    """Check the execution cache before a build; write the package stamp first.

    A cache made by another package (its stamp differs or is missing) is emptied. A cache
    whose database cannot be read is emptied, and a cached notebook that is missing or
    differs from its checksum (:func:`record_checksums`) is dropped, each with one line
    naming the file: such a notebook is executed again, its outputs never used. Then the
    stamp of this package is written, before any execution, so that an interrupted build
    leaves a cache the next one recognises and resumes.

    Parameters
    ----------
    build : Path
        The build folder.
    fresh : bool
        Empty the cache whatever it holds.
    progress : callable
        Receives the lines.

    Returns
    -------
    bool
        Whether every page must be read again (a fresh build).
    """
    cache, stamp, fingerprint = build / CACHE, build / STAMP, package_fingerprint()
    empty = fresh
    if cache.exists() and not fresh:
        made_by = stamp.read_text().strip() if stamp.exists() else None
        if made_by != fingerprint:
            progress("the package changed since the last build: every notebook runs again")
            empty = True
        else:
            empty, dropped = _drop_damaged(cache, progress)
            fresh = dropped  # their pages are read again; the other notebooks stay cached
    if empty:
        shutil.rmtree(cache, ignore_errors=True)
        (build / CHECKSUMS).unlink(missing_ok=True)
    atomic_write(stamp, fingerprint + "\n")
    return fresh or empty


def _drop_damaged(cache: Path, progress: Callable[[str], None]) -> tuple[bool, bool]:
    """Drop the cache's unusable entries: (whether the whole cache must go, whether any went)."""
    try:
        entries = _cache_entries(cache)
        sums = json.loads((cache.parent / CHECKSUMS).read_text())["notebooks"] \
            if (cache.parent / CHECKSUMS).exists() else {}
    except Exception as exc:  # noqa: BLE001 - sqlite, sqlalchemy and JSON errors alike
        progress(f"the execution cache {cache / 'global.db'} is damaged "
                 f"({type(exc).__name__}); it is rebuilt: every notebook runs again")
        return True, True
    bad = []
    for pk, uri, nb in entries:
        if not nb.is_file():
            why = "is missing"
        elif sums.get(str(nb.relative_to(cache))) != _sha256(nb):
            why = "differs from its checksum (edited, or cached by an interrupted build)"
        else:
            continue
        progress(f"cached notebook {nb} {why}: {Path(uri).stem} runs again")
        bad.append(pk)
    if bad:
        from jupyter_cache import get_cache
        from jupyter_cache.cache.db import NbCacheRecord

        c = get_cache(cache)
        for pk, _, nb in entries:
            if pk in bad:
                shutil.rmtree(nb.parent, ignore_errors=True)
        NbCacheRecord.remove_records(bad, c.db)  # the records too, their files gone or not
    return False, bool(bad)


__all__ = ["BUILD_MODULES", "CACHE", "CHECKSUMS", "KERNEL_CONFIG", "STAMP", "package_fingerprint",
           "record_checksums", "verify_cache"]
