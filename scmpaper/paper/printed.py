"""The numbers the paper prints, in one place.

Values are as printed in Hernández et al. (2013), Sect. 4, eqs. (17)-(25) and the captions
of Figs. 4 and 8, in the paper's units (its M_p of Fig. 4 is in percent). The paper's
instances (:mod:`scmpaper.paper.instances`: :func:`~scmpaper.paper.lqr_foptd`,
:func:`~scmpaper.paper.pid_oscillator`) read the plants, boxes and grids from here, and the
reproduction tables compare our results with the rest. This module is data only and
imports nothing; the layers below ``paper`` do not read it (they know nothing of the
paper).
"""

SECT41 = {
    # plant (17)-(18), digital control
    "K": 1.0,
    "T": 1.0,
    "tau": 0.5,
    "dt": 0.05,
    # design space (22) and grid
    "bounds": ((1.0, 3.0), (200.0, 500.0), (0.011, 0.0134)),
    "divisions": (20, 30, 10),
    # results
    "pareto_cells": 1198,
    "cpu_minutes": 27.0,
    "fig4_weights": (3.10, 495.0, 0.012),
    "fig4_k_x": (53.62, 110.93),
    "fig4_t_p": 1.05,
    "fig4_M_p_percent": 0.1839,
    "fig4_e_IAE": 0.4407,
}

SECT42 = {
    # oscillator (23), PID law (24)
    "omega_n": 5.0,
    "zeta": 0.01,
    # design space (25), grid, refinement and horizon T_ss
    "bounds": ((10.0, 50.0), (1.0, 30.0), (1.0, 2.0)),
    "divisions": (30, 18, 8),
    "refine": (7, 7, 7),
    "t_final": 20.0,
    # results
    "pareto_cells": 5961,
    "cpu_minutes": 20.0,
    "fig8_gains": (40.0, 2.8796, 1.9792),
    "fig8_t_p": 0.1555,
    "fig8_M_p": 0.0,
    "fig8_e_IAE": 0.2774,
}
