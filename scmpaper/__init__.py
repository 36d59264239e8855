"""scmpaper: simple cell mapping for multi-objective feedback control design.

A reproducible companion to Hernández, Naranjani, Sardahi, Liang, Schütze and Sun,
"Simple cell mapping method for multi-objective optimal feedback control design",
Int. J. Dynam. Control 1:231-238 (2013), and a tool to use its method on your own plant.

The package in layers, bottom to top (each imports only from layers below it; the two
halves, problems and evaluation, show and paper are siblings that do not import each
other; the bottom modules ``_backend``, ``_checks``, ``_files`` and ``_progress`` serve
every layer)::

    cellmapping/   the method: grid and cells, cell maps, Hsu's unravelling,
                   Fliege-Svaiter directions, the non-dominance filter, solve(),
                   solve_blocked() (block by block, on a Dask cluster), and beyond
                   the grid: a continuous descent, polish(), scm_descent(), and
                   explore(problem, budget): the method sized by a budget
    control/       the control half: plants, controllers, delays (CTA), exact and
                   sampled step responses, LQR, the objective registry
    problems/      the join: a problem = bounds + grid + evaluate(X) + response(x)
    evaluation/    indicators, ground truth, reference fronts, evolutionary baselines,
                   analytic test problems, decision support (knee point, constraints)
    show/          figures named after the paper's, linked views, parallel coordinates
    paper/         the paper's printed numbers and its problems built from them
                   (lqr_foptd, pid_oscillator), the reproduction runs and tables
    app/           the command line, problem files, results on disk, the book

The two halves at the bottom do not know each other; ``problems`` is where they meet.
The names below are the ones a user needs first::

    >>> import scmpaper as scm
    >>> problem = scm.pid_oscillator()             # Sect. 4.2: box, grid, evaluate
    >>> result = scm.solve(problem, refine=[], progress=False)   # the first grid only
    >>> result.n_pareto, result.pareto_front.shape[1]
    (446, 3)
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("scmpaper")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

# The face is lazy (PEP 562): ``import scmpaper.cellmapping`` alone does not pull in
# python-control, plotly or the rest; each name below is imported on first use.
_EXPORTS = {
    # the method
    "CellGrid": "cellmapping", "SCMResult": "cellmapping", "nondominated": "cellmapping",
    "solve": "cellmapping", "solve_blocked": "cellmapping", "polish": "cellmapping",
    "scm_descent": "cellmapping", "explore": "cellmapping",
    # the join: problems of your own plant, and the paper's
    "LQRDelayProblem": "problems", "PIDProblem": "problems", "Problem": "problems",
    "pid_problem": "problems", "lqr_foptd": "paper", "pid_oscillator": "paper",
    # choosing a design
    "closest_to_ideal": "evaluation.decision", "constraint_mask": "evaluation.decision",
    "knee_point": "evaluation.decision",
    # seeing it
    "linked_view": "show.views",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    if name in _EXPORTS:
        import importlib

        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value  # later lookups skip this function
        return value
    raise AttributeError(f"module 'scmpaper' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
