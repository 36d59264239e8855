"""The overshoot M_p of a step response, and its two conventions.

The paper defines the overshoot of MOP (15) from the largest value of the response, but a
response that stays below the reference has no overshoot to speak of. Two conventions:

``"clipped"`` (default, python-control's ``step_info`` and MATLAB's ``stepinfo``)
    ``M_p = max(0, (max y - r) / r)``: every response that stays below the reference has
    ``M_p = 0``, so such designs tie in M_p.
``"signed"``
    ``M_p = (max y - r) / r``: a response that peaks below the reference has a negative
    overshoot, how far below. No ties: the paper's Fig. 8 design has ``M_p = -3e-6``,
    which prints as 0 in the paper's four digits.

The step-objective routines compute the signed value; :func:`apply` turns it into the chosen
convention in one place for every caller.
"""

from __future__ import annotations

import numpy as np

from .._checks import one_of

#: The conventions of :func:`apply`.
OVERSHOOTS = ("clipped", "signed")


def check(overshoot: str) -> str:
    """Return `overshoot` if it names a convention of :data:`OVERSHOOTS`, else raise.

    Parameters
    ----------
    overshoot : str
        ``"clipped"`` or ``"signed"``.

    Returns
    -------
    str
    """
    return one_of(overshoot, OVERSHOOTS, "overshoot")


def apply(signed: np.ndarray, overshoot: str = "clipped") -> np.ndarray:
    """The overshoot in the chosen convention, from the signed ``(max y - r) / r``.

    Parameters
    ----------
    signed : ndarray
        Signed overshoot; +inf (an infeasible design) and NaN (a failed one) pass through.
    overshoot : {"clipped", "signed"}
        The convention.

    Returns
    -------
    ndarray

    Examples
    --------
    >>> apply(np.array([-3e-6, 0.25, np.inf]))
    array([0.  , 0.25,  inf])
    """
    check(overshoot)
    return np.maximum(0.0, signed) if overshoot == "clipped" else np.asarray(signed)
