"""Tests of :mod:`scmpaper.app`."""
