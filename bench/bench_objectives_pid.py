"""Benchmark: the Sect. 4.2 objectives, compiled kernel against the numpy path, same run.

The PID problem of Sect. 4.2 (oscillator (23), law (24), box (25), T_ss = 20 s).

* compile: :func:`scmpaper.control.kernels.warm_up` in two fresh subprocesses sharing an
  empty numba cache directory: the first compiles, the second loads from the cache;
* throughput: :func:`scmpaper.control.continuous.step_objectives` on N random designs,
  ``backend="numpy"`` on one thread, ``backend="compiled"`` on one and on two threads
  (:func:`scmpaper.control.kernels.set_threads`, the one thread knob of both); best of 3,
  wall and CPU seconds; the ratio compiled / numpy on one thread;
* agreement of the two backends on the N designs (what tests/test_kernels.py asserts);
* the brute force of Sect. 4.2 (1,481,760 centres, ``reproduce.brute_force(pid_oscillator(),
  refine=(7, 7, 7))``) end to end with the default (compiled) backend;
* baseline: for a few hundred designs, ``control.step_response`` of each closed loop on a
  fine grid (dt = 1 ms), then t_p, M_p and e_IAE from the samples, one design at a time.

Run: ``python bench/bench_objectives_pid.py [N] [N_LOOP]``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

import control
import numpy as np

from scmpaper.control import continuous, kernels
from scmpaper.control.controllers import pid_closed_loop
from scmpaper.control.plants import oscillator

T_SS = 20.0
DT = 1e-3
_WARM = ("import json, time; t0 = time.perf_counter(); "
         "from scmpaper.control import kernels; import scmpaper.cellmapping.compiled as cm; "
         "t1 = time.perf_counter(); w = kernels.warm_up(); t2 = time.perf_counter(); "
         "cm.warm_up(); w['cellmapping.compiled'] = time.perf_counter() - t2; "
         "w['import'] = t1 - t0; print(json.dumps(w))")


def random_designs(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(10, 50, n), rng.uniform(1, 30, n), rng.uniform(1, 2, n)])


def sampled_objectives(loops, rows) -> np.ndarray:
    """The straightforward way: simulate each design on a fine grid, read off the objectives."""
    t = np.linspace(0.0, T_SS, int(round(T_SS / DT)) + 1)
    out = np.empty((len(rows), 3))
    for k, i in enumerate(rows):  # deliberately one design at a time
        y = control.step_response(loops.system(int(i)), t).outputs[0, 0]
        out[k] = (t[np.argmax(y)], max(0.0, y.max() - 1.0), np.trapezoid(np.abs(1.0 - y), t))
    return out


def compile_times() -> list[dict]:
    """warm_up() in two fresh processes over one empty cache: compile, then cache load."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        return [json.loads(subprocess.run([sys.executable, "-c", _WARM], env=env, check=True,
                                          capture_output=True, text=True).stdout)
                for _ in range(2)]


def timed(f, repeat: int = 3) -> tuple[float, float]:
    """Best wall and CPU seconds of f()."""
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        f()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return min(wall), min(cpu)


def main(n: int = 100_000, n_loop: int = 200) -> None:
    first, again = compile_times()
    for label, w in (("first use (compile)", first), ("new process (cache)", again)):
        parts = ", ".join(f"{k} {v:.2f} s" for k, v in w.items() if k != "import")
        print(f"kernels, {label}: {parts} (import {w['import']:.2f} s)")

    loops = pid_closed_loop(oscillator(), random_designs(n, seed=1))
    args = (loops.A, loops.B, loops.C, loops.D)
    kernels.warm_up()
    continuous.step_objectives(*(a[:1000] for a in args), t_final=T_SS, backend="numpy")
    kernels.set_threads(1)
    w_np, c_np = timed(lambda: continuous.step_objectives(*args, t_final=T_SS,
                                                          backend="numpy"))
    print(f"numpy path, 1 thread  : {n} designs in {w_np:.3f} s ({c_np:.3f} s CPU) = "
          f"{1e6 * w_np / n:6.2f} us/design, {n / w_np:10,.0f} designs/s")
    rates = {}
    for t in (1, 2):
        kernels.set_threads(t)
        w, c = timed(lambda: continuous.step_objectives(*args, t_final=T_SS,
                                                        backend="compiled"))
        rates[t] = (w, c)
        print(f"compiled, {t} thread{'s' if t > 1 else ' '} : {n} designs in {w:.3f} s "
              f"({c:.3f} s CPU) = {1e6 * w / n:6.2f} us/design, {n / w:10,.0f} designs/s")
    kernels.set_threads(None)
    print(f"ratio compiled / numpy, one thread: {w_np / rates[1][0]:.1f}x wall, "
          f"{c_np / rates[1][1]:.1f}x CPU; two threads: {w_np / rates[2][0]:.1f}x wall")

    F = continuous.step_objectives(*args, t_final=T_SS, backend="compiled")
    Fn = continuous.step_objectives(*args, t_final=T_SS, backend="numpy")
    same_inf = np.array_equal(np.isinf(F).any(axis=1), np.isinf(Fn).any(axis=1))
    ok = np.isfinite(Fn).all(axis=1)
    d = np.abs(F[ok] - Fn[ok])
    rel = d / np.maximum(np.abs(Fn[ok]), 1e-300)
    print(f"agreement on {n} designs: same infinite rows {same_inf}; max relative t_p "
          f"{rel[:, 0].max():.1e}, e_IAE {rel[:, 2].max():.1e}; max |M_p| difference "
          f"{d[:, 1].max():.1e}")

    from scmpaper.paper import pid_oscillator, reproduce

    t0 = time.perf_counter()
    truth = reproduce.brute_force(pid_oscillator(), refine=(7, 7, 7))
    t_bf = time.perf_counter() - t0
    print(f"brute force Sect. 4.2, {truth.n_evaluations:,} centres, end to end: {t_bf:.2f} s "
          f"({truth.cells.size:,} non-dominated, {truth.n_infinite} infinite)")

    rows = np.arange(n_loop)
    t0 = time.perf_counter()
    S = sampled_objectives(loops, rows)
    slow_s = time.perf_counter() - t0
    print(f"python-control loop (dt = {DT:g} s): {n_loop} designs in {slow_s:.2f} s "
          f"-> {n_loop / slow_s:,.1f} designs/s; ratio compiled (2 threads) / loop: "
          f"{(n / rates[2][0]) / (n_loop / slow_s):,.0f}x")
    Fl = F[rows]
    dtp = np.abs(Fl[:, 0] - S[:, 0])
    dmp = Fl[:, 1] - S[:, 1]
    diae = np.abs(Fl[:, 2] - S[:, 2])
    ok = (np.mean(dtp <= DT) > 0.95 and dmp.min() >= -1e-9 and dmp.max() < 1e-4
          and diae.max() < 1e-5)
    print(f"agreement with python-control on {n_loop} designs: |t_p| max {dtp.max():.2e} s "
          f"({np.mean(dtp <= DT):.1%} within dt), M_p exact - sampled in "
          f"[{dmp.min():.1e}, {dmp.max():.1e}], |e_IAE| max {diae.max():.1e}; within the "
          f"grid tolerance: {'yes' if ok else 'NO'}")
    print(f"infinite rows: {np.isinf(F).any(axis=1).sum()} of {n}; load average "
          f"{os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
