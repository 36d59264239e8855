"""Benchmark: exact batched step objectives vs a per-design python-control loop.

The PID problem of Sect. 4.2 (oscillator (23), law (24), box (25), T_ss = 20 s).

* fast: :func:`scmpaper.control.continuous.step_objectives` on N random designs at once;
* baseline: for a few hundred designs, ``control.step_response`` of each closed
  loop on a fine grid (dt = 1 ms), then t_p, M_p and e_IAE from the samples
  (argmax and the trapezoid rule), one design at a time.

Both run in this process; the script prints designs/s of each, their ratio and
the largest disagreement, which should stay within what the 1 ms grid allows
(t_p within dt, M_p within sup|y''| dt^2 / 8, e_IAE within about 1e-5).

Run: ``python bench/bench_objectives_pid.py [N] [N_LOOP]``.
"""

from __future__ import annotations

import sys
import time

import control
import numpy as np

from scmpaper.control import continuous
from scmpaper.control.continuous import exact
from scmpaper.control.controllers import pid_closed_loop
from scmpaper.control.plants import oscillator

T_SS = 20.0
DT = 1e-3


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


def main(n: int = 100_000, n_loop: int = 200) -> None:
    loops = pid_closed_loop(oscillator(), random_designs(n, seed=1))
    args = (loops.A, loops.B, loops.C, loops.D)
    continuous.step_objectives(*(a[:1000] for a in args), t_final=T_SS)  # warm up
    default_threads = exact.THREADS
    rates = {}
    for threads in sorted({1, default_threads}):
        exact.THREADS = threads
        times, cpu = [], []
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            F = continuous.step_objectives(*args, t_final=T_SS)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        rates[threads] = n / min(times)
        print(f"step_objectives, THREADS={threads}: {n} designs in {min(times):.3f} s "
              f"(best of 3; {min(cpu):.3f} s CPU) -> {rates[threads]:,.0f} designs/s")
    exact.THREADS = default_threads
    fast = max(rates.values())

    rows = np.arange(n_loop)
    t0 = time.perf_counter()
    S = sampled_objectives(loops, rows)
    slow_s = time.perf_counter() - t0
    slow = n_loop / slow_s
    print(f"python-control loop (dt = {DT:g} s): {n_loop} designs in {slow_s:.2f} s "
          f"-> {slow:,.1f} designs/s")
    print(f"ratio: {fast / slow:,.0f}x")

    Fl = F[rows]
    dtp = np.abs(Fl[:, 0] - S[:, 0])
    dmp = Fl[:, 1] - S[:, 1]
    diae = np.abs(Fl[:, 2] - S[:, 2])
    print(f"agreement on {n_loop} designs: |t_p| max {dtp.max():.2e} s "
          f"({np.mean(dtp <= DT):.1%} within dt), M_p exact - sampled in "
          f"[{dmp.min():.1e}, {dmp.max():.1e}], |e_IAE| max {diae.max():.1e}")
    ok = (np.mean(dtp <= DT) > 0.95 and dmp.min() >= -1e-9 and dmp.max() < 1e-4
          and diae.max() < 1e-5)
    print("agreement within grid tolerance:", "yes" if ok else "NO")
    print(f"infinite rows: {np.isinf(F).any(axis=1).sum()} of {n}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
