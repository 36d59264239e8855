"""Continuous-time closed loops: modes, exact step responses and exact step objectives.

* :mod:`.modal` -- eigenvalues and modal gains of a batch, trusted rows, stability;
* :mod:`.response` -- closed-form step responses (output, and output with control);
* :mod:`.exact` -- the objectives of MOP (15), ``t_p``, ``M_p`` and ``e_IAE`` (16), from
  roots of ``y'`` and of ``y - r`` and exact integrals, never from a sampled response.

:func:`step_objectives` runs the compiled kernel :mod:`scmpaper.control.kernels.continuous`
by default (``backend="compiled"``; threads: :func:`scmpaper.control.kernels.set_threads`)
and the numpy code of :mod:`.exact` with ``backend="numpy"`` (threads: ``exact.THREADS``).
"""

from .exact import SETTLE_FRACTION, step_objectives
from .modal import Modes, as_batch, eigenvalues, modal_decomposition, stable, stable_poles
from .response import step_response, step_responses

__all__ = ["SETTLE_FRACTION", "Modes", "as_batch", "eigenvalues", "modal_decomposition",
           "stable", "stable_poles", "step_objectives", "step_response", "step_responses"]
