"""Shared configuration of the tests.

The independent references the tests check against (brute-force dominance and
non-dominance, problems with known Pareto sets, the analytic second order loop) live in
:mod:`scmpaper.testing`, where ``bench/`` imports them too.
"""
