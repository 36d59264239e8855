"""Check: the compiled kernels against the numpy path on 100,000 designs of every structure.

The full-size version of tests/test_compiled_objectives.py (whose sample sizes keep the
test suite short): for each controller structure on the DC motor of notebook 05 and on
the oscillator of Sect. 4.2, and for each objective family (exact t_p M_p e_IAE; sampled
ISE ITAE t_r t_s u_max; frequency 1/GM -PM M_s), N random designs of the box evaluated
with ``backend="compiled"`` and ``backend="numpy"``; then the Sect. 4.1 LQR problem with
every objective. Printed per case: the designs with an infinite (or NaN) verdict in each
backend and whether the verdicts are the same, and the largest difference of each
objective relative to its value (M_p relative to the peak 1 + M_p).

Run: ``python bench/bench_agreement.py [N]`` (default 100,000; a few minutes per plant).
"""

from __future__ import annotations

import os
import sys
import time

import control
import numpy as np

from scmpaper.control.objectives import REGISTRY
from scmpaper.control.sampled import SAMPLED
from scmpaper.paper import lqr_foptd
from scmpaper.problems import pid_problem

EXACT = ("t_p", "M_p", "e_IAE")
FREQUENCY = ("gain_margin", "phase_margin", "M_s")
PLANTS = {
    "DC motor": (control.tf([0.01], [0.005, 0.06, 0.1001]), 3.0, 2401,
                 [[1, 200], [1, 300], [0.1, 10]], [0.005, 0.05]),
    "oscillator": (control.ss([[0, 1], [-25, -0.25]], [[0], [25]], [[1, 0]], 0), 20.0, 8001,
                   [[10, 50], [1, 30], [1, 2]], [0.01, 0.05]),
}


def bounds(structure: str, gains: list, t_f: list) -> list:
    kp, ki, kd = gains
    return {"pi": [kp, ki], "pd": [kp, kd]}.get(
        structure, [kp, ki, kd] + ([t_f] if structure.startswith("pidf_t") else [])
        + ([[0, 1]] if structure in ("pidf_tb", "pidf_tbc") else [])
        + ([[0, 1]] if structure == "pidf_tbc" else []))


def compare(label: str, p, X: np.ndarray) -> bool:
    t0 = time.process_time()
    F_c = p.evaluate(X)
    t_c = time.process_time() - t0
    p.backend = "numpy"
    t0 = time.process_time()
    F_n = p.evaluate(X)
    t_n = time.process_time() - t0
    p.backend = "compiled"
    same = all(np.array_equal(v(F_n).any(axis=1), v(F_c).any(axis=1))
               for v in (np.isinf, np.isnan))
    keep = np.isfinite(F_n).all(axis=1)
    a, b = F_n[keep], F_c[keep]
    scale = np.maximum(np.abs(a), np.abs(b))
    names = p.objective_names
    if "M_p" in names:
        j = names.index("M_p")
        scale[:, j] = 1.0 + np.maximum(np.abs(a[:, j]), np.abs(b[:, j]))
    worst = (np.abs(a - b) / np.maximum(scale, 1e-300)).max(axis=0, initial=0.0)
    cells = " ".join(f"{nm} {w:.1e}" for nm, w in zip(names, worst, strict=True))
    ok = same and bool(np.all(worst <= 1e-9))
    print(f"{label:34s} infeasible {int((~keep).sum()):6d} same verdicts {same!s:5s} "
          f"{cells}  [{t_n / max(t_c, 1e-9):.0f}x]{'' if ok else '  <-- beyond 1e-9'}",
          flush=True)
    return ok


def main(n: int = 100_000) -> None:
    print(f"{n:,} random designs a case; load average {os.getloadavg()[0]:.1f}; "
          f"[numpy CPU / compiled CPU]")
    rng = np.random.default_rng(26)
    all_ok = True
    for plant_name, (plant, t_final, n_samples, gains, t_f) in PLANTS.items():
        for structure in ("pid", "pid_error", "pidf", "pi", "pd", "pidf_t", "pidf_tb",
                          "pidf_tbc"):
            box = np.array(bounds(structure, gains, t_f), dtype=float)
            X = box[:, 0] + (box[:, 1] - box[:, 0]) * rng.random((n, box.shape[0]))
            for family, names in (("exact", EXACT), ("sampled", SAMPLED),
                                  ("frequency", FREQUENCY)):
                if structure == "pid_error":
                    names = tuple(nm for nm in names if nm != "u_max")
                p = pid_problem(plant, box, (2,) * len(box), controller=structure,
                                objectives=names, t_final=t_final, n_samples=n_samples)
                all_ok &= compare(f"{plant_name} {structure} {family}", p, X)
    p = lqr_foptd(objectives=tuple(REGISTRY))
    lo, hi = p.bounds.T
    all_ok &= compare("Sect. 4.1 LQR, every objective", p, lo + (hi - lo) * rng.random((n, 3)))
    print(f"every case within 1e-9 with the same verdicts: {all_ok}; load average "
          f"{os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:2]))
