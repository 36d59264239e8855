"""Design problems: the join between the control half and the cell mapping method.

A problem is a box, a default grid, a vectorised ``evaluate(X (n, q)) -> (n, k)`` and the
``response(x)`` of one design (:class:`Problem`, :mod:`.base`). The builders cover any
plant; the paper's own instances are built from them in :mod:`scmpaper.paper.instances`
(this layer knows nothing of the paper):

* :class:`PIDProblem` (:mod:`.pid_gains`) and :func:`pid_problem` (:mod:`.builders`): the
  gains of a PID-type controller for any strictly proper SISO plant, optionally delayed;
* :class:`LQRDelayProblem` (:mod:`.lqr_weights`): the LQR weights of a plant with an input
  delay of whole samples under digital control;
* :func:`dc_motor_gains` and :func:`~.more_gains.ladder_box` (:mod:`.more_gains`): one
  plant with 3 to 6 controller parameters (the derivative filter and set-point weights
  added to the gains), for problems beyond the paper's three;
* :class:`QuotientProblem` (:mod:`.quotient`): any problem with a scale invariance in the
  log-ratios of its variables;
* :func:`tie_free` (:mod:`.search`): a problem's tie-free search objectives (signed
  overshoot, peak time between samples) with the map back, for :func:`scmpaper.explore`.
* :func:`plant_family`, :class:`~.family.FamilyProblem` (:mod:`.family`) and
  :func:`family_problem` (:mod:`.builders`): robust design, each objective aggregated over
  a family of plants (``pid_problem(plants=...)``).

They take their objectives by name from :data:`scmpaper.control.objectives.REGISTRY`
(default ``("t_p", "M_p", "e_IAE")``, MOP (15)).
"""

from .base import Problem, StepResponse
from .builders import family_problem, pid_problem
from .family import FamilyProblem, plant_family
from .lqr_weights import LQRDelayProblem
from .more_gains import dc_motor_gains, ladder_box
from .pid_gains import PIDProblem
from .quotient import QuotientProblem
from .search import TieFree, tie_free

__all__ = ["FamilyProblem", "LQRDelayProblem", "PIDProblem", "Problem", "QuotientProblem",
           "StepResponse", "TieFree", "dc_motor_gains", "family_problem", "ladder_box",
           "pid_problem", "plant_family", "tie_free"]
