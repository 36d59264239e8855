"""The ``[plant_family]`` table of a problem file: a robust design over several plants.

With the table, the problem is :func:`scmpaper.problems.builders.family_problem` over the
``[plant]`` (the nominal, member 0) and the plants the table adds, each objective
aggregated over all of them. The members are given either as a list::

    [plant_family]
    members = [{num = [0.012], den = [0.006, 0.065, 0.1001]},
               {num = [0.008], den = [0.004, 0.055, 0.1001], delay = 0.01}]

or as ranges of the nominal's coefficients (an interval plant: the coefficients vary
independently), a number for a fixed coefficient and ``[lo, hi]`` for an uncertain one::

    [plant_family]
    den = [0.005, [0.05, 0.07], [0.09, 0.11]]
    points = 3              # per uncertain coefficient: a 3 x 3 grid here
    sampling = "grid"       # or "random" / "lhs" with samples = 20 and seed = 0

and, in both cases, the aggregate::

    aggregate = "worst"     # "worst" (default), "mean" or "quantile" with level = 0.9

Every error names the field (``plant_family.den[1]: ...``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

import control
import numpy as np

from ..problems.family import AGGREGATES, SAMPLINGS

__all__ = ["FIELDS", "read_family"]

#: The fields of the table.
FIELDS = ("members", "num", "den", "points", "sampling", "samples", "seed", "aggregate",
          "level")


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and bool(np.isfinite(v))


def _coefficients(value: Any, where: str) -> list[float | tuple[float, float]]:
    """A list of numbers and [lo, hi] ranges."""
    if not isinstance(value, list) or not value:
        raise ValueError(f"{where}: must be a list of numbers and [lo, hi] ranges; got "
                         f"{value!r}")
    out: list[float | tuple[float, float]] = []
    for i, v in enumerate(value):
        if _is_number(v):
            out.append(float(v))
        elif isinstance(v, list) and len(v) == 2 and all(map(_is_number, v)) and v[0] <= v[1]:
            out.append((float(v[0]), float(v[1])))
        else:
            raise ValueError(f"{where}[{i}]: must be a finite number or [lo, hi] with "
                             f"lo <= hi; got {v!r}")
    return out


def _whole(t: Mapping[str, Any], key: str, default: int, minimum: int) -> int:
    v = t.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or not minimum <= v <= 10_000:
        raise ValueError(f"plant_family.{key}: must be a whole number in [{minimum}, "
                         f"10,000]; got {v!r}")
    return v


def _choice(t: Mapping[str, Any], key: str, options: tuple[str, ...], default: str) -> str:
    v = t.get(key, default)
    if v not in options:
        raise ValueError(f"plant_family.{key}: must be one of {list(options)}; got {v!r}")
    return v


def _members(value: Any) -> list[tuple[control.TransferFunction, float]]:
    if not isinstance(value, list) or not value:
        raise ValueError(f"plant_family.members: must be a list of tables {{num = [...], "
                         f"den = [...]}}; got {value!r}")
    out = []
    for i, m in enumerate(value):
        where = f"plant_family.members[{i}]"
        if not isinstance(m, Mapping) or set(m) - {"num", "den", "delay"} or \
                not {"num", "den"} <= set(m):
            raise ValueError(f"{where}: must be a table with num, den and optionally delay; "
                             f"got {m!r}")
        num = [_fixed(c, f"{where}.num") for c in _coefficients(m["num"], f"{where}.num")]
        den = [_fixed(c, f"{where}.den") for c in _coefficients(m["den"], f"{where}.den")]
        delay = m.get("delay", 0.0)
        if not _is_number(delay) or delay < 0:
            raise ValueError(f"{where}.delay: must be a number >= 0; got {delay!r}")
        out.append((_tf(num, den, where), float(delay)))
    return out


def _fixed(c: float | tuple[float, float], where: str) -> float:
    if isinstance(c, tuple):
        raise ValueError(f"{where}: a member's coefficients are numbers, not ranges; got "
                         f"{list(c)}")
    return c


def _tf(num: list[float], den: list[float], where: str) -> control.TransferFunction:
    num_t, den_t = np.trim_zeros(np.asarray(num), "f"), np.trim_zeros(np.asarray(den), "f")
    if num_t.size == 0:
        raise ValueError(f"{where}: num must not be all zeros")
    if den_t.size == 0 or den[0] == 0:
        raise ValueError(f"{where}: the leading coefficient of den must be non-zero; got {den}")
    if num_t.size >= den_t.size:
        raise ValueError(f"{where}: the plant must be strictly proper (degree of den > "
                         f"degree of num); got degrees {num_t.size - 1} and {den_t.size - 1}")
    return control.tf(num_t.tolist(), den_t.tolist())


def _ranges(t: Mapping[str, Any], nominal: control.TransferFunction, delay: float
            ) -> list[tuple[control.TransferFunction, float]]:
    """Members from coefficient ranges around the nominal's coefficients."""
    nom = {"num": list(np.atleast_1d(nominal.num[0][0])),
           "den": list(np.atleast_1d(nominal.den[0][0]))}
    coeffs = {}
    for key in ("num", "den"):
        if key not in t:
            coeffs[key] = [float(c) for c in nom[key]]
            continue
        coeffs[key] = _coefficients(t[key], f"plant_family.{key}")
        if len(coeffs[key]) != len(nom[key]):
            raise ValueError(f"plant_family.{key}: must have one entry per coefficient of "
                             f"plant.{key} ({len(nom[key])}); got {len(coeffs[key])}")
    slots = [(k, i, c) for k in ("num", "den") for i, c in enumerate(coeffs[k])
             if isinstance(c, tuple)]
    if not slots:
        raise ValueError("plant_family: num or den must give at least one coefficient as a "
                         "range [lo, hi]")
    sampling = _choice(t, "sampling", SAMPLINGS, "grid")
    if sampling == "grid":
        if "samples" in t:
            raise ValueError("plant_family.samples: only the random samplings use it; "
                             "sampling is 'grid' (use points)")
        k = _whole(t, "points", 3, 1)
        axes = [np.linspace(lo, hi, k) if k > 1 else np.array([(lo + hi) / 2])
                for _, _, (lo, hi) in slots]
        points = np.array(list(itertools.product(*axes)))
    else:
        if "points" in t:
            raise ValueError(f"plant_family.points: only sampling 'grid' uses it; sampling is "
                             f"{sampling!r} (use samples)")
        count = _whole(t, "samples", 20, 1)
        rng = np.random.default_rng(_whole(t, "seed", 0, 0))
        if sampling == "random":
            unit = rng.random((count, len(slots)))
        else:
            import scipy.stats

            unit = scipy.stats.qmc.LatinHypercube(d=len(slots), seed=rng).random(count)
        box = np.array([c for _, _, c in slots])
        points = box[:, 0] + unit * (box[:, 1] - box[:, 0])
    out = []
    for row in points:
        value = {k: [c if not isinstance(c, tuple) else np.nan for c in coeffs[k]]
                 for k in ("num", "den")}
        for (k, i, _), v in zip(slots, row, strict=True):
            value[k][i] = float(v)
        out.append((_tf(value["num"], value["den"], "plant_family"), delay))
    return out


def read_family(table: Any, nominal: control.TransferFunction, delay: float
                ) -> tuple[list[tuple[control.TransferFunction, float]], dict[str, Any]]:
    """The members and the aggregate of a ``[plant_family]`` table.

    Parameters
    ----------
    table : mapping
        The parsed table.
    nominal : control.TransferFunction
        The ``[plant]``, member 0.
    delay : float
        Its delay (s), also that of the members built from coefficient ranges.

    Returns
    -------
    plants : list of (TransferFunction, float)
        The members with their delays, the nominal first.
    options : dict
        ``aggregate`` and (for ``"quantile"``) ``level``, for
        :func:`scmpaper.problems.builders.family_problem`.

    Raises
    ------
    ValueError
        ``"plant_family.<field>: ..."`` for an unknown or bad field, both ``members`` and
        coefficient ranges, or a member that is not a strictly proper plant.
    """
    if not isinstance(table, Mapping):
        raise ValueError("plant_family: must be a table ([plant_family])")
    extra = sorted(set(table) - set(FIELDS))
    if extra:
        raise ValueError(f"plant_family.{extra[0]}: unknown field; expected one of "
                         f"{list(FIELDS)}")
    if "members" in table:
        clash = sorted(set(table) & {"num", "den", "points", "sampling", "samples", "seed"})
        if clash:
            raise ValueError(f"plant_family.{clash[0]}: give members or coefficient ranges, "
                             "not both")
        members = _members(table["members"])
    else:
        members = _ranges(table, nominal, delay)
    aggregate = _choice(table, "aggregate", AGGREGATES, "worst")
    options: dict[str, Any] = {"aggregate": aggregate}
    if "level" in table:
        if aggregate != "quantile":
            raise ValueError(f"plant_family.level: only aggregate 'quantile' uses it; "
                             f"aggregate is {aggregate!r}")
        level = table["level"]
        if not _is_number(level) or not 0 < level <= 1:
            raise ValueError(f"plant_family.level: must be a number in (0, 1]; got {level!r}")
        options["level"] = float(level)
    return [(nominal, delay)] + members, options
