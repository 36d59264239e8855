"""Tests of :mod:`scmpaper.evaluation`."""
