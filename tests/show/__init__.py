"""Tests of :mod:`scmpaper.show`."""
