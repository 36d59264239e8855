"""Objectives as a reader knows them: the quantity, not its minimised stand-in.

Every objective is minimised, so a quantity to maximise enters as its negative: the
``phase_margin`` objective is -PM (:data:`scmpaper.control.objectives.REGISTRY`, its
``sign``). That sign flip is internal to the minimisation; wherever a reader sees a value
(axes, colour bars, hover text, titles, tables) it is shown as the quantity itself, the
phase margin in degrees as a positive number. Objectives not in the registry (a problem's
own ``fun``) are shown as they are.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..control.objectives import REGISTRY


def shown_name(name: str) -> str:
    """The name a reader knows objective `name` by, with its unit: ``"PM [deg]"``.

    Parameters
    ----------
    name : str
        An objective name; a name outside the registry is returned as it is.

    Returns
    -------
    str
        ``name`` itself unless the objective is shown as another quantity (a negated one),
        whose name and unit are returned.
    """
    o = REGISTRY.get(name)
    if o is None or o.shown == name:
        return name
    return f"{o.shown} [{o.unit}]" if o.unit else o.shown


def shown_sign(name: str) -> float:
    """The factor that turns the value of objective `name` into the quantity shown.

    Parameters
    ----------
    name : str
        An objective name.

    Returns
    -------
    float
        -1.0 for an objective that is a negated quantity (``phase_margin``), else 1.0.
    """
    o = REGISTRY.get(name)
    return 1.0 if o is None else float(o.sign)


def shown(names: Sequence[str], F: np.ndarray) -> tuple[list[str], np.ndarray]:
    """Names and values of the objectives `names` as a reader sees them.

    Parameters
    ----------
    names : sequence of str
        Objective names, one per column of `F`.
    F : array_like, shape (m, k)
        Objective values as minimised.

    Returns
    -------
    names : list of str
        :func:`shown_name` of each.
    values : ndarray, shape (m, k)
        `F` with each column multiplied by its :func:`shown_sign` (a copy).

    Examples
    --------
    >>> names, values = shown(["M_p", "phase_margin"], [[0.05, -62.5]])
    >>> names, values.tolist()
    (['M_p', 'PM [deg]'], [[0.05, 62.5]])
    """
    F = np.array(F, dtype=float, ndmin=2)
    if F.shape[1] != len(names):
        raise ValueError(f"F must have {len(names)} columns to match names; got {F.shape}")
    signs = np.array([shown_sign(n) for n in names])
    return [shown_name(n) for n in names], F * signs


__all__ = ["shown", "shown_name", "shown_sign"]
