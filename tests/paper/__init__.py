"""Tests of :mod:`scmpaper.paper`."""
