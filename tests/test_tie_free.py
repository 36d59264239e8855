"""Tie-free search objectives (problems.search, control.peak_time) and the scale quotient of
a problem (problems.quotient): the surrogates break the ties, and map back exactly."""

import numpy as np
import pytest

from scmpaper.control.peak_time import interpolated_peak_time, sampled_peak_time
from scmpaper.paper import lqr_foptd, pid_oscillator
from scmpaper.problems import QuotientProblem, tie_free


def _designs(problem, n, seed=0):
    lo, hi = problem.bounds[:, 0], problem.bounds[:, 1]
    return lo + np.random.default_rng(seed).random((n, problem.n_var)) * (hi - lo)


def test_the_interpolated_peak_of_a_parabola_is_its_vertex():
    dt = 0.05
    t = np.arange(40) * dt
    vertices = np.array([0.3, 0.3125, 0.33, 0.9749, 1.2])
    y = 1.0 - (t[None, :] - vertices[:, None]) ** 2
    np.testing.assert_allclose(interpolated_peak_time(y, dt), vertices, atol=1e-12)
    # and the sampled peak time is the nearest sample
    np.testing.assert_allclose(sampled_peak_time(interpolated_peak_time(y, dt), dt),
                               dt * np.argmax(y, axis=1), atol=1e-15)


def test_edges_and_plateaus_keep_the_sampled_peak():
    y = np.array([[3.0, 2.0, 1.0, 0.0],    # peak at the first sample
                  [0.0, 1.0, 2.0, 3.0],    # at the last one: a response creeping up
                  [0.0, 1.0, 1.0, 1.0]])   # a plateau: its first sample, within a half
    t = interpolated_peak_time(y, 0.1)
    assert t[0] == 0.0 and t[1] == pytest.approx(0.3)
    assert 0.1 <= t[2] < 0.15
    np.testing.assert_allclose(sampled_peak_time(t, 0.1), [0.0, 0.3, 0.1])


@pytest.mark.parametrize("build", [pid_oscillator, lqr_foptd])
def test_the_true_objectives_come_back_exactly(build):
    problem = build()
    tf = tie_free(problem)
    X = _designs(problem, 3000)
    F = tf.evaluate(X)
    np.testing.assert_array_equal(tf.true_objectives(F), problem.evaluate(X))


def test_the_overshoots_plateau_is_broken():
    problem = pid_oscillator()
    X = _designs(problem, 3000)
    F = tie_free(problem).evaluate(X)
    clipped = problem.evaluate(X)[:, 1] == 0
    assert clipped.mean() > 0.05  # the plateau is there ...
    assert np.unique(F[clipped, 1]).size > 0.9 * clipped.sum()  # ... and is broken


def test_the_sampled_peak_time_ties_and_its_surrogate_does_not():
    problem = lqr_foptd()
    tf = tie_free(problem)
    assert tf.description == "signed overshoot M_p and peak time between the samples"
    X = _designs(problem, 2000, seed=1)
    t_p = problem.evaluate(X)[:, 0]
    surrogate = tf.evaluate(X)[:, 0]
    ok = np.isfinite(t_p)
    assert np.unique(t_p[ok]).size < 50  # multiples of dt
    assert np.unique(surrogate[ok]).size > 0.95 * ok.sum()
    assert np.all(np.abs(surrogate[ok] - t_p[ok]) < problem.dt / 2)


def test_no_surrogate_where_there_is_no_plateau():
    assert tie_free(pid_oscillator(overshoot="signed")) is None


def test_the_ratios_of_the_lqr_weights():
    full = lqr_foptd()
    ratios = lqr_foptd(parametrisation="ratios")
    assert isinstance(ratios, QuotientProblem) and ratios.n_var == 2
    Y = ratios.quotient.from_design(_designs(full, 500))
    np.testing.assert_array_equal(ratios.evaluate(Y), full.evaluate(ratios.to_design(Y)))
    # the objectives are those of every design with the same ratios (the invariance)
    X = _designs(full, 200, seed=2)
    same = ratios.evaluate(ratios.quotient.from_design(X))
    np.testing.assert_allclose(same, full.evaluate(X), rtol=1e-9, atol=1e-12)
    # a corner of the ratio box that no design of the box reaches: +inf, not evaluated
    corner = np.array([[ratios.bounds[0, 1], ratios.bounds[1, 0]]])
    assert not ratios.in_domain(corner)[0] and np.isinf(ratios.evaluate(corner)).all()
    assert ratios.search_objectives().description.startswith("signed overshoot")
    with pytest.raises(ValueError, match="parametrisation"):
        lqr_foptd(parametrisation="logs")
