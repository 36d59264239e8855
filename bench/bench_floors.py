"""Benchmark: the compiled kernels against an estimate of their floors, in the same run.

A kernel's floor is the arithmetic its algorithm cannot avoid, priced with unit costs
measured by numba micro-loops in the same process (CPU seconds, one thread; the machine
is shared, so only the ratios mean something):

* **continuous step kernel** (Sect. 4.2, t_p M_p e_IAE, 100,000 designs): per design, the
  poles and modes of the 3 x 3 loop (characteristic polynomial, cubic, residues: this
  package's own routines, priced as they run), the walk's points times one step of a walk
  over the design's modes (complex multiplies, y and y', one comparison), one complex
  exponential per mode and grid segment and one per refined root and mode; the floor is
  also given in units of numpy's batched 3 x 3 ``eig``, the unit of issue 26's goal for
  ``pid_oscillator().evaluate`` (``bench_objectives.eig_unit``, measured in this run);
* **LQR kernel** (Sect. 4.1, 100,000 designs): the 2 x 2 doubling iteration (priced as it
  runs) and, per sample of the 100, a 12-term dot product with four partial sums and the
  2-state update;
* **cell map** (triangle problem, 100^3 cells): per cell, the minimum-norm point of three
  gradients (the seven closed-form face solves, priced as they run), nine divided
  differences and one trial step.

Run: ``python bench/bench_floors.py``.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np
from bench_objectives import eig_unit  # the unit of issue 26's goals, measured alike
from numba import njit

from scmpaper._backend import JIT, set_threads
from scmpaper.cellmapping import compiled as kcm
from scmpaper.cellmapping.cellmap import descent_map
from scmpaper.cellmapping.grid import CellGrid
from scmpaper.control import controllers_kernel as kc
from scmpaper.control import lqr_delay_kernel as kd
from scmpaper.control.continuous import exact_kernel as kx
from scmpaper.control.continuous import modal_kernel as km
from scmpaper.evaluation.testproblems import triangle_problem
from scmpaper.paper import lqr_foptd, pid_oscillator

JIT_LOCAL = {k: v for k, v in JIT.items() if k != "cache"}


def cpu(f, *args, repeat: int = 3) -> float:
    f(*args)
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        f(*args)
        best = min(best, time.process_time() - t0)
    return best


# ------------------------------------------------------------------ unit costs

@njit(**JIT_LOCAL)
def _complex_exps(n, x):
    s = 0.0
    for i in range(n):
        t = x + 1e-9 * i
        e = math.exp(-t)
        s += e * math.cos(3.0 * t) + e * math.sin(3.0 * t)
    return s


@njit(**JIT_LOCAL)
def _walk_steps(n, q, wr, wi, rr, ri, lr, li):
    best = -np.inf
    dy0 = 1.0
    count = 0
    for _ in range(n):
        y = 0.0
        dy = 0.0
        for j in range(q):
            a, b = wr[j], wi[j]
            a, b = a * rr[j] - b * ri[j], a * ri[j] + b * rr[j]
            wr[j], wi[j] = a, b
            y += a
            dy += lr[j] * a - li[j] * b
        if y > best:
            best = y
        if dy0 > 0.0 and dy <= 0.0:
            count += 1
        dy0 = dy
    return best + count


@njit(**JIT_LOCAL)
def _dots12(n, K, v, x):
    s = 0.0
    for i in range(n):
        u0 = u1 = u2 = u3 = 0.0
        for j in range(0, 12, 4):
            u0 -= K[j] * v[j]
            u1 -= K[j + 1] * v[j + 1]
            u2 -= K[j + 2] * v[j + 2]
            u3 -= K[j + 3] * v[j + 3]
        u = (u0 + u1) + (u2 + u3)
        x0 = 0.9 * x[0] + 0.01 * x[1] + 0.1 * u
        x1 = 0.05 * x[0] + x[1]
        x[0], x[1] = x0, x1
        v[i % 12] = u
        s += x0
    return s


# ------------------------------------------------------------------ the kernels' parts

@njit(**JIT_LOCAL)
def _modes_and_counts(X, Ap, Bp, Cp, CA, Acl, vec, ws, N, md, mdu, ex, iw, pk, cx, T, out):
    """The modes of every design (priced), and the walk's counts (points, brackets)."""
    for i in range(X.shape[0]):
        du = kc.closed_loop(0, Ap, Bp, Cp, CA, 10.0, X[i], Acl, vec)
        _, q, yss, _, _ = km.loop_modes(Acl, vec[0], vec[1], 0.0, vec[2], du, False, 1e5,
                                        1e-9, ws, N, md, mdu)
        if out[0, 0] >= 0.0:  # counting pass
            kx._grid(q, md, T, ex, iw)
            segments = 0
            for g in range(q + 1):
                out[i, 0] += iw[kx.IW_COUNT, g]
                segments += 1 if iw[kx.IW_COUNT, g] > 0 else 0
            _, _, n_pk, n_cx = kx._walk(q, md, yss, ex, iw, pk, cx)
            out[i, 1], out[i, 2], out[i, 3], out[i, 4] = n_pk, n_cx, q, segments


def continuous_floor() -> None:
    p = pid_oscillator()
    lo, hi = p.bounds.T
    X = lo + (hi - lo) * np.random.default_rng(1).random((100_000, 3))
    n = X.shape[0]
    t_kernel = cpu(lambda: p.loops._compiled(X, p.objective_names)) / n
    Ap, Bp, Cp, CA, _, _ = p.loops._data()["head"]
    buf = (np.zeros((3, 3)), np.zeros((3, 3)), *km.workspace(3), *kx.workspace(3))
    counts = np.zeros((n, 5))
    _modes_and_counts(X, Ap, Bp, Cp, CA, *buf, p.t_final, counts)
    points, n_pk, n_cx, q, segments = counts.mean(axis=0)
    skip = np.full((n, 5), -1.0)
    t_modes = cpu(_modes_and_counts, X, Ap, Bp, Cp, CA, *buf, p.t_final, skip) / n
    m = 1_000_000
    t_exp = cpu(_complex_exps, m, 0.3) / m
    z = np.ones(3)
    t_step = cpu(_walk_steps, m, int(round(q)), z * 0.5, z * 0.1, z * 0.999, z * 0.01,
                 -z, z) / m
    exps = q * segments + q * (n_pk + n_cx)  # segments' rho and one evaluation a root
    floor = t_modes + points * t_step + exps * t_exp
    print("\n## Continuous step kernel (Sect. 4.2, t_p M_p e_IAE)")
    print(f"per design: {points:.1f} grid points, {segments:.2f} segments, {q:.2f} folded "
          f"modes, {n_pk:.2f} peak and {n_cx:.2f} crossing brackets")
    print(f"units: complex exponential {1e9 * t_exp:.1f} ns, walk step over {q:.0f} modes "
          f"{1e9 * t_step:.1f} ns; modes (closed loop, polynomial, cubic, residues) "
          f"{1e6 * t_modes:.3f} us")
    print(f"floor = modes + {points:.1f} steps + {exps:.1f} exponentials = "
          f"{1e6 * floor:.3f} us; kernel {1e6 * t_kernel:.3f} us: "
          f"{t_kernel / floor:.2f}x the floor")
    unit = eig_unit()
    print(f"in units of numpy's batched 3 x 3 eig ({1e6 * unit:.2f} us): the modes "
          f"{t_modes / unit:.3f}, the floor {floor / unit:.3f}, the kernel "
          f"{t_kernel / unit:.3f} (issue 26's goal for pid_oscillator().evaluate: 0.26)")


@njit(**JIT_LOCAL)
def _gains_only(X, Phi, Gam, M, ws, piv, K):
    s = 0.0
    for i in range(X.shape[0]):
        kd._gain(Phi, Gam, M, X[i], 1e-14, 64, ws, piv, K)
        s += K[0]
    return s


def lqr_floor() -> None:
    p = lqr_foptd()
    lo, hi = p.bounds.T
    X = lo + (hi - lo) * np.random.default_rng(2).random((100_000, 3))
    n = X.shape[0]
    t_kernel = cpu(lambda: p.loops.compiled(X, p.objective_names)) / n
    d = p.loops._data()
    Phi, Gam, _, _, M = d["plant"]
    ws, piv, *_ = kd.workspace(2, p.loops.n_steps, M.shape[1], p.omega.size)
    t_dare = cpu(_gains_only, X, Phi, Gam, M, ws, piv, np.zeros(M.shape[1])) / n
    m = 1_000_000
    t_sample = cpu(_dots12, m, np.ones(12) * 0.01, np.ones(12), np.zeros(2)) / m
    floor = t_dare + p.loops.n_steps * t_sample
    print("\n## LQR kernel (Sect. 4.1, t_p M_p e_IAE)")
    print(f"units: the 2 x 2 doubling iteration and the gain {1e6 * t_dare:.3f} us, a sample "
          f"(12-term dot product, 2-state update) {1e9 * t_sample:.2f} ns")
    print(f"floor = DARE + {p.loops.n_steps} samples = {1e6 * floor:.3f} us; kernel "
          f"{1e6 * t_kernel:.3f} us: {t_kernel / floor:.2f}x the floor")


@njit(**JIT_LOCAL)
def _min_norms(Gs, v, lam, best, p):
    s = 0.0
    for i in range(Gs.shape[0]):
        kcm._min_norm(Gs[i], 3, 3, 1e-12, v, lam, best, p)
        s += v[0]
    return s


@njit(**JIT_LOCAL)
def _differences(n, F):
    s = 0.0
    for i in range(n):
        for o in range(3):
            for j in range(3):
                s += (F[(i + j + 1) % 64, o] - F[(i + j) % 64, o]) / (2.0 + j)
    return s


def cellmap_floor() -> None:
    prob = triangle_problem()
    g = CellGrid(prob.bounds, (100, 100, 100))
    cells = g.all_cells()
    F = prob(g.centres(cells))
    t_map = cpu(lambda: descent_map(g, cells, F, backend="compiled")) / cells.size
    rng = np.random.default_rng(0)
    Gs = rng.standard_normal((100_000, 3, 3))
    z = np.zeros(3)
    t_min = cpu(_min_norms, Gs, z.copy(), z.copy(), z.copy(), z.copy()) / Gs.shape[0]
    m = 1_000_000
    t_diff = cpu(_differences, m, rng.random((64, 3))) / m
    floor = t_min + t_diff  # the trial step's look-up and comparison: a few ns, left out
    print("\n## Cell map (triangle problem, 100^3 cells, descent map)")
    print(f"units: minimum-norm point of 3 gradients {1e6 * t_min:.3f} us, the nine divided "
          f"differences {1e6 * t_diff:.3f} us")
    print(f"floor = {1e6 * floor:.3f} us a cell; the map {1e6 * t_map:.3f} us: "
          f"{t_map / floor:.2f}x the floor")


def main() -> None:
    set_threads(1)
    print(f"load average {os.getloadavg()[0]:.1f} at the start (CPU seconds, one thread)")
    continuous_floor()
    lqr_floor()
    cellmap_floor()
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
