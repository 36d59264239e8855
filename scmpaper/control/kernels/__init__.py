"""Compiled (numba) kernels of the control half, and how many threads they use.

Two implementations of the hot objectives exist side by side:

``"numpy"``
    The vectorised reference (:mod:`scmpaper.control.continuous.exact`,
    :mod:`scmpaper.control.digital`, :mod:`scmpaper.control.lqr`): batched array code,
    exact, easy to read and to check.
``"compiled"`` (the default)
    The same algorithms written one design at a time and compiled with numba
    (:mod:`.continuous`, :mod:`.digital`): no temporaries, no Python overhead per step,
    about ten times the throughput on one thread. Their results agree with the numpy path
    to rounding (see the tests), and every row a kernel cannot treat (a nearly defective
    loop, an order above the kernel's) goes to the numpy path.

Choose per call (``backend=`` of :func:`scmpaper.control.continuous.step_objectives`,
:func:`scmpaper.control.digital.step_objectives`) or per problem (the ``backend`` field of
:class:`scmpaper.problems.base.Problem`).

Threads. The kernels release the GIL; a large batch is cut into blocks of
:data:`BLOCK` designs that run on :func:`threads` Python threads at once (not numba's
``prange``, so the kernels are safe to call from several threads and after a fork, whatever
numba threading layer is installed). The count is, in this order: the last
:func:`set_threads`, the environment variable ``SCMPAPER_THREADS``, numba's
``NUMBA_NUM_THREADS`` (all cores unless set). ``numba.set_num_threads`` has no effect here.

Compilation. Each kernel is compiled on first use and cached on disk (numba's
``cache=True``, in ``__pycache__`` beside this package or in ``NUMBA_CACHE_DIR``), so a new
process loads it instead of compiling it again; :func:`warm_up` compiles (or loads) every
kernel and reports the seconds each took.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..._checks import one_of

#: The implementations of the objectives.
BACKENDS = ("numpy", "compiled")
#: The default implementation.
DEFAULT_BACKEND = "compiled"
#: Designs per block handed to one thread.
BLOCK = 4096

_threads: int | None = None


def check_backend(backend: str | None, name: str = "backend") -> str:
    """The backend name, checked; None means :data:`DEFAULT_BACKEND`.

    Parameters
    ----------
    backend : {"numpy", "compiled"} or None
        Implementation of the objectives.
    name : str
        Name of the argument in the error message.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If `backend` is not one of :data:`BACKENDS`.
    """
    return one_of(DEFAULT_BACKEND if backend is None else backend, BACKENDS, name)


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
    blocks = [slice(lo, min(n, lo + block)) for lo in range(0, n, block)]
    workers = min(threads(), len(blocks))
    if workers <= 1:
        for b in blocks:
            fun(b)
        return
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(fun, blocks))


def warm_up() -> dict[str, float]:
    """Compile (or load from the on-disk cache) every compiled kernel of the package.

    Returns
    -------
    dict of str to float
        Seconds each kernel took to become ready, by name: the compile time on the
        first run on a machine, the cache load time afterwards.
    """
    from . import continuous, digital

    out = {}
    for name, fun in (("continuous.step_objectives", continuous.warm_up),
                      ("digital.lqr_delay_objectives", digital.warm_up)):
        t0 = time.perf_counter()
        fun()
        out[name] = time.perf_counter() - t0
    return out


__all__ = ["BACKENDS", "BLOCK", "DEFAULT_BACKEND", "check_backend", "run_blocks",
           "set_threads", "threads", "warm_up"]
