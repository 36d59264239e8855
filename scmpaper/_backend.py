"""The one implementation switch of the package: compiled kernels or the numpy reference.

Both halves of the package have two implementations of their hot loops side by side:

``"compiled"`` (the default)
    numba kernels, one design (or one cell) at a time, compiled on first use and cached
    on disk: the objectives of the control half, the cell map and the non-dominance
    filter of the method half.
``"numpy"``
    the vectorised reference code: batched array operations, easy to read and to check.
    Both give the same numbers to rounding (see the tests); rows a kernel cannot treat
    always go to the numpy code.

This module is the single home of that choice, of the thread count of the kernels and
of their numba options. Like python-control's ``config.defaults``, the default is read
once by the call a user makes (``solve(..., backend=None)`` or a problem builder) and
then **passed down explicitly**: nothing deep in the stack reads a module global.

Threads. The kernels release the GIL; a large batch is cut into blocks that run on
:func:`threads` Python threads. The count is, in this order: the last :func:`set_threads`,
the environment variable ``SCMPAPER_THREADS``, numba's ``NUMBA_NUM_THREADS``, all cores.

This is a bottom module: it imports no layer of the package (and not numba itself).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Hashable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from ._checks import one_of

#: The implementations, by name.
BACKENDS = ("compiled", "numpy")
#: numba options shared by every kernel of the package: cached on disk, the GIL released,
#: numpy's error model (a division by zero gives inf, not an exception), no runtime.
JIT = {"cache": True, "nogil": True, "error_model": "numpy", "_nrt": False}
#: Designs per block handed to one thread by :func:`run_blocks`.
BLOCK = 4096

_default = "compiled"
_threads: int | None = None


def default_backend() -> str:
    """The implementation used when a call names none (``"compiled"`` unless changed).

    Returns
    -------
    str
    """
    return _default


def set_default_backend(backend: str) -> None:
    """Change the default implementation for the calls made from now on.

    Parameters
    ----------
    backend : {"compiled", "numpy"}
        The new default.

    Raises
    ------
    ValueError
        If `backend` is not one of :data:`BACKENDS`.
    """
    global _default
    _default = one_of(backend, BACKENDS, "backend")


def check_backend(backend: str | None, name: str = "backend") -> str:
    """The backend name, checked; None means :func:`default_backend`.

    Parameters
    ----------
    backend : {"compiled", "numpy"} or None
        Implementation.
    name : str
        Name of the argument in the error message.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If `backend` is not one of :data:`BACKENDS`.

    Examples
    --------
    >>> check_backend(None)
    'compiled'
    >>> check_backend("numpy")
    'numpy'
    """
    return one_of(_default if backend is None else backend, BACKENDS, name)


def set_threads(n: int | None) -> None:
    """Set how many threads the compiled kernels use (None: back to the default).

    Parameters
    ----------
    n : int or None
        A whole number >= 1, or None for ``SCMPAPER_THREADS`` / ``NUMBA_NUM_THREADS``
        / all cores.

    Raises
    ------
    ValueError
        If `n` is not a whole number >= 1.
    """
    global _threads
    if n is not None and (isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1):
        raise ValueError(f"n must be a whole number >= 1 or None; got {n!r}")
    _threads = None if n is None else int(n)


def threads() -> int:
    """Number of threads of the compiled kernels (see the module docstring).

    Returns
    -------
    int
    """
    if _threads is not None:
        return _threads
    for var in ("SCMPAPER_THREADS", "NUMBA_NUM_THREADS"):
        value = os.environ.get(var, "")
        if value.strip().isdigit() and int(value) >= 1:
            return int(value)
    return os.cpu_count() or 1


def run_blocks(fun: Callable[[slice], None], n: int, block: int = BLOCK) -> None:
    """Call ``fun(rows)`` on consecutive slices of ``range(n)``, on :func:`threads` threads.

    Parameters
    ----------
    fun : callable
        ``fun(slice)`` does the work of those rows (writing into arrays it closes over);
        it should release the GIL (a compiled kernel with ``nogil=True``).
    n : int
        Number of rows.
    block : int
        Rows per call.
    """
    if n <= block:  # one block: on this thread, without asking for threads
        if n > 0:
            fun(slice(0, n))
        return
    blocks = [slice(lo, min(n, lo + block)) for lo in range(0, n, block)]
    workers = min(threads(), len(blocks))
    if workers <= 1:
        for b in blocks:
            fun(b)
        return
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(fun, blocks))


_local = threading.local()


def scratch(key: Hashable, make: Callable[[], Any]) -> Any:
    """The buffers `key` of the calling thread: ``make()`` on the first call, kept after.

    Parameters
    ----------
    key : hashable
        What the buffers are for (a kernel and its sizes).
    make : callable
        Allocates them.

    Returns
    -------
    object
        What `make` returned on this thread's first call with `key`.
    """
    cache = getattr(_local, "buffers", None)
    if cache is None:
        cache = _local.buffers = {}
    found = cache.get(key)
    if found is None:
        found = cache[key] = make()
    return found
