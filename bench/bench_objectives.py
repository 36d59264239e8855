"""Benchmark: every objective family and structure, compiled against numpy and python-control.

All figures on today's default path (``backend="compiled"``), on one thread
(:func:`scmpaper._backend.set_threads`), in CPU seconds (``time.process_time``: the
machine is shared, wall clocks follow the other jobs), best of a few repeats, and as ratios
to baselines measured in the same run:

* **unit**: numpy's batched ``np.linalg.eig`` of 100,000 random 3 x 3 matrices, per matrix;
* **the problems**: ``Problem.evaluate`` of the paper's Sect. 4.2 and 4.1 problems and of
  the DC motor of ``examples/dc_motor.toml`` (notebook 05) on random designs of their
  boxes, compiled and numpy, in units of the eig, and the kernel alone (the loop family's
  compiled call without the problem layer: ``Problem.evaluate`` / kernel is the layer's
  cost); one design per call (the median of 2,000 calls);
* **per family and structure**: the exact (t_p, M_p, e_IAE), sampled (ISE, ITAE, t_r, t_s,
  u_max) and frequency (1/GM, -PM, M_s) families for each controller structure on the DC
  motor, compiled and numpy; python-control on a few designs (``step_response`` on the
  problem's sample grid and ``step_info`` for the time families, ``stability_margins`` and
  a frequency sweep for the frequency one), the loop a user would write without the
  package;
* the DC motor's references built without the cache: 2^18 Sobol designs (the issue's
  262,144), and the book's held-out reference (:func:`scmpaper.paper.yardsticks.recipe`).

Run: ``python bench/bench_objectives.py [--quick]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
import warnings
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import control  # noqa: E402
import numpy as np  # noqa: E402

from scmpaper._backend import set_threads  # noqa: E402
from scmpaper.app.problem_files import load_spec  # noqa: E402
from scmpaper.control import kernels  # noqa: E402
from scmpaper.control.sampled import SAMPLED  # noqa: E402
from scmpaper.paper import lqr_foptd, pid_oscillator  # noqa: E402
from scmpaper.problems import pid_problem  # noqa: E402

DC_MOTOR = Path(__file__).resolve().parents[1] / "examples" / "dc_motor.toml"
EXACT = ("t_p", "M_p", "e_IAE")
FREQUENCY = ("gain_margin", "phase_margin", "M_s")
FAMILIES = {"exact": EXACT, "sampled": SAMPLED, "frequency": FREQUENCY}
MOTOR_BOXES = {"pid": [[1, 200], [1, 300], [0.1, 10]], "pid_error": [[1, 200], [1, 300], [0.1, 10]],
               "pidf": [[1, 200], [1, 300], [0.1, 10]], "pi": [[1, 200], [1, 300]],
               "pd": [[1, 200], [0.1, 10]],
               "pidf_t": [[1, 200], [1, 300], [0.1, 10], [0.005, 0.05]],
               "pidf_tb": [[1, 200], [1, 300], [0.1, 10], [0.005, 0.05], [0, 1]],
               "pidf_tbc": [[1, 200], [1, 300], [0.1, 10], [0.005, 0.05], [0, 1], [0, 1]]}


def cpu(f, repeat: int = 3) -> float:
    """Best CPU seconds of f()."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        f()
        best = min(best, time.process_time() - t0)
    return best


def box(problem, n: int, seed: int = 1) -> np.ndarray:
    lo, hi = problem.bounds.T
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, problem.n_var))


def eig_unit(n: int = 100_000) -> float:
    A = np.random.default_rng(0).standard_normal((n, 3, 3))
    return cpu(lambda: np.linalg.eig(A)) / n


def single(problem, x: np.ndarray, calls: int = 2000) -> float:
    """Median CPU seconds of one ``evaluate(x)`` call, over batches of 100 calls."""
    times = []
    for _ in range(calls // 100):
        t0 = time.process_time()
        for _ in range(100):
            problem.evaluate(x)
        times.append((time.process_time() - t0) / 100)
    return statistics.median(times)


def kernel_alone(problem, X: np.ndarray) -> float:
    """CPU seconds of the loop family's compiled call, without the problem layer."""
    loops, names = problem.loops, problem.objective_names
    if hasattr(loops, "compiled"):  # LQRDelayLoops
        return cpu(lambda: loops.compiled(X, names))
    return cpu(lambda: loops._compiled(X, names))


def problems_section(unit: float, quick: bool) -> None:
    print("\n## The problems (Problem.evaluate, one thread)")
    n = 20_000 if quick else 100_000
    rows = [("Sect. 4.2 (PID, t_p M_p e_IAE)", pid_oscillator(), n, n),
            ("Sect. 4.1 (LQR, t_p M_p e_IAE)", lqr_foptd(), n, n),
            ("DC motor (ITAE M_p u_max PM)", load_spec(DC_MOTOR).problem, n // 5, 2000)]
    print(f"{'problem':34s} {'compiled us':>11s} {'eig units':>9s} {'kernel us':>9s} "
          f"{'layer':>6s} {'numpy us':>9s} {'numpy/comp':>10s} {'one design us':>13s}")
    for label, p, n_c, n_n in rows:
        X = box(p, n_c)
        p.evaluate(X[:10])
        t_c = cpu(lambda: p.evaluate(X)) / n_c  # noqa: B023
        t_k = kernel_alone(p, X) / n_c
        p.backend = "numpy"
        p.evaluate(X[:10])
        t_n = cpu(lambda: p.evaluate(X[:n_n]), repeat=1) / n_n  # noqa: B023
        p.backend = "compiled"
        t_1 = single(p, X[0])
        print(f"{label:34s} {1e6 * t_c:11.2f} {t_c / unit:9.3f} {1e6 * t_k:9.2f} "
              f"{t_c / t_k:6.2f} {1e6 * t_n:9.1f} {t_n / t_c:9.0f}x {1e6 * t_1:13.1f}")


def python_control_time(p, X: np.ndarray, family: str) -> float:
    """CPU seconds a design with python-control, one design at a time (the user's loop)."""
    t = np.linspace(0.0, p.t_final, p.n_samples)
    s = control.tf("s")
    t0 = time.process_time()
    for x in X:
        if family == "frequency":  # the controller of the structure as a transfer function
            kp, ki = x[0], (x[1] if p.controller != "pd" else 0.0)
            kd = 0.0 if p.controller == "pi" else x[-1 if p.controller == "pd" else 2]
            tf_ = x[3] if p.controller in ("pidf_t", "pidf_tb", "pidf_tbc") else (
                1.0 / p.filter_N if p.controller == "pidf" else 0.0)
            L = (kp + ki / s + kd * s / (1 + tf_ * s)) * p.plant
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                control.stability_margins(L)
                np.max(1.0 / np.abs(1.0 + L(1j * p.omega)))
        else:
            sys = p.closed_loop(x[None]).system(0)
            r = control.step_response(sys, t)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                control.step_info(r.outputs[0, 0], T=t)
    return (time.process_time() - t0) / len(X)


def families_section(quick: bool) -> None:
    print("\n## Per objective family and structure (DC motor plant, t_final 3 s, 2401 "
          "samples, one thread)")
    plant = control.tf([0.01], [0.005, 0.06, 0.1001])
    n_c = 4000 if quick else 20_000
    n_n = 400 if quick else 2000
    n_pc = 5 if quick else 20
    print(f"{'structure':10s} {'family':10s} {'compiled us':>11s} {'numpy us':>9s} "
          f"{'numpy/comp':>10s} {'python-control us':>17s} {'p-c/comp':>9s}")
    for structure, bounds in MOTOR_BOXES.items():
        for family, names in FAMILIES.items():
            if structure == "pid_error" and family == "sampled":
                names = tuple(nm for nm in names if nm != "u_max")
            p = pid_problem(plant, bounds, (2,) * len(bounds), controller=structure,
                            objectives=names, t_final=3.0, n_samples=2401)
            X = box(p, n_c, seed=7)
            p.evaluate(X[:10])
            t_c = cpu(lambda: p.evaluate(X)) / n_c  # noqa: B023
            p.backend = "numpy"
            t_n = cpu(lambda: p.evaluate(X[:n_n]), repeat=1) / n_n  # noqa: B023
            t_pc = python_control_time(p, X[:n_pc], family)
            print(f"{structure:10s} {family:10s} {1e6 * t_c:11.2f} {1e6 * t_n:9.1f} "
                  f"{t_n / t_c:9.0f}x {1e6 * t_pc:17.0f} {t_pc / t_c:8.0f}x")


def reference_section() -> None:
    from scmpaper.evaluation.reference import Sobol, held_out_reference
    from scmpaper.paper import yardsticks

    print("\n## The DC motor's references, built without the cache (default threads)")
    p = load_spec(DC_MOTOR).problem
    recipes = {"2^18 Sobol designs (the issue's 262,144)": (Sobol(18),),
               "the book's held-out reference": yardsticks.recipe("dcmotor", "book")}
    with tempfile.TemporaryDirectory() as cache:
        os.environ["SCMPAPER_CACHE"] = cache
        set_threads(None)
        for label, parts in recipes.items():
            t0, c0 = time.perf_counter(), time.process_time()
            ref = held_out_reference(p, parts, use_cache=False)
            wall, cpu_s = time.perf_counter() - t0, time.process_time() - c0
            print(f"{label}: {wall:.1f} s wall ({cpu_s:.1f} s CPU), "
                  f"{ref.n_evaluations:,} evaluations, {ref.front.shape[0]:,} reference points")
        set_threads(1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller batches (a check)")
    args = ap.parse_args()
    set_threads(1)
    w = kernels.warm_up()
    print(f"load average {os.getloadavg()[0]:.1f} at the start; kernels ready in "
          f"{sum(w.values()):.1f} s")
    unit = eig_unit()
    print(f"unit: numpy batched eig of a 3 x 3 matrix = {1e6 * unit:.2f} us CPU")
    problems_section(unit, args.quick)
    families_section(args.quick)
    reference_section()
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
