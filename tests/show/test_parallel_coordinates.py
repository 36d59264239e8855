"""Parallel coordinates take the constraints in the form constraint_mask takes them."""

import numpy as np
import pytest

from scmpaper.evaluation.decision import constraint_mask
from scmpaper.show.parallel_coordinates import parallel_coordinates

NAMES = ["ITAE", "M_p", "phase_margin"]
F = np.array([[0.05, 0.01, -60.0], [0.2, 0.0, -40.0], [0.08, 0.08, -50.0]])


def _ranges(fig):
    return {d.label: tuple(d.constraintrange) for d in fig.data[0].dimensions
            if d.constraintrange is not None}


def test_one_list_of_constraints_serves_the_mask_and_the_figure():
    constraints = ["M_p <= 0.05", "PM >= 45", "ITAE <= 0.1"]
    assert constraint_mask(F, NAMES, constraints).tolist() == [True, False, False]
    ranges = _ranges(parallel_coordinates(F, NAMES, constraints=constraints))
    assert ranges == {"M_p": (0.0, 0.05), "PM [deg]": (45.0, 60.0), "ITAE": (0.05, 0.1)}
    # the designs whose lines stay bright are the ones the mask keeps
    PM = -F[:, 2]
    inside = ((F[:, 1] <= 0.05) & (PM >= 45) & (F[:, 0] <= 0.1))
    np.testing.assert_array_equal(inside, constraint_mask(F, NAMES, constraints))


def test_the_minimised_form_and_the_mapping_draw_the_same_ranges():
    a = _ranges(parallel_coordinates(F, NAMES, constraints=["phase_margin <= -45"]))
    b = _ranges(parallel_coordinates(F, NAMES, constraints={"phase_margin": -45.0}))
    c = _ranges(parallel_coordinates(F, NAMES, constraints=[("phase_margin", "<=", -45.0)]))
    assert a == b == c == {"PM [deg]": (45.0, 60.0)}


def test_labels_sit_above_the_axes_and_an_unknown_name_is_refused():
    trace = parallel_coordinates(F, NAMES).data[0]
    assert trace.labelside == "top" and trace.labelangle == 0
    with pytest.raises(ValueError, match="unknown objective 'GM'"):
        parallel_coordinates(F, NAMES, constraints=["GM >= 3"])


def test_marked_designs_get_their_own_colour_and_the_front_is_grey():
    fig = parallel_coordinates(F, NAMES, marks={"knee": 0, "closest": 2})
    line = fig.data[0].line
    scale = [tuple(x) for x in line.colorscale]
    assert scale[0][0] == 0.0 and scale[-1][0] == 1.0  # a valid scale, from 0 to 1
    assert list(line.color) == [1, 0, 2] and (line.cmin, line.cmax) == (0, 2)

    def colour(code):  # the colour plotly draws for a code: its place code / cmax
        at = code / line.cmax
        return next(c for pos, c in reversed(scale) if pos <= at)

    assert colour(0) == "#d0d0d0" and len({colour(0), colour(1), colour(2)}) == 3
