"""Tests of :mod:`scmpaper.problems`."""
