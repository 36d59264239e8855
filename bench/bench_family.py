"""Benchmark: robust objectives over a plant family, stacked against looped, same run.

The family of notebook 08: the Sect. 4.2 oscillator with omega_n in [4.5, 5.5] and zeta in
[0.005, 0.02], a 3 x 3 grid and the nominal (10 plants), the paper's objectives (15).

* stacked: :meth:`scmpaper.problems.family.FamilyProblem.evaluate` on N random designs of
  the box (25): the members' closed loops in one batch, one call of the objective kernels;
* per member: one ``PIDProblem.evaluate`` of the N designs per member, then the maximum
  (the obvious vectorised alternative, a loop over the 10 plants);
* per design: the family evaluated one design at a time (the baseline a loop over designs
  would be), on the first N_LOOP designs;

with the frequency-domain objectives (``phase_margin``, ``M_s``) as a second case. Best of
3, wall seconds; the ratios against the per-design loop, measured in the same run, and the
agreement of the three (they must be equal).

Run: ``python bench/bench_family.py [N] [N_LOOP]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from scmpaper.control.plants import oscillator
from scmpaper.paper.printed import SECT42
from scmpaper.problems import family_problem, pid_problem, plant_family


def best_of(fun, repeat: int = 3) -> tuple[float, np.ndarray]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fun()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(n: int = 20_000, n_loop: int = 200) -> None:
    family = plant_family(oscillator, {"omega_n": (4.5, 5.5), "zeta": (0.005, 0.02)}, 3,
                          nominal={"omega_n": 5.0, "zeta": 0.01})
    rng = np.random.default_rng(0)
    b = np.asarray(SECT42["bounds"])
    X = rng.uniform(b[:, 0], b[:, 1], (n, 3))
    print(f"{len(family)} plants, {n:,} designs (per-design loop on {n_loop})")
    for objectives in (("t_p", "M_p", "e_IAE"), ("e_IAE", "phase_margin", "M_s")):
        p = family_problem(family, SECT42["bounds"], SECT42["divisions"],
                           objectives=objectives)
        members = [pid_problem(pl, SECT42["bounds"], SECT42["divisions"],
                               objectives=objectives) for pl in family.plants]
        p.evaluate(X[:10])  # compile and warm every kernel first
        t_stack, F_stack = best_of(lambda p=p: p.evaluate(X))
        t_memb, F_memb = best_of(lambda ms=members: np.max(
            np.stack([m.evaluate(X) for m in ms], axis=1), axis=1))
        t_loop, F_loop = best_of(lambda p=p: np.vstack([p.evaluate(x) for x in X[:n_loop]]),
                                 repeat=1)
        per = t_loop / n_loop
        same = (np.array_equal(F_stack, F_memb, equal_nan=True)
                and np.array_equal(F_stack[:n_loop], F_loop, equal_nan=True))
        print(f"{', '.join(objectives)}:")
        print(f"  stacked     {t_stack:7.3f} s  {n * len(family) / t_stack:12,.0f} "
              f"design-plants/s  {per * n / t_stack:7.1f}x the per-design loop")
        print(f"  per member  {t_memb:7.3f} s  {n * len(family) / t_memb:12,.0f} "
              f"design-plants/s  {per * n / t_memb:7.1f}x the per-design loop")
        print(f"  per design  {per * 1e3:7.3f} ms a design  (baseline)")
        print(f"  stacked / per member: {t_memb / t_stack:.2f}x; all three equal: {same}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
