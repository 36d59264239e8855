"""Design problems described in a small TOML file (``scmpaper solve problem.toml``).

A problem file describes a SISO plant, a controller structure, the design box and
grid, and the objectives; :func:`load_spec` turns it into a :class:`ProblemSpec` whose
``problem`` is a :class:`scmpaper.problems.PIDProblem` built by
:func:`scmpaper.problems.pid_problem` (the builder of the paper's Sect. 4.2 problem).
Example (``examples/dc_motor.toml``)::

    name = "DC motor speed, filtered PID"

    [plant]                 # P(s) = num(s) / den(s), highest power first
    num = [0.01]
    den = [0.005, 0.06, 0.1001]
    delay = 0.0             # optional input delay (s), CTA in the time domain

    [controller]
    structure = "pidf"      # pid | pid_error | pidf | pi | pd
    filter_N = 100.0        # optional, "pidf" only

    [design]                # one row [lo, hi] per controller variable
    bounds = [[1.0, 200.0], [1.0, 300.0], [0.1, 10.0]]
    divisions = [10, 10, 8]
    refine = [[2, 2, 2]]    # optional

    [objectives]
    names = ["ITAE", "M_p", "u_max", "phase_margin"]
    t_final = 3.0

    [decision]              # optional: constraints as upper bounds on objectives
    constraints = ["M_p <= 0.05"]

Every error names the field it is about (``plant.den: ...``).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import control
import numpy as np

from ..control.controllers import STRUCTURES
from ..control.objectives import check_objectives
from ..evaluation import decision
from ..problems import PIDProblem, pid_problem

__all__ = ["ProblemSpec", "load_spec", "spec_from_dict"]

_SECTIONS = {"name": None, "plant": ("num", "den", "delay"),
             "controller": ("structure", "filter_N", "cta_order", "cta_scheme"),
             "design": ("bounds", "divisions", "refine"),
             "objectives": ("names", "t_final", "n_samples"),
             "decision": ("constraints",), "solver": ("cell_map",)}


@dataclass
class ProblemSpec:
    """A problem read from a TOML file: the problem, constraints and solver options.

    Attributes
    ----------
    problem : PIDProblem
        The design problem built by :func:`scmpaper.problems.pid_problem`.
    constraints : list of (str, str, float)
        The ``[decision]`` constraints as ``(objective, "<=" or ">=", value)``, each on one
        of the problem's objectives; empty when there are none.
    cell_map : str
        The ``[solver]`` cell map for :func:`scmpaper.cellmapping.scm.solve`,
        ``"descent"`` (default) or ``"dominance"``.
    source : str
        Where the problem came from: the file's path, or ``"<dict>"``.
    """

    problem: PIDProblem
    constraints: list[tuple[str, str, float]] = field(default_factory=list)
    cell_map: str = "descent"
    source: str = "<dict>"


def _get(d: Mapping[str, Any], section: str, key: str, *, required: bool = True,
         default: Any = None) -> Any:
    sec = d.get(section, {})
    if not isinstance(sec, Mapping):
        raise ValueError(f"{section}: must be a table ([{section}])")
    if key not in sec:
        if required:
            raise ValueError(f"{section}.{key}: missing field")
        return default
    return sec[key]


def _numbers(value: Any, where: str, *, min_len: int = 1) -> list[float]:
    if not isinstance(value, list) or len(value) < min_len:
        raise ValueError(f"{where}: must be a list of at least {min_len} number(s); got "
                         f"{value!r}")
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        raise ValueError(f"{where}: must hold numbers only; got {value!r}")
    out = [float(v) for v in value]
    if not all(np.isfinite(out)):
        raise ValueError(f"{where}: must be finite; got {value!r}")
    return out


def _integers(value: Any, where: str) -> list[int]:
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool)
                                              and v >= 1 for v in value):
        raise ValueError(f"{where}: must be a list of whole numbers >= 1; got {value!r}")
    return list(value)


def _plant(d: Mapping[str, Any]) -> tuple[control.TransferFunction, float]:
    num = _numbers(_get(d, "plant", "num"), "plant.num")
    den = _numbers(_get(d, "plant", "den"), "plant.den", min_len=2)
    num = list(np.trim_zeros(np.asarray(num), "f")) or [0.0]
    if den[0] == 0:
        raise ValueError(f"plant.den: the leading coefficient must be non-zero; got {den}")
    if not any(num):
        raise ValueError("plant.num: must not be all zeros")
    if len(num) >= len(den):
        raise ValueError(f"plant.den: the plant must be strictly proper (degree of den > "
                         f"degree of num); got num of degree {len(num) - 1} and den of "
                         f"degree {len(den) - 1}")
    delay = _get(d, "plant", "delay", required=False, default=0.0)
    if not isinstance(delay, int | float) or isinstance(delay, bool) or not delay >= 0:
        raise ValueError(f"plant.delay: must be a number >= 0; got {delay!r}")
    return control.tf(num, den), float(delay)


def spec_from_dict(d: Mapping[str, Any], source: str = "<dict>") -> ProblemSpec:
    """Build a :class:`ProblemSpec` from the parsed TOML mapping `d`.

    Parameters
    ----------
    d : mapping
        The parsed file: sections ``name``, ``plant``, ``controller``, ``design``,
        ``objectives``, ``decision`` and ``solver`` as in the module docstring.
    source : str
        Where `d` came from, used as prefix of the errors raised by the problem builder
        and stored in :attr:`ProblemSpec.source`.

    Returns
    -------
    ProblemSpec

    Raises
    ------
    ValueError
        Naming the field (``section.key: ...``) for a missing or bad field, an unknown
        section or key, an unknown objective or controller, a non-proper plant, or
        bounds of the wrong length.
    """
    for key in d:
        if key not in _SECTIONS:
            raise ValueError(f"{key}: unknown section; expected one of {list(_SECTIONS)}")
        allowed = _SECTIONS[key]
        if allowed is not None:
            if not isinstance(d[key], Mapping):
                raise ValueError(f"{key}: must be a table ([{key}])")
            extra = sorted(set(d[key]) - set(allowed))
            if extra:
                raise ValueError(f"{key}.{extra[0]}: unknown field; expected one of "
                                 f"{list(allowed)}")
    plant, delay = _plant(d)
    structure = _get(d, "controller", "structure", required=False, default="pid")
    if structure not in STRUCTURES:
        raise ValueError(f"controller.structure: must be one of {list(STRUCTURES)}; got "
                         f"{structure!r}")
    variables = STRUCTURES[structure][0]
    bounds = _get(d, "design", "bounds")
    if not isinstance(bounds, list) or len(bounds) != len(variables):
        raise ValueError(f"design.bounds: controller {structure!r} has {len(variables)} "
                         f"variables {list(variables)}, so bounds needs {len(variables)} rows "
                         f"[lo, hi]; got {bounds!r}")
    rows = [_numbers(b, f"design.bounds[{i}]", min_len=2) for i, b in enumerate(bounds)]
    for i, r in enumerate(rows):
        if len(r) != 2 or not r[0] < r[1]:
            raise ValueError(f"design.bounds[{i}]: must be [lo, hi] with lo < hi; got {r}")
    divisions = _integers(_get(d, "design", "divisions"), "design.divisions")
    if len(divisions) != len(variables):
        raise ValueError(f"design.divisions: needs {len(variables)} entries; got {divisions}")
    refine = _get(d, "design", "refine", required=False, default=[])
    if not isinstance(refine, list):
        raise ValueError(f"design.refine: must be a list of lists; got {refine!r}")
    refine = [_integers(r, f"design.refine[{i}]") for i, r in enumerate(refine)]
    for i, r in enumerate(refine):
        if len(r) != len(variables):
            raise ValueError(f"design.refine[{i}]: needs {len(variables)} entries; got {r}")
    names = _get(d, "objectives", "names")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ValueError(f"objectives.names: must be a list of names; got {names!r}")
    names = check_objectives(names, name="objectives.names")
    t_final = _get(d, "objectives", "t_final")
    if not isinstance(t_final, int | float) or isinstance(t_final, bool) or not t_final > 0:
        raise ValueError(f"objectives.t_final: must be a number > 0; got {t_final!r}")
    options: dict[str, Any] = {}
    for sec, key in (("controller", "filter_N"), ("controller", "cta_order"),
                     ("controller", "cta_scheme"), ("objectives", "n_samples")):
        value = _get(d, sec, key, required=False)
        if value is not None:
            options[key] = value
    constraints = _get(d, "decision", "constraints", required=False, default=[])
    if not isinstance(constraints, list):
        raise ValueError(f"decision.constraints: must be a list of strings; got {constraints!r}")
    try:
        parsed = [decision.parse_constraint(str(c)) for c in constraints]
    except ValueError as exc:
        raise ValueError(f"decision.constraints: {exc}") from None
    for c in parsed:
        if c[0] not in names:
            raise ValueError(f"decision.constraints: {c[0]!r} is not one of the objectives "
                             f"{list(names)}")
    solver_map = _get(d, "solver", "cell_map", required=False, default="descent")
    try:
        problem = pid_problem(plant, np.array(rows), tuple(divisions), controller=structure,
                              objectives=names, refine=tuple(tuple(r) for r in refine),
                              t_final=float(t_final), delay=delay,
                              name=str(d.get("name", f"{structure} controller")), **options)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None
    return ProblemSpec(problem=problem, constraints=parsed, cell_map=solver_map, source=source)


def load_spec(path: str | Path) -> ProblemSpec:
    """Read a problem file (TOML, see the module docstring) into a :class:`ProblemSpec`.

    Parameters
    ----------
    path : str or Path
        The problem file.

    Returns
    -------
    ProblemSpec
        With ``source`` set to `path`.

    Raises
    ------
    ValueError
        If the file does not exist, is not valid TOML, or describes a bad problem (see
        :func:`spec_from_dict`).
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            d = tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    return spec_from_dict(d, source=str(path))
