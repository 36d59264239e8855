"""The book's yardsticks: a held-out reference front per problem, in two sizes, and its scale.

Every comparison of methods in the book is scored against a reference built from no judged
run (:mod:`scmpaper.evaluation.reference`). The recipes are stated here, per problem and
size; each is built once and cached on disk (``$SCMPAPER_CACHE``):

* ``"full"`` -- the benchmarks' (``bench/bench_fair_comparison.py``, ``BENCHMARKS.md``):
  more than 10^6 designs for Sect. 4.2, minutes to build; notebook 04 shows the results
  scored on them, which the benchmark writes to ``data/comparison_*.csv``;
* ``"book"`` -- a smaller reference that a notebook can build from an empty cache in the
  time of a book build (well under two minutes each on two cores): notebook 06's ladder,
  and quick checks.

What each holds, per problem (:func:`recipe`):

* **Sect. 4.2** (``"sect42"``): a Sobol sample of the box, the archives of an NSGA-II and an
  MOEA/D run with held-out seeds, then lattices exactly on every face that front lies near
  (found from it: k_p = 50, k_d = 2 and two more);
* **Sect. 4.1** (``"sect41"``): the same parts, plus a grid of the ratios (Q1/R, Q2/R) -- the
  LQR weights' scale invariance: ``(Q1, Q2, R)`` and ``c (Q1, Q2, R)`` give the same gain
  (``tests/evaluation/test_samples.py`` checks it on the objectives);
* **the DC motor** of notebook 05 (``"dcmotor"``, the problem of ``examples/dc_motor.toml``
  passed in): Sobol, an NSGA-II and an MOEA/D archive, face lattices;
* **the ladder** of notebook 06 (``"ladder"``, q = 3 ... 6): Sobol, one NSGA-II archive at
  a few times the notebook's budget, face lattices in q - 1 dimensions.

Each yardstick states its box side for the thinned IGD+ (:data:`EPSILON`) and takes its
region of interest from the problem (:meth:`scmpaper.evaluation.normalisation.Region.of`:
t_p <= 1 s and e_IAE <= 1 s for the oscillator; the 99.5th-percentile rule for the others).
"""

from __future__ import annotations

from typing import Any

from .._checks import one_of
from ..evaluation.quality import Yardstick
from ..evaluation.reference import (
    HELD_OUT_SEEDS,
    Archive,
    FaceGrids,
    HeldOutReference,
    Part,
    ScaleQuotient,
    Sobol,
    held_out_reference,
)
from .instances import lqr_foptd, oscillator_gains, pid_oscillator

#: The problems with a recipe.
PROBLEMS = ("sect41", "sect42", "dcmotor", "ladder")

#: The sizes of each recipe.
SIZES = ("book", "full")

#: Box side of the thinned reference, per problem (normalised objectives). Sect. 4.1's front
#: is a set of curves (t_p takes multiples of the sample time), which a coarser box would
#: thin to some 200 points.
EPSILON = {"sect41": 0.002, "sect42": 0.01, "dcmotor": 0.02, "ladder": 0.01}

_S = HELD_OUT_SEEDS


#: The archive budgets of the ladder's references: the notebook's SCM budgets at q = 3 ... 6
#: are about 1.5e3, 4.5e3, 2.3e4 and 1.0e5; the benchmark's (the paper's resolution) 7.9e3,
#: 2.8e4, 1.6e5 and 6.8e5.
LADDER_BUDGETS = {"book": {3: 15_000, 4: 30_000, 5: 80_000, 6: 150_000},
                  "full": {3: 100_000, 4: 200_000, 5: 500_000, 6: 1_000_000}}


def _ladder(q: int, size: str) -> tuple[Part, ...]:
    budget = LADDER_BUDGETS[size][q]
    return (Sobol(15 if size == "book" else 17),
            Archive("nsga2", budget, max(200, budget // 200), _S),
            FaceGrids(40_000 if size == "book" else 200_000))


def recipe(name: str, size: str = "full", q: int | None = None) -> tuple[Part, ...]:
    """The parts of a problem's held-out reference.

    Parameters
    ----------
    name : {"sect41", "sect42", "dcmotor", "ladder"}
        The problem.
    size : {"book", "full"}
        The notebooks' or the benchmarks' reference.
    q : int, optional
        For ``"ladder"``: the number of design variables, 3 to 6.

    Returns
    -------
    tuple of Part
    """
    one_of(name, PROBLEMS, "name")
    one_of(size, SIZES, "size")
    book = size == "book"
    if name == "ladder":
        return _ladder(one_of(q, (3, 4, 5, 6), "q"), size)
    if name == "sect42":
        if book:
            return (Sobol(18), Archive("nsga2", 150_000, 500, _S), FaceGrids(250_000))
        return (Sobol(20), Archive("nsga2", 600_000, 1000, _S),
                Archive("moead", 600_000, 100, _S + 1), FaceGrids(490_000))
    if name == "sect41":
        if book:
            return (Sobol(14), Archive("nsga2", 60_000, 200, _S), ScaleQuotient(1_000_000),
                    FaceGrids(62_500))
        return (Sobol(16), Archive("nsga2", 300_000, 300, _S),
                Archive("moead", 300_000, 100, _S + 1), ScaleQuotient(2_250_000),
                FaceGrids(250_000))
    # the DC motor: its objectives cost about 6 us a design compiled, 4 times Sect. 4.2's
    if book:
        return (Sobol(13), Archive("nsga2", 40_000, 200, _S), FaceGrids(10_000))
    return (Sobol(15), Archive("nsga2", 400_000, 1000, _S),
            Archive("moead", 400_000, 100, _S + 1), FaceGrids(40_000))


def problem_of(name: str, q: int | None = None) -> Any:
    """The problem a recipe is for (the DC motor's comes from its problem file, see below).

    Parameters
    ----------
    name : {"sect41", "sect42", "ladder"}
        The problem; ``"dcmotor"`` is read from ``examples/dc_motor.toml`` by the caller
        (``scmpaper.app.problem_files.load_spec(path).problem``) and passed to
        :func:`reference`.
    q : int, optional
        For ``"ladder"``.

    Returns
    -------
    Problem
    """
    one_of(name, ("sect41", "sect42", "ladder"), "name (the DC motor's problem is passed in)")
    if name == "sect41":
        return lqr_foptd()
    if name == "sect42":
        return pid_oscillator()
    return oscillator_gains(one_of(q, (3, 4, 5, 6), "q"))


def reference(name: str, size: str = "full", *, problem: Any = None, q: int | None = None,
              progress: bool = False) -> HeldOutReference:
    """A problem's held-out reference, from the cache or built (and cached).

    Parameters
    ----------
    name : {"sect41", "sect42", "dcmotor", "ladder"}
        The problem.
    size : {"book", "full"}
        See the module docstring.
    problem : Problem, optional
        The problem; required for ``"dcmotor"``, else :func:`problem_of`.
    q : int, optional
        For ``"ladder"``.
    progress : bool
        Progress bars of the sampled parts.

    Returns
    -------
    HeldOutReference
    """
    parts = recipe(name, size, q)
    if problem is None:
        problem = problem_of(name, q)
    return held_out_reference(problem, parts, progress=progress)


def yardstick(ref: HeldOutReference, name: str) -> Yardstick:
    """The yardstick of a problem's reference, with the problem's box side.

    Parameters
    ----------
    ref : HeldOutReference
        From :func:`reference`.
    name : str
        The problem (for :data:`EPSILON`).

    Returns
    -------
    Yardstick
    """
    return ref.yardstick(eps=EPSILON[one_of(name, PROBLEMS, "name")])


__all__ = ["EPSILON", "LADDER_BUDGETS", "PROBLEMS", "SIZES", "problem_of", "recipe", "reference",
           "yardstick"]
