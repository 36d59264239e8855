"""The pinned code paths: numpy and numba honour them, and the caches tell them apart."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from nbval.plugin import IPyNbCell

from scmpaper import _arithmetic
from scmpaper._arithmetic import (
    PINNED_BLAS,
    PINNED_CPU,
    code_paths,
    pin,
    pinned,
    pinned_environment,
)

X86 = bool(pinned_environment())
needs_x86 = pytest.mark.skipif(not X86, reason="the pinned paths are x86-64's")

#: Run in a child process: what numpy and numba report of their code paths there.
CHILD = """
import ctypes, json, numba, scipy.linalg
from numpy._core import _multiarray_umath as u
from scmpaper._arithmetic import code_paths, pinned_environment
on = [t for t in u.__cpu_dispatch__ if u.__cpu_features__.get(t)]
blas = []  # the kernels of every OpenBLAS loaded (numpy's and scipy's copies)
for lib in sorted({line.split()[-1] for line in open("/proc/self/maps")
                   if "openblas" in line and line.rstrip().endswith(".so")}):
    for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename",
                 "openblas_get_corename64_", "openblas_get_corename"):
        corename = getattr(ctypes.CDLL(lib), name, None)
        if corename is not None:
            corename.restype = ctypes.c_char_p
            blas.append(corename().decode())
            break
print(json.dumps({"dispatch_on": on, "numba_cpu": numba.config.CPU_NAME, "blas": blas,
                  "pinned": pinned_environment(), "paths": code_paths()}))
"""


def child(env: dict[str, str]) -> dict:
    """What a fresh Python started with `env` (and nothing of ours pinned) reports."""
    base = {k: v for k, v in os.environ.items() if k not in ("NPY_DISABLE_CPU_FEATURES",
                                                             "NUMBA_CPU_NAME",
                                                             "OPENBLAS_CORETYPE")}
    done = subprocess.run([sys.executable, "-c", CHILD], env=base | env, capture_output=True,
                          text=True, check=True)
    assert done.stderr == ""  # numpy's ImportWarning of names it does not dispatch stays hidden
    return json.loads(done.stdout)


@needs_x86
def test_numpy_and_numba_take_the_pinned_paths_in_a_child_process():
    free, pinned = child({}), child(pinned_environment())
    assert free["dispatch_on"], "this CPU has none of numpy's dispatch targets"
    assert pinned["dispatch_on"] == []
    v3 = "NUMBA_CPU_NAME" in pinned_environment()
    assert pinned["numba_cpu"] == (PINNED_CPU if v3 else None)
    if v3:  # OpenBLAS's kernels (read from its own get_corename) are Haswell's in both copies
        assert pinned["blas"] and set(pinned["blas"]) == {PINNED_BLAS}
    # the same recipe in a pinned process: its caches and the book's fingerprint agree
    assert pinned["pinned"] == free["pinned"] == pinned_environment()
    # and cached results are kept apart
    assert pinned["paths"] != free["paths"]
    assert pinned["paths"]["numpy"][1] == []


def test_pin_sets_what_is_missing_and_keeps_what_the_user_set():
    wanted = pinned_environment()
    env = {"NUMBA_CPU_NAME": "generic"}
    new = pin(env)
    assert env["NUMBA_CPU_NAME"] == "generic"
    assert new == {k: v for k, v in wanted.items() if k != "NUMBA_CPU_NAME"}
    assert pin(env) == {}
    assert env == {"NUMBA_CPU_NAME": "generic"} | new


def test_pinned_sets_what_is_missing_for_the_block_only():
    env = {"NUMBA_CPU_NAME": "generic", "HOME": "/home/someone"}
    with pinned(env) as new:
        assert new == {k: v for k, v in pinned_environment().items() if k != "NUMBA_CPU_NAME"}
        assert env == {"NUMBA_CPU_NAME": "generic", "HOME": "/home/someone"} | new
    assert env == {"NUMBA_CPU_NAME": "generic", "HOME": "/home/someone"}
    with pytest.raises(KeyboardInterrupt), pinned(env):
        raise KeyboardInterrupt  # an interrupted block restores the environment too
    assert env == {"NUMBA_CPU_NAME": "generic", "HOME": "/home/someone"}


def test_nothing_is_pinned_off_x86(monkeypatch):
    monkeypatch.setattr(_arithmetic.platform, "machine", lambda: "aarch64")
    assert pinned_environment() == {}
    env: dict[str, str] = {}
    assert pin(env) == {} and env == {}


def _root_conftest():
    """The repository's root conftest.py, imported as a module of its own."""
    spec = importlib.util.spec_from_file_location("root_conftest",
                                                  Path(__file__).parents[1] / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@needs_x86
def test_a_notebooks_kernel_starts_pinned_and_the_rest_of_the_session_does_not(monkeypatch):
    for key in pinned_environment():
        monkeypatch.delenv(key, raising=False)
    hook = _root_conftest().pytest_runtest_setup
    cell = object.__new__(IPyNbCell)  # nbval's cell item: its setup starts the kernel
    during = hook(cell)
    next(during)
    assert all(os.environ.get(k) == v for k, v in pinned_environment().items())
    with pytest.raises(StopIteration):
        next(during)
    assert not any(k in os.environ for k in pinned_environment())  # restored after
    other = hook(object())  # any other test's setup leaves the environment alone
    next(other)
    assert not any(k in os.environ for k in pinned_environment())
    with pytest.raises(StopIteration):
        next(other)


@needs_x86
def test_held_out_reference_keys_differ_between_code_paths():
    script = ("from scmpaper.evaluation.reference import Sobol, fingerprint; "
              "from scmpaper.testing import face_problem; "
              "print(fingerprint(face_problem()[0], (Sobol(4),)))")
    base = {k: v for k, v in os.environ.items() if k not in pinned_environment()}
    keys = [subprocess.run([sys.executable, "-c", script], env=base | env, text=True,
                           capture_output=True, check=True).stdout
            for env in ({}, pinned_environment())]
    assert keys[0] != keys[1] and all(len(k.strip()) == 64 for k in keys)
    assert json.dumps(code_paths())  # JSON-serialisable, as the keys need
