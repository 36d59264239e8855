"""Which code paths the arithmetic takes on this CPU, and how to make them every CPU's.

numpy picks SIMD code paths for the CPU it runs on when it is imported (its runtime
dispatch), OpenBLAS picks its kernels for the CPU when loaded, and numba compiles for the
host CPU. Paths for different CPUs can differ in the last bit of a result, or in the order
a sort leaves equal keys in. One run of the package's own kernels never notices. An
evolutionary run does: one different comparison sends it down another path, and a long
run's archive (and a held-out reference built from it) comes out different. So does
explore's walk along the front, whose linear algebra is OpenBLAS's. Measured here, on
one AMD CPU with AVX-512, with the same code and packages:

* notebook 06's reference at q = 5 (its NSGA-II archive): 22,425 non-dominated designs
  with numpy's paths for this CPU, 22,562 with numpy's AVX-512 features switched off,
  and 21,749 with numpy's dispatch off, whatever else was varied below; the CI's machine
  gave 22,926 with its own paths;
* explore at q = 5 and 22,553 evaluations, with numpy's dispatch off: 22,392 evaluations
  spent with OpenBLAS's Haswell kernels (this CPU's own choice) and 22,396 with its
  SkylakeX kernels (an Intel CPU's with AVX-512); the same count but another front with
  glibc's libm told not to use its FMA code.

:func:`pinned_environment` names the environment that takes the same paths on every
x86-64 CPU with the x86-64-v3 features (AVX2, FMA; every server CPU since 2013):
numpy's dispatch off (``NPY_DISABLE_CPU_FEATURES``, read once at import), OpenBLAS's
Haswell kernels (``OPENBLAS_CORETYPE``, both numpy's and scipy's copy) and numba compiling
for x86-64-v3 (``NUMBA_CPU_NAME``). glibc's libm needs no variable: it takes its FMA code
on every such CPU. The notebooks' checks and their stored outputs are executed in it
(:func:`pin`, :func:`pinned`): ``pytest``'s notebook regression, ``scmpaper references``
and ``scmpaper render``, and the benchmarks whose rows notebook 04 runs again
(:func:`restart_pinned`).
Interactive sessions keep the fastest paths of their CPU; where an evolutionary run is
long (notebook 06 at q = 5 and 6) what they print can then differ from the stored
outputs.

:func:`code_paths` describes the paths in effect, for the keys of cached results (a
result made on one path is not reused on another).

This is a bottom module: it imports no layer of the package (and not numba itself).
"""

from __future__ import annotations

import os
import platform
import sys
from collections.abc import Iterator, MutableMapping
from contextlib import contextmanager

import numpy as np

#: The CPU the pinned environment has numba compile for (LLVM's name of the x86-64-v3 level).
PINNED_CPU = "x86-64-v3"
#: The OpenBLAS kernels of the pinned environment (those of the x86-64-v3 level).
PINNED_BLAS = "Haswell"
#: numpy's names of the x86-64 extensions beyond its baseline: all are switched off.
_EXTENSIONS = ("X86_V3", "X86_V4", "AVX", "AVX2", "F16C", "FMA3", "FMA4", "XOP", "BMI", "BMI2",
               "LZCNT", "MOVBE", "GFNI", "VAES", "VPCLMULQDQ", "AVX512F", "AVX512CD",
               "AVX512ER", "AVX512PF", "AVX5124FMAPS", "AVX5124VNNIW", "AVX512VPOPCNTDQ",
               "AVX512VL", "AVX512BW", "AVX512DQ", "AVX512VNNI", "AVX512IFMA", "AVX512VBMI",
               "AVX512VBMI2", "AVX512BITALG", "AVX512FP16", "AVX512BF16", "AVX512_KNL",
               "AVX512_KNM", "AVX512_SKX", "AVX512_CLX", "AVX512_CNL", "AVX512_ICL",
               "AVX512_SPR")


def _numpy_features() -> tuple[dict[str, bool], list[str]]:
    """numpy's CPU features (as switched on or off here) and its dispatch targets."""
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # numpy 1.x
        from numpy.core import _multiarray_umath as umath  # type: ignore[no-redef]
    return dict(umath.__cpu_features__), list(umath.__cpu_dispatch__)


def _host_has_x86_64_v3() -> bool:
    """Whether the CPU itself has AVX2 and FMA (LLVM's reading, whatever numpy was told)."""
    from llvmlite import binding

    features = binding.get_host_cpu_features()
    return bool(features.get("avx2") and features.get("fma"))


def pinned_environment() -> dict[str, str]:
    """The environment variables that make numpy's, OpenBLAS's and numba's paths every CPU's.

    The same in every process on this machine, pinned or not.

    Returns
    -------
    dict of str to str
        ``NPY_DISABLE_CPU_FEATURES``: numpy's dispatch targets and every x86-64 extension
        numpy knows (it ignores the ones that are not dispatch targets, with an
        ImportWarning that is not shown by default); where the CPU has the x86-64-v3
        features, ``OPENBLAS_CORETYPE``: :data:`PINNED_BLAS`, and ``NUMBA_CPU_NAME``:
        :data:`PINNED_CPU`. Empty on a CPU that is not x86-64 (its paths are not those
        of the stored outputs anyway).
    """
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return {}
    features, dispatch = _numpy_features()
    known = [f for f in _EXTENSIONS if f in features and f not in dispatch]
    env = {"NPY_DISABLE_CPU_FEATURES": " ".join(dispatch + known)}
    if _host_has_x86_64_v3():
        env |= {"OPENBLAS_CORETYPE": PINNED_BLAS, "NUMBA_CPU_NAME": PINNED_CPU}
    return env


def pin(environ: MutableMapping[str, str] | None = None) -> dict[str, str]:
    """Put :func:`pinned_environment` into `environ` for the processes started from it.

    A variable already set is left as it is (a user's own choice wins). It takes effect
    in processes started afterwards: numpy reads its variable once, when imported.

    Parameters
    ----------
    environ : mutable mapping, optional
        Default ``os.environ``.

    Returns
    -------
    dict of str to str
        The variables that were set.
    """
    environ = os.environ if environ is None else environ
    new = {k: v for k, v in pinned_environment().items() if k not in environ}
    environ.update(new)
    return new


@contextmanager
def pinned(environ: MutableMapping[str, str] | None = None) -> Iterator[dict[str, str]]:
    """:func:`pin` for the processes started inside the block, then `environ` as it was.

    Parameters
    ----------
    environ : mutable mapping, optional
        Default ``os.environ``.

    Yields
    ------
    dict of str to str
        The variables that were set (and are removed again when the block ends).
    """
    environ = os.environ if environ is None else environ
    new = pin(environ)
    try:
        yield new
    finally:
        for key in new:
            environ.pop(key, None)


def restart_pinned() -> None:
    """Start this script again in the pinned environment, unless it already runs in it.

    For the scripts whose results the notebooks reproduce (``bench/bench_explore.py``
    writes the rows that notebook 04's runs are checked against): numpy reads its variable
    when imported, so only a new process takes the pinned paths. The command line, the
    working folder and the rest of the environment stay as they are.
    """
    if pin():
        sys.stdout.flush()
        os.execv(sys.executable, [sys.executable, *sys.argv])


def code_paths() -> dict[str, object]:
    """The code paths this process's arithmetic takes: numpy's, OpenBLAS's and numba's.

    Returns
    -------
    dict
        ``numpy``: the version and the dispatch targets in use (those this CPU has and
        that are not switched off); ``openblas``: ``OPENBLAS_CORETYPE``, or ``"own"``
        (its choice for the CPU); ``numba_cpu``: ``NUMBA_CPU_NAME``, or ``"host"``.
    """
    features, dispatch = _numpy_features()
    return {"numpy": [np.__version__, [t for t in dispatch if features.get(t)]],
            "openblas": os.environ.get("OPENBLAS_CORETYPE") or "own",
            "numba_cpu": os.environ.get("NUMBA_CPU_NAME") or "host"}


__all__ = ["PINNED_BLAS", "PINNED_CPU", "code_paths", "pin", "pinned", "pinned_environment",
           "restart_pinned"]
