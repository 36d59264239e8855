"""Batched objectives of the Sect. 4.1 LQR problem against a per-design loop.

Batched: ``lqr_foptd().evaluate`` on ~2e4 random designs of the box (22), with the
compiled kernel (the default backend, one and two threads) and the numpy path.
Loop: per design, scipy's ``solve_discrete_are`` on the 12-state extended
system, the gain formula, a time-stepping simulation of the closed loop and
the objectives of the sampled response (what one would write without the
package), on a few hundred designs.

BLAS is pinned to one thread (set OPENBLAS_NUM_THREADS etc. before running to
override): every matrix here is tiny, and on a shared machine threaded BLAS on
12 x 12 matrices mostly measures thread contention.

Run: ``python bench/bench_objectives_lqr.py [n_batched] [n_loop]``
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

from scmpaper.control import kernels, lqr  # noqa: E402
from scmpaper.paper import lqr_foptd  # noqa: E402


def loop_objectives(problem, X: np.ndarray) -> np.ndarray:
    """The straightforward baseline: one DARE and one simulation loop per design."""
    Az, Bz, Ez, Cz = problem.Az, problem.Bz, problem.Ez[:, 0], problem.Cz
    s, S, dt, n_steps = 2, Az.shape[0], problem.dt, problem.n_steps
    F = np.empty((X.shape[0], 3))
    for i, x in enumerate(X):
        Q = np.zeros((S, S))
        Q[np.arange(s), np.arange(s)] = x[:s]
        R = np.array([[x[s]]])
        P = scipy.linalg.solve_discrete_are(Az, Bz, Q, R)
        K = np.linalg.solve(R + Bz.T @ P @ Bz, Bz.T @ P @ Az)
        Acl = Az - Bz @ K
        w = np.zeros(S)
        y = np.empty(n_steps + 1)
        y[0] = 0.0
        for k in range(n_steps):
            w = Acl @ w + Ez
            y[k + 1] = Cz @ w
        if np.abs(np.linalg.eigvals(Acl)).max() >= 1 or np.abs(1 - y[-10:]).max() > 0.02:
            F[i] = np.inf
            continue
        e = np.abs(1.0 - y)
        k_peak = int(np.argmax(y >= y.max() - 1e-9))
        F[i] = [k_peak * dt, max(0.0, y.max() - 1.0), dt * (e.sum() - 0.5 * (e[0] + e[-1]))]
    return F


def best_cpu(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        f()
        times.append(time.process_time() - t0)
    return min(times)


def best_time(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(n_batched: int = 20_000, n_loop: int = 300) -> None:
    problem = lqr_foptd()
    rng = np.random.default_rng(0)
    lo, hi = problem.bounds.T
    X = lo + (hi - lo) * rng.random((n_batched, problem.n_var))

    kernels.set_threads(1)
    problem.evaluate(X[:100])  # warm up (loads the compiled kernel)
    t_batch = best_time(lambda: problem.evaluate(X), repeat=5)
    c_batch = best_cpu(lambda: problem.evaluate(X), repeat=3)
    problem.backend = "numpy"
    problem.evaluate(X[:100])
    t_numpy = best_time(lambda: problem.evaluate(X), repeat=5)
    c_numpy = best_cpu(lambda: problem.evaluate(X), repeat=3)
    F_numpy = problem.evaluate(X)
    problem.backend = "compiled"
    kernels.set_threads(2)
    t_two = best_time(lambda: problem.evaluate(X), repeat=5)
    kernels.set_threads(None)
    F_comp = problem.evaluate(X)
    t_loop = best_time(lambda: loop_objectives(problem, X[:n_loop]), repeat=2)

    # the gains alone: the structured (predictor) path that evaluate uses, and the full
    # 12 x 12 doubling (SDA) it replaces
    S = problem.Az.shape[0]
    Q = np.zeros((n_batched, S, S))
    Q[:, 0, 0], Q[:, 1, 1] = X[:, 0], X[:, 1]
    R = X[:, 2:, None]
    t_auto = best_time(lambda: lqr.dlqr(problem.Az, problem.Bz, Q, R), repeat=3)
    t_sda = best_time(lambda: lqr.dlqr(problem.Az, problem.Bz, Q, R, method="sda"), repeat=2)
    dK = np.abs(lqr.dlqr(problem.Az, problem.Bz, Q, R)
                - lqr.dlqr(problem.Az, problem.Bz, Q, R, method="sda")).max()

    F_batch = problem.evaluate(X[:n_loop])
    F_loop = loop_objectives(problem, X[:n_loop])
    diff = np.abs(F_batch - F_loop).max(axis=0)
    rel = (np.abs(F_batch - F_loop) / np.maximum(np.abs(F_loop), 1e-300)).max(axis=0)

    rate_batch = n_batched / t_batch
    rate_loop = n_loop / t_loop
    print(f"Sect. 4.1 LQR objectives [t_p, M_p, e_IAE], N = {problem.n_delay}, "
          f"{problem.n_steps} samples, state size {problem.Az.shape[0]}")
    print(f"evaluate, numpy  : {n_batched:6d} designs in {t_numpy:8.4f} s = "
          f"{n_batched / t_numpy:10.0f} designs/s (best of 5; {1e6 * c_numpy / n_batched:.2f} "
          f"us CPU/design)")
    print(f"evaluate, compiled, 1 thread : {n_batched:6d} designs in {t_batch:8.4f} s = "
          f"{rate_batch:10.0f} designs/s (best of 5; {1e6 * c_batch / n_batched:.2f} us "
          f"CPU/design)")
    print(f"evaluate, compiled, 2 threads: {n_batched:6d} designs in {t_two:8.4f} s = "
          f"{n_batched / t_two:10.0f} designs/s")
    print(f"ratio compiled / numpy (1 thread): {t_numpy / t_batch:.1f}x wall, "
          f"{c_numpy / c_batch:.1f}x CPU")
    ok = np.isfinite(F_numpy).all(axis=1)
    dd = np.abs(F_comp - F_numpy)[ok]
    print(f"compiled vs numpy on {n_batched} designs: same infinite rows "
          f"{np.array_equal(ok, np.isfinite(F_comp).all(axis=1))}, max |difference| "
          f"t_p {dd[:, 0].max():.1e}, M_p {dd[:, 1].max():.1e}, e_IAE {dd[:, 2].max():.1e}")
    print(f"per-design loop  : {n_loop:6d} designs in {t_loop:8.4f} s = "
          f"{rate_loop:10.0f} designs/s (best of 2)")
    print(f"ratio compiled / loop: {rate_batch / rate_loop:.0f}x")
    print(f"dlqr alone       : predictor path {n_batched / t_auto:10.0f} designs/s, full SDA "
          f"{n_batched / t_sda:10.0f} designs/s, max |dK| {dK:.1e}")
    print(f"max |difference| on {n_loop} designs: t_p {diff[0]:.2e}, M_p {diff[1]:.2e}, "
          f"e_IAE {diff[2]:.2e} (relative {rel[0]:.1e}, {rel[1]:.1e}, {rel[2]:.1e})")


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:3]]
    main(*args)
