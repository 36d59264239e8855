"""Run the paper's two examples and build their reproduction tables.

The notebooks and the ``scmpaper reproduce`` command call these, and the tests
check the tables' numbers independently of both.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import continuous, groundtruth, paper, scm
from .grid import CellGrid
from .problems import LQRDelayProblem, PIDProblem, Problem, lqr_foptd, pid_oscillator
from .results import load_table, save_table

#: The project's data folder (the package is installed editable from the checkout).
DATA = Path(__file__).resolve().parent.parent / "data"
FILES = {"sect41": "sect41_lqr_pareto.csv", "sect42": "sect42_pid_pareto.csv"}


@dataclass
class Run:
    """One SCM run of a problem: the result, its wall time, and the settings used."""

    problem: Problem
    result: scm.SCMResult
    seconds: float
    refine: tuple[tuple[int, ...], ...]
    map: str
    step_rule: str = "centre"


def run(problem: Problem, *, refine: tuple[tuple[int, ...], ...] | None = None,
        map: str = "descent", step_rule: str = "centre", progress: bool = False) -> Run:
    """Solve `problem` on its default grid with `refine` rounds (default: the paper's).

    `map` and `step_rule` are those of :func:`scmpaper.scm.solve`: ``step_rule="trial"`` is
    the authors' rule (halve the step until the trial point improves every objective),
    ``"centre"`` our default (the image is the first cell along the direction whose centre
    dominates, else the cell itself).
    """
    refine = problem.refine if refine is None else tuple(tuple(r) for r in refine)
    start = time.perf_counter()
    result = scm.solve(problem.evaluate, problem.bounds, problem.divisions, refine=refine,
                       map=map, step_rule=step_rule, progress=progress)
    return Run(problem, result, time.perf_counter() - start, refine, map, step_rule)


def smallest(run: Run, objective: str = "e_IAE") -> tuple[np.ndarray, np.ndarray]:
    """The Pareto design with the smallest value of `objective`, and its objectives."""
    j = run.problem.objective_names.index(objective)
    i = int(np.argmin(run.result.pareto_front[:, j]))
    return run.result.pareto_set[i], run.result.pareto_front[i]


def save(run: Run, path: str | Path) -> Path:
    """Write the Pareto set and front of `run` with its parameters to `path` (CSV, atomic)."""
    p = run.problem
    meta = {
        "problem": p.name,
        "bounds": p.bounds.tolist(),
        "divisions": list(p.divisions),
        "refine": [list(r) for r in run.refine],
        "map": run.map,
        "step_rule": run.step_rule,
        "n_pareto": int(run.result.pareto_set.shape[0]),
        "n_evaluations": int(run.result.n_evaluations),
        "date": time.strftime("%Y-%m-%d"),
        "regenerate": "scmpaper reproduce",
    }
    if isinstance(p, PIDProblem):
        meta["t_final"] = p.t_final
    if isinstance(p, LQRDelayProblem):
        meta.update(dt=p.dt, t_final=p.t_final, tau=p.plant.tau)
    values = np.hstack([run.result.pareto_set, run.result.pareto_front])
    return save_table(path, list(p.variable_names) + list(p.objective_names), values, meta)


def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    if isinstance(x, int | np.integer):
        return str(x)
    arr = np.atleast_1d(np.asarray(x, dtype=float))
    return ", ".join(f"{v:.4g}" for v in arr)


def format_table(rows: list[tuple[str, object, object, str]]) -> str:
    """Plain-text table of (quantity, paper, ours, note) rows."""
    cells = [("quantity", "paper", "ours", "why they differ")]
    cells += [(q, _fmt(a), _fmt(b), note) for q, a, b, note in rows]
    widths = [max(len(r[c]) for r in cells) for c in range(3)]
    lines = []
    for r in cells:
        lines.append("  ".join(r[c].ljust(widths[c]) for c in range(3)) + "  " + r[3])
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)


def table_sect41(run: Run) -> list[tuple[str, object, object, str]]:
    """Reproduction rows for Sect. 4.1 (Figs. 1-4)."""
    p: LQRDelayProblem = run.problem  # type: ignore[assignment]
    ref = paper.SECT41
    w4 = np.array(ref["fig4_weights"])
    k4 = p.gains(w4[None])[0, :2]
    f4 = p.evaluate(w4[None])[0]
    x_best, f_best = smallest(run)
    k_best = p.gains(x_best[None])[0, :2]
    return [
        ("Pareto cells", ref["pareto_cells"], run.result.pareto_set.shape[0],
         "brute force over the 6,000 centres finds the same count: the paper's 1,198 are not "
         "all non-dominated"),
        ("Fig. 4 k_x from its weights", ref["fig4_k_x"], k4, "same model (NOTES.md)"),
        ("Fig. 4 t_p [s]", ref["fig4_t_p"], f4[0], ""),
        ("Fig. 4 M_p [%]", ref["fig4_M_p_percent"], 100 * f4[1], "paper's M_p is in percent"),
        ("Fig. 4 e_IAE", ref["fig4_e_IAE"], f4[2],
         "0.4407 < 0.5 is impossible with 0.5 s dead time; ours is eq. (16)"),
        ("Fig. 4 weights [Q1,Q2,R]", w4, x_best,
         "ours: smallest e_IAE in our Pareto set; paper's Q1=3.10 lies outside its box [1,3]"),
        ("k_x of smallest-e_IAE design", ref["fig4_k_x"], k_best, ""),
        ("objectives of that design", (ref["fig4_t_p"], ref["fig4_M_p_percent"] / 100,
                                       ref["fig4_e_IAE"]), f_best, "M_p as a fraction here"),
        ("CPU time [s]", 60 * ref["cpu_minutes"], run.seconds,
         "batched objectives + vectorised cell map (2013 laptop vs this machine)"),
    ]


def table_sect42(run: Run) -> list[tuple[str, object, object, str]]:
    """Reproduction rows for Sect. 4.2 (Figs. 5-8)."""
    p: PIDProblem = run.problem  # type: ignore[assignment]
    ref = paper.SECT42
    g8 = np.array(ref["fig8_gains"])
    f8 = p.evaluate(g8[None])[0]
    x_best, f_best = smallest(run)
    return [
        ("Pareto cells", ref["pareto_cells"], run.result.pareto_set.shape[0],
         "brute force on the final grid finds more still; the paper's step rule and "
         "filter are not fully specified (the trial rule finds fewer)"),
        ("Fig. 8 t_p [s]", ref["fig8_t_p"], f8[0], "exact peak of the closed-form response"),
        ("Fig. 8 M_p", ref["fig8_M_p"], f8[1], "peak stays below the reference"),
        ("Fig. 8 e_IAE", ref["fig8_e_IAE"], f8[2],
         "ours is the exact integral (16); slow pole near -0.07 makes it sensitive to quadrature"),
        ("Fig. 8 design [kp,ki,kd]", g8, x_best,
         "ours: smallest e_IAE in our Pareto set, 6x below the paper's, near k_p = 50"),
        ("objectives of that design", (ref["fig8_t_p"], ref["fig8_M_p"], ref["fig8_e_IAE"]),
         f_best, "the paper's set evidently lacked the k_p = 50 face"),
        ("Fig. 8 design dominated by our front?", "-", _dominated_text(f8, run.result.pareto_front),
         "it is itself a Pareto-optimal trade-off with M_p = 0"),
        ("CPU time [s]", 60 * ref["cpu_minutes"], run.seconds,
         "batched closed-form objectives + vectorised cell map"),
    ]


def _dominated_text(f: np.ndarray, front: np.ndarray) -> str:
    dominated = np.any(np.all(front <= f, axis=1) & np.any(front < f, axis=1))
    return "yes" if dominated else "no"


def sect41(**kwargs) -> Run:
    """The Sect. 4.1 run: LQR weights on the paper's 20 x 30 x 10 grid, no refinement."""
    return run(lqr_foptd(), **kwargs)


def sect42(refine: tuple[tuple[int, ...], ...] | None = None, **kwargs) -> Run:
    """The Sect. 4.2 run: PID gains on 30 x 18 x 8 with the paper's 7 x 7 x 7 refinement."""
    return run(pid_oscillator(), refine=refine, **kwargs)


def original_poles_sect41(problem: LQRDelayProblem, X: np.ndarray) -> np.ndarray:
    """Poles of the delay-free original system (18) under ``u = -k_x x``, sorted, shape (n, 2).

    Our reading of the paper's Fig. 3 ("the closed-loop poles of the original system
    (18)"): the eigenvalues of ``A - B k_x`` in continuous time, the filter gains and
    the delay left out. Sorted by real part, rightmost (the integrator's) first.
    """
    k_x = problem.gains(X)[:, : problem.plant.A.shape[0]]
    A = problem.plant.A[None] - problem.plant.B[None] * k_x[:, None, :]
    ev = np.linalg.eigvals(A)
    order = np.argsort(-ev.real, axis=1)
    return np.take_along_axis(ev, order, axis=1)


def data_path(name: str) -> Path:
    """Path of the saved result `name` ("sect41" or "sect42") under data/."""
    if name not in FILES:
        raise ValueError(f"name must be one of {sorted(FILES)}; got {name!r}")
    return DATA / FILES[name]


def load_saved(name: str) -> tuple[dict, list[str], np.ndarray]:
    """Read the saved result `name`: (meta, columns, values)."""
    return load_table(data_path(name))


def same_cells(saved: tuple[dict, list[str], np.ndarray], run: Run, rtol: float = 1e-6) -> bool:
    """Whether a saved result holds the same Pareto cells and values as `run`."""
    _, _, values = saved
    ours = np.hstack([run.result.pareto_set, run.result.pareto_front])
    if values.shape != ours.shape:
        return False
    a = values[np.lexsort(values[:, ::-1].T)]
    b = ours[np.lexsort(ours[:, ::-1].T)]
    return bool(np.allclose(a, b, rtol=rtol, atol=0))


def format_rounds(rounds: list) -> str:
    """Per-round counts of an SCM run as a plain-text table (no timings: they vary)."""
    head = f"{'round':>5} {'grid':>14} {'cells':>8} {'periodic':>9} {'Pareto':>7} {'evals':>8}"
    lines = [head]
    for i, r in enumerate(rounds):
        grid = "x".join(map(str, r.divisions))
        lines.append(f"{i:>5} {grid:>14} {r.n_cells:>8} {r.n_candidates:>9} {r.n_pareto:>7} "
                     f"{r.n_evaluations:>8}")
    return "\n".join(lines)


def fig8_cell_check(problem: PIDProblem) -> str:
    """Where the Fig. 8 gains sit on the first grid split 3 x 3 x 3 and 7 x 7 x 7."""
    g8 = np.array(paper.SECT42["fig8_gains"])
    lines = []
    for f in (3, 7):
        grid = CellGrid(problem.bounds, np.array(problem.divisions) * f)
        centre = grid.centres(grid.locate(g8[None]))[0]
        off = np.abs(g8 - centre) / grid.widths
        lines.append(f"split {f}x{f}x{f}: nearest centre {np.round(centre, 4).tolist()}, "
                     f"offset {np.round(off, 3).tolist()} cell widths")
    return "\n".join(lines)


def peak_order(problem: PIDProblem, X: np.ndarray, F: np.ndarray, *, dt: float = 1e-3,
               chunk: int = 500) -> np.ndarray:
    """Which local maximum of the step response is the largest value: 1 = first peak, ...

    0 means the largest value is at the end of the horizon (the response still creeps
    up at ``t_final``). Found on a grid of step `dt` up to each design's t_p.
    """
    t_p = F[:, 0]
    order = np.zeros(len(X), dtype=int)
    for i in range(0, len(X), chunk):
        sl = slice(i, i + chunk)
        t = np.arange(0.0, t_p[sl].max() + 2 * dt, dt)
        loops = problem.closed_loop(X[sl])
        y = continuous.step_response(loops.A, loops.B, loops.C, loops.D, t)
        is_max = (y[:, 1:-1] > y[:, :-2]) & (y[:, 1:-1] >= y[:, 2:])
        before = is_max & (t[None, 1:-1] < t_p[sl, None] - 2 * dt)
        order[sl] = before.sum(axis=1) + 1
    order[np.isclose(t_p, problem.t_final)] = 0
    return order


def format_strands(order: np.ndarray, F: np.ndarray) -> str:
    """Pareto designs per peak order, with their t_p range and how many have M_p = 0."""
    lines = [f"{'largest value at':>18} {'designs':>8} {'M_p = 0':>8} {'t_p range [s]':>18}"]
    for o in np.unique(order):
        sel = order == o
        name = "end of horizon" if o == 0 else f"local peak {o}"
        lo, hi = F[sel, 0].min(), F[sel, 0].max()
        lines.append(f"{name:>18} {sel.sum():>8} {np.count_nonzero(F[sel, 1] == 0):>8} "
                     f"{lo:>8.4f} - {hi:<8.4f}")
    return "\n".join(lines)


def pole_summary(poles: np.ndarray) -> str:
    """Angle of the dominant complex pair over the Pareto set (Fig. 7's +-45 degree lines)."""
    cplx = np.where(np.abs(poles.imag) > 1e-9, poles, np.nan)
    upper = np.where(cplx.imag > 0, cplx, np.nan)
    # the pair with the largest real part among the complex ones
    j = np.nanargmax(np.where(np.isnan(upper.real), -np.inf, upper.real), axis=1)
    pair = upper[np.arange(len(poles)), j]
    ok = ~np.isnan(pair)
    angle = np.degrees(np.arctan2(pair[ok].imag, -pair[ok].real))
    zeta = np.cos(np.radians(angle))
    q = np.percentile(angle, [10, 50, 90])
    return (f"designs with a complex pair: {ok.sum()} of {len(poles)}\n"
            f"angle of that pair from the negative real axis: 10/50/90 % = "
            f"{q[0]:.1f} / {q[1]:.1f} / {q[2]:.1f} deg "
            f"(damping ratio median {np.median(zeta):.3f})")


def brute_force(problem: Problem, refine: tuple[int, ...] = (1, 1, 1)) -> groundtruth.GroundTruth:
    """Ground truth on the problem's grid refined by `refine` (every centre evaluated)."""
    divisions = np.array(problem.divisions) * np.array(refine)
    return groundtruth.brute_force(problem.evaluate, problem.bounds, divisions)


def compare(run: Run, truth: groundtruth.GroundTruth) -> dict[str, float]:
    """SCM result of `run` against the ground truth on the same grid."""
    if run.result.grid != truth.grid:
        raise ValueError(f"run and truth must share a grid; got {run.result.grid} and "
                         f"{truth.grid}")
    out = groundtruth.compare(run.result.cells, run.result.pareto_front, truth)
    out["n_evaluations"] = int(run.result.n_evaluations)
    return out


def format_comparison(comparison: dict[str, dict[str, float]],
                      truth: groundtruth.GroundTruth) -> str:
    """Table of SCM runs against the ground truth."""
    lines = [f"{'':18} {'cells':>7} {'found':>14} {'truly ND':>16} {'IGD':>8} {'Hausdorff':>9} "
             f"{'evaluations':>12}"]
    lines.append(f"{'brute force':18} {truth.cells.size:>7} {'all':>14} {'all':>16} "
                 f"{0:>8.4f} {0:>9.4f} {truth.n_evaluations:>12}")
    for name, c in comparison.items():
        found = round(c["recall"] * truth.cells.size)
        true = round(c["precision"] * c["n_cells"])
        lines.append(f"{name:18} {c['n_cells']:>7} {found:>6} ({100 * c['recall']:5.1f}%) "
                     f"{true:>6} ({100 * c['precision']:7.3f}%) {c['igd']:>8.4f} "
                     f"{c['hausdorff']:>9.4f} {c['n_evaluations']:>12}")
    lines.append("found: true non-dominated cells in the result; truly ND: result cells that are\n"
                 "truly non-dominated; distances in objectives normalised by the true front's "
                 "ideal and nadir")
    return "\n".join(lines)


def box_faces(problem: Problem, X: np.ndarray, *, within: float = 0.02) -> np.ndarray:
    """Label each design by the faces of the design box it lies near, e.g. ``"k_p = 50"``.

    A design is near a face when it lies within `within` times the box's extent of it.
    """
    lo, hi = problem.bounds[:, 0], problem.bounds[:, 1]
    margin = within * (hi - lo)
    at_lo, at_hi = X < lo + margin, X > hi - margin
    labels = []
    for row_lo, row_hi in zip(at_lo, at_hi, strict=True):
        parts = [f"{n} = {v:g}" for n, v, on in zip(problem.variable_names, lo, row_lo,
                                                      strict=True) if on]
        parts += [f"{n} = {v:g}" for n, v, on in zip(problem.variable_names, hi, row_hi,
                                                       strict=True) if on]
        labels.append(", ".join(parts) or "interior")
    return np.array(labels)


def format_faces(faces: np.ndarray, X: np.ndarray, problem: Problem) -> str:
    """How many Pareto cells lie on each face of the box."""
    names, counts = np.unique(faces, return_counts=True)
    order = np.argsort(-counts)
    return "\n".join(f"{names[i]:>22}: {counts[i]:>6} cells ({100 * counts[i] / len(X):.1f} %)"
                     for i in order)


def count_strands(X: np.ndarray, faces: np.ndarray) -> str:
    """Distinct lattice levels of the free coordinates on the two most populated faces."""
    names, counts = np.unique(faces[faces != "interior"], return_counts=True)
    out = []
    for name in names[np.argsort(-counts)][:2]:
        sel = faces == name
        levels = [np.unique(np.round(X[sel, j], 9)).size for j in range(X.shape[1])]
        out.append(f"face {name}: {sel.sum()} cells on {levels} distinct levels per axis")
    return "; ".join(out)


def strand_examples(front: np.ndarray, X: np.ndarray, faces: np.ndarray,
                    n: int = 4) -> np.ndarray:
    """`n` designs of the most populated face, on neighbouring strands, at small t_p."""
    names, counts = np.unique(faces[faces != "interior"], return_counts=True)
    rows = np.flatnonzero(faces == names[np.argmax(counts)])
    fast = rows[front[rows, 0] <= np.quantile(front[rows, 0], 0.25)]
    free = int(np.argmax([np.unique(X[fast, j]).size for j in range(X.shape[1])]))
    other = [j for j in range(X.shape[1]) if j != free]
    # strands: rows sharing the other free coordinate; pick the best e_IAE on n of them
    key = np.round(X[fast][:, other], 9)
    levels = np.unique(key, axis=0)
    picks = []
    for level in levels[np.linspace(0, len(levels) - 1, n).astype(int)]:
        on = fast[np.all(key == level, axis=1)]
        picks.append(on[np.argmin(front[on, 2])])
    return np.array(picks, dtype=int)


def missed(run: Run, truth: groundtruth.GroundTruth) -> np.ndarray:
    """Rows of ``truth.front`` whose cells `run` did not find."""
    return np.flatnonzero(~np.isin(truth.cells, run.result.cells))


def view_subset(front: np.ndarray, n_max: int = 6000, seed: int = 0) -> np.ndarray:
    """Rows of `front` to show in a linked view: all if at most `n_max`, else a fixed
    random subset of `n_max`. The design with the smallest last objective comes first.

    A rendered view stores a response per shown design within a 5 MB budget, so fewer
    designs keep more samples per response.
    """
    n = front.shape[0]
    best = int(np.argmin(front[:, -1]))
    if n <= n_max:
        rest = np.delete(np.arange(n), best)
    else:
        rng = np.random.default_rng(seed)
        rest = np.sort(rng.choice(np.delete(np.arange(n), best), n_max - 1, replace=False))
    return np.concatenate([[best], rest])
