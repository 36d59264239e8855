"""The paper: its printed numbers, the reproduction runs, the tables and the analyses.

* :mod:`.printed` -- every number the paper prints (data only);
* :mod:`.instances` -- the paper's problems (:func:`lqr_foptd`, :func:`pid_oscillator`, the
  ladder :func:`oscillator_gains`), built from the printed numbers;
* :mod:`.reproduce` -- the runs of Sects. 4.1 and 4.2 and their checks by brute force;
* :mod:`.tables` -- the reproduction's tables (:class:`.table.Table`: HTML in a notebook,
  text in a terminal): reproduction rows, per-round counts, comparisons;
* :mod:`.counts` -- where the paper's Pareto cell counts may come from;
* :mod:`.fine_structure` -- where the strands of the Sect. 4.2 front come from;
* :mod:`.yardsticks` -- the held-out reference of each problem the book compares methods
  on, in the notebooks' and the benchmarks' sizes;
* :mod:`.comparison_tables` -- the tables of notebooks 04 and 06: SCM (+ descent) against
  the evolutionary baselines on held-out references.

Import the other submodules explicitly (``from scmpaper.paper import reproduce``): this
package imports only :mod:`.printed` and :mod:`.instances` itself, so that the instances
come without the reproduction machinery.
"""

from . import printed
from .instances import SECT42_REGION, lqr_foptd, oscillator_gains, pid_oscillator

__all__ = ["SECT42_REGION", "lqr_foptd", "oscillator_gains", "pid_oscillator", "printed"]
