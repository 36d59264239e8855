"""The numbers the paper prints, in one place, for the reproduction tables.

Values are as printed in Hernández et al. (2013), Sect. 4 and the captions of
Figs. 4 and 8, in the paper's units (its M_p of Fig. 4 is in percent; see
NOTES in the notebooks).
"""

SECT41 = {
    "divisions": (20, 30, 10),
    "bounds": ((1.0, 3.0), (200.0, 500.0), (0.011, 0.0134)),
    "pareto_cells": 1198,
    "cpu_minutes": 27.0,
    "fig4_weights": (3.10, 495.0, 0.012),
    "fig4_k_x": (53.62, 110.93),
    "fig4_t_p": 1.05,
    "fig4_M_p_percent": 0.1839,
    "fig4_e_IAE": 0.4407,
}

SECT42 = {
    "divisions": (30, 18, 8),
    "refine": (7, 7, 7),
    "bounds": ((10.0, 50.0), (1.0, 30.0), (1.0, 2.0)),
    "t_final": 20.0,
    "pareto_cells": 5961,
    "cpu_minutes": 20.0,
    "fig8_gains": (40.0, 2.8796, 1.9792),
    "fig8_t_p": 0.1555,
    "fig8_M_p": 0.0,
    "fig8_e_IAE": 0.2774,
}
