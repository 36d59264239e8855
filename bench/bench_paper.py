"""End-to-end time and memory of the paper's two examples, beside the paper's CPU minutes.

Each case runs in a fresh subprocess (so its peak resident memory, ``ru_maxrss``, is its own)
and prints, per round, the wall time from ``SCMResult.rounds``; then the total, the ratio of the
paper's reported CPU time to ours, evaluations per second (rows over the time spent in the
objective function, ``SCMResult.fun_seconds``), and the method's own overhead per cell (total
minus time in the objectives, over all cells of all rounds).

Usage::

    python bench/bench_paper.py                 # both examples, best of 3 runs each
    python bench/bench_paper.py --case sect42 --repeat 1
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import time

CASES = ("sect41", "sect42")


def worker(case: str, repeat: int) -> dict:
    """Run one case `repeat` times in this process; the fastest run's figures, as a dict."""
    import numpy as np

    from scmpaper.paper import printed as paper
    from scmpaper.paper import reproduce

    base_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run = getattr(reproduce, case)()
        runs.append((time.perf_counter() - t0, run))
    seconds, run = min(runs, key=lambda r: r[0])
    res = run.result
    ref = paper.SECT41 if case == "sect41" else paper.SECT42
    n_cells = sum(r.n_cells for r in res.rounds)
    return {
        "case": case,
        "seconds": seconds,
        "all_seconds": [r[0] for r in runs],
        "paper_seconds": 60.0 * ref["cpu_minutes"],
        "rounds": [r.to_dict() for r in res.rounds],
        "n_evaluations": res.n_evaluations,
        "n_pareto": res.n_pareto,
        "paper_pareto": ref["pareto_cells"],
        "fun_seconds": res.fun_seconds,
        "n_cells": n_cells,
        "maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
        "base_kb": base_kb,
        "numpy": np.__version__,
    }


def report(d: dict) -> str:
    lines = [f"== {d['case']}: {d['n_pareto']} Pareto cells (paper {d['paper_pareto']}), "
             f"{d['n_evaluations']} evaluations"]
    for i, r in enumerate(d["rounds"]):
        name = "first pass" if i == 0 else f"refinement {i}"
        grid = "x".join(map(str, r["divisions"]))
        lines.append(f"  {name:13s} grid {grid:12s} cells {r['n_cells']:8d}  "
                     f"evaluations {r['n_evaluations']:8d}  {r['seconds']:8.3f} s")
    overhead = d["seconds"] - d["fun_seconds"]
    lines += [
        f"  total          {d['seconds']:.3f} s (runs: "
        + ", ".join(f"{s:.3f}" for s in d["all_seconds"]) + ")",
        f"  paper          {d['paper_seconds']:.0f} s   ratio paper / ours = "
        f"{d['paper_seconds'] / d['seconds']:.0f}x",
        f"  objectives     {d['fun_seconds']:.3f} s = "
        f"{d['n_evaluations'] / d['fun_seconds']:.3g} evaluations/s",
        f"  method overhead {overhead:.3f} s = {1e6 * overhead / d['n_cells']:.2f} us per cell "
        f"({d['n_cells']} cells over all rounds, {100 * overhead / d['seconds']:.0f} % of total)",
        f"  peak RSS       {d['maxrss_kb'] / 1024:.0f} MiB (after imports "
        f"{d['base_kb'] / 1024:.0f} MiB)",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=CASES, action="append",
                    help="example to run (repeatable; default both)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per case, best reported")
    ap.add_argument("--worker", choices=CASES, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.worker, args.repeat)))
        return
    print(f"python {platform.python_version()} on {platform.machine()}; each case in a fresh "
          f"subprocess, best of {args.repeat}")
    for case in args.case or CASES:
        out = subprocess.run([sys.executable, __file__, "--worker", case, "--repeat",
                              str(args.repeat)], capture_output=True, text=True, check=True)
        print(report(json.loads(out.stdout.strip().splitlines()[-1])), flush=True)


if __name__ == "__main__":
    main()
