"""The compiled (numba) kernels of the control half: where they live, threads, warm-up.

Every hot objective has two implementations side by side, each compiled kernel beside its
numpy twin:

========================================  =====================================  ======
numpy (the reference)                     compiled                               family
========================================  =====================================  ======
:mod:`..continuous.modal`                 :mod:`..continuous.modal_kernel`       poles
:mod:`..continuous.exact`                 :mod:`..continuous.exact_kernel`       t_p, M_p, e_IAE
:mod:`..continuous.sampled`               :mod:`..continuous.sampled_kernel`     ISE ... u_max
:mod:`..frequency`                        :mod:`..frequency_kernel`              margins, M_s
:mod:`..controllers`                      :mod:`..controllers_kernel`            closed loops
:mod:`..lqr_delay` (``backend="numpy"``)  :mod:`..lqr_delay_kernel`              Sect. 4.1
========================================  =====================================  ======

``"numpy"``
    batched array code, exact, easy to read and to check against python-control and scipy.
``"compiled"`` (the default)
    the same algorithms written one design at a time and compiled with numba: no
    temporaries, no Python overhead per step. Their results agree with the numpy path to
    rounding (see the tests), and every row a kernel cannot treat (a nearly defective loop,
    an order above the kernel's) goes to the numpy path.

Choose per call (``backend=`` of the objective functions) or per problem (the ``backend``
field of :class:`scmpaper.problems.base.Problem`); the choice travels down as an argument.
The default implementation and the thread count live in the package's one switch,
:mod:`scmpaper._backend` (``set_threads``, ``threads``, ``set_default_backend``),
re-exported here for the callers of the control half.

Compilation. Each kernel is compiled on first use and cached on disk (numba's
``cache=True``, in ``__pycache__`` beside its module or in ``NUMBA_CACHE_DIR``), so a new
process loads it instead of compiling it again; :func:`warm_up` compiles (or loads) every
kernel of the control half and reports the seconds each took.

Buffers. The kernels allocate nothing; :func:`scmpaper._backend.scratch` hands each thread
its own buffers and keeps them for the next call on that thread, so a call for one design
allocates no workspace.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from ..._backend import BACKENDS, BLOCK, check_backend, run_blocks, scratch, set_threads, threads


def _kernels() -> dict[str, Callable[[], None]]:
    """Each compiled kernel's warm-up, by name (numba is imported here, on first use)."""
    from .. import lqr_delay, pid_loops
    from ..continuous import exact, sampled

    return {"continuous.step_objectives": exact.warm_up,
            "continuous.sampled_step_objectives": sampled.warm_up,
            "pid_loops.objectives": pid_loops.warm_up,
            "lqr_delay.objectives": lqr_delay.warm_up}


def warm_up() -> dict[str, float]:
    """Compile (or load from the on-disk cache) every compiled kernel of the control half.

    Returns
    -------
    dict of str to float
        Seconds each kernel took to become ready, by name: the compile time on the
        first run on a machine, the cache load time afterwards.
    """
    out = {}
    for name, fun in _kernels().items():
        t0 = time.perf_counter()
        fun()
        out[name] = time.perf_counter() - t0
    return out


__all__ = ["BACKENDS", "BLOCK", "check_backend", "run_blocks", "scratch",
           "set_threads", "threads", "warm_up"]
