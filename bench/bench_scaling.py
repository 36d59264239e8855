"""How the time and memory of the simple cell mapping grow with the number of cells.

Two problems, each grid size in a fresh subprocess (so ``ru_maxrss`` is that run's own peak):

* ``triangle``: :func:`scmpaper.evaluation.testproblems.triangle_problem`, three cheap
  analytic objectives in 3-D, on ``n x n x n`` grids from 10^3 cells up to ``--max-cells``
  (default 10^7);
* ``pid``: the Sect. 4.2 PID problem on its first grid 30 x 18 x 8 scaled by s per axis
  (4,320 s^3 cells), up to ``--max-pid-cells`` (default 10^6).

One SCM round with the descent map, no refinement. The exponent b of ``time ~ cells^b`` (and of
the memory above the interpreter's baseline) is fitted on log-log over the sizes with at least
``--fit-from`` cells (the smallest are dominated by fixed costs). A log-log plot goes to
``--plot`` (default bench/scaling.png; PNGs are git-ignored).

Usage::

    python bench/bench_scaling.py --max-cells 1e5 --max-pid-cells 4e4   # quick
    python bench/bench_scaling.py                                       # full, ~10 min
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

TRIANGLE_SIDES = (10, 22, 46, 100, 146, 215)  # 10^3 ... 10^7 cells (146^3 = 3.1e6)
PID_SCALES = (1, 2, 3, 4, 6, 8)               # 4,320 s^3 cells


def worker(problem: str, size: int) -> dict:
    """One SCM round of `problem` at `size` (cube side or PID scale); figures as a dict."""
    import numpy as np

    from scmpaper.cellmapping import scm
    from scmpaper.evaluation.testproblems import triangle_problem
    from scmpaper.paper import pid_oscillator

    if problem == "triangle":
        p = triangle_problem()
        divisions = (size,) * 3
    else:
        p = pid_oscillator()
        divisions = tuple(size * d for d in p.divisions)
    base_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    res = scm.solve(p.evaluate, p.bounds, divisions, progress=False)
    seconds = time.perf_counter() - t0
    return {"problem": problem, "divisions": list(divisions),
            "cells": int(np.prod(divisions)), "seconds": seconds,
            "fun_seconds": res.fun_seconds, "n_pareto": res.n_pareto,
            "maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
            "base_kb": base_kb}


def run_one(problem: str, size: int) -> dict:
    out = subprocess.run([sys.executable, __file__, "--worker", problem, str(size)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def fit(rows: list[dict], key: str, fit_from: float) -> float:
    """Exponent of ``key ~ cells^b`` by least squares on log-log, over cells >= fit_from."""
    import numpy as np

    use = [r for r in rows if r["cells"] >= fit_from and r[key] > 0]
    if len(use) < 2:
        return float("nan")
    x = np.log([r["cells"] for r in use])
    y = np.log([r[key] for r in use])
    return float(np.polyfit(x, y, 1)[0])


def plot(results: dict[str, list[dict]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for j, (name, rows) in enumerate(results.items()):
        n = [r["cells"] for r in rows]
        ax_t.loglog(n, [r["seconds"] for r in rows], "o-", color=f"C{j}", label=f"{name} total")
        ax_t.loglog(n, [r["fun_seconds"] for r in rows], "x--", color=f"C{j}",
                    label=f"{name} in objectives")
        ax_m.loglog(n, [r["mem_mib"] for r in rows], "o-", color=f"C{j}", label=name)
    ax_t.set_xlabel("cells")
    ax_t.set_ylabel("wall time [s]")
    ax_m.set_xlabel("cells")
    ax_m.set_ylabel("peak RSS above baseline [MiB]")
    for ax in (ax_t, ax_m):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("SCM, one round, descent map")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-cells", type=float, default=1e7, help="largest triangle grid")
    ap.add_argument("--max-pid-cells", type=float, default=1e6, help="largest PID grid")
    ap.add_argument("--fit-from", type=float, default=1e4, help="smallest grid in the fit")
    ap.add_argument("--plot", type=Path, default=Path(__file__).with_name("scaling.png"))
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.worker[0], int(args.worker[1]))))
        return
    plans = {
        "triangle": [s for s in TRIANGLE_SIDES if s**3 <= args.max_cells * 1.0001],
        "pid": [s for s in PID_SCALES if 4320 * s**3 <= args.max_pid_cells],
    }
    results: dict[str, list[dict]] = {}
    for name, sizes in plans.items():
        rows = []
        print(f"== {name}")
        print(f"  {'grid':>14s} {'cells':>10s} {'total s':>9s} {'objective s':>11s} "
              f"{'us/cell':>8s} {'peak MiB':>9s} {'Pareto':>8s}")
        for size in sizes:
            r = run_one(name, size)
            r["mem_mib"] = (r["maxrss_kb"] - r["base_kb"]) / 1024
            rows.append(r)
            print(f"  {'x'.join(map(str, r['divisions'])):>14s} {r['cells']:10d} "
                  f"{r['seconds']:9.2f} {r['fun_seconds']:11.2f} "
                  f"{1e6 * r['seconds'] / r['cells']:8.2f} {r['mem_mib']:9.0f} "
                  f"{r['n_pareto']:8d}", flush=True)
        results[name] = rows
        print(f"  fitted exponents (cells >= {args.fit_from:.0e}): time ~ cells^"
              f"{fit(rows, 'seconds', args.fit_from):.2f}, memory ~ cells^"
              f"{fit(rows, 'mem_mib', args.fit_from):.2f}")
    plot(results, args.plot)
    print(f"plot: {args.plot}")


if __name__ == "__main__":
    main()
