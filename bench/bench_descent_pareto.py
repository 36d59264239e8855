"""Throughput of the method half's two inner kernels, each against a baseline run here.

1. ``fliege_svaiter``: the exact vectorised dual solver ("fast") against the
   cvxpy + Clarabel reference ("cvxpy") on random (n, 3, 3) Jacobians, the
   shape of the paper's examples (3 objectives, 3 design parameters).
2. ``nondominated``: on 10^6 random 3-objective points against moocore's C
   implementation (the one pymoo uses) on the same points, and against an
   O(n^2) numpy brute force and pymoo's ``NonDominatedSorting`` on a subset.

Run: ``python bench/bench_descent_pareto.py [--quick]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from scmpaper.cellmapping.descent import fliege_svaiter
from scmpaper.cellmapping.pareto import nondominated
from scmpaper.testing import brute_nondominated  # the tests' O(n^2) oracle, a baseline here


def best_time(fn, repeat: int = 3) -> float:
    """Smallest wall time of `repeat` calls (seconds)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_descent(n_fast: int, n_cvxpy: int) -> None:
    rng = np.random.default_rng(0)
    J = rng.normal(size=(n_fast, 3, 3))
    t_fast = best_time(lambda: fliege_svaiter(J))
    t_first = best_time(lambda: fliege_svaiter(J[:256], backend="cvxpy"), repeat=1)
    # the compiled (DPP) problem is cached, so this measures re-solves only
    t_cvx = best_time(lambda: fliege_svaiter(J[:n_cvxpy], backend="cvxpy"), repeat=1)
    err = np.abs(fliege_svaiter(J[:n_cvxpy]) - fliege_svaiter(J[:n_cvxpy], backend="cvxpy")).max()
    r_fast, r_cvx = n_fast / t_fast, n_cvxpy / t_cvx
    print("fliege_svaiter on random (n, 3, 3) Jacobians")
    print(f"  fast : {n_fast:>9,d} cells in {t_fast:8.3f} s = {r_fast:12,.0f} cells/s")
    print(f"  cvxpy: {n_cvxpy:>9,d} cells in {t_cvx:8.3f} s = {r_cvx:12,.0f} cells/s")
    print(f"         (first call, 256 cells, including cvxpy compilation: {t_first:.3f} s)")
    print(f"  ratio fast / cvxpy = {r_fast / r_cvx:,.0f}x   max |v_fast - v_cvxpy| = {err:.1e}")


def bench_pareto(n: int, n_sub: int, n_brute: int) -> None:
    import moocore
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    F = np.random.default_rng(1).random((n, 3))
    t_ours = best_time(lambda: nondominated(F))
    t_moo = best_time(lambda: moocore.is_nondominated(F, keep_weakly=True))
    same = np.array_equal(nondominated(F), moocore.is_nondominated(F, keep_weakly=True))
    S, T = F[:n_sub], F[:n_brute]
    t_sub = best_time(lambda: nondominated(S))
    t_pymoo = best_time(lambda: NonDominatedSorting().do(S, only_non_dominated_front=True), 1)
    same_sub = np.array_equal(
        np.flatnonzero(nondominated(S)),
        np.sort(NonDominatedSorting().do(S, only_non_dominated_front=True)),
    )
    t_small = best_time(lambda: nondominated(T))
    t_brute = best_time(lambda: brute_nondominated(T), repeat=1)
    same_brute = np.array_equal(nondominated(T), brute_nondominated(T))
    print(f"nondominated on random 3-objective points ({int(nondominated(F).sum())} on the front)")
    print(f"  ours   : {n:>9,d} points in {t_ours:8.3f} s")
    print(
        f"  moocore: {n:>9,d} points in {t_moo:8.3f} s   (C; ratio ours/moocore "
        f"= {t_ours / t_moo:.1f}x time, identical mask: {same})"
    )
    print(
        f"  subset : {n_sub:>9,d} points, ours {t_sub:.4f} s, pymoo NDS {t_pymoo:.3f} s "
        f"({t_pymoo / t_sub:,.0f}x); identical: {same_sub}"
    )
    print(
        f"  subset : {n_brute:>9,d} points, ours {t_small:.4f} s, O(n^2) brute force "
        f"{t_brute:.3f} s ({t_brute / t_small:,.0f}x); identical: {same_brute}"
    )

    X = np.abs(np.random.default_rng(2).normal(size=(n, 3)))
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    t_sph = best_time(lambda: nondominated(X), repeat=1)
    t_sph_moo = best_time(lambda: moocore.is_nondominated(X, keep_weakly=True), repeat=1)
    print(
        f"  sphere octant, all {n:,d} points non-dominated: ours {t_sph:.3f} s, "
        f"moocore {t_sph_moo:.3f} s ({t_sph / t_sph_moo:.1f}x)"
    )

    # The weak filter (strictly beaten in every objective) on the same clouds, with ties
    L = np.round(F, 2)  # a lattice: many ties, where weak and Pareto differ
    for name, P in (("random", F), ("lattice (ties)", L), ("sphere octant", X)):
        t_weak = best_time(lambda P=P: nondominated(P, kind="weak"), repeat=1)
        t_pareto = best_time(lambda P=P: nondominated(P), repeat=1)
        print(f"  weak filter, {name:14s}: {n:,d} points in {t_weak:.3f} s, Pareto filter "
              f"{t_pareto:.3f} s (ratio {t_weak / t_pareto:.2f}); kept "
              f"{int(nondominated(P, kind='weak').sum()):,} vs {int(nondominated(P).sum()):,}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke run")
    args = parser.parse_args()
    if args.quick:
        bench_descent(20_000, 512)
        bench_pareto(100_000, 5_000, 1_000)
    else:
        bench_descent(200_000, 4_096)
        bench_pareto(1_000_000, 20_000, 5_000)


if __name__ == "__main__":
    main()
