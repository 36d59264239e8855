"""Tests of :mod:`scmpaper.cellmapping`."""
