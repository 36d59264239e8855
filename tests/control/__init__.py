"""Tests of :mod:`scmpaper.control`."""
