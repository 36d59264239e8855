"""Headless Chromium for the browser tests: Debian's binary, driven by playwright by path.

``test_browser`` (the built book) and ``test_jupyterlab`` (a live JupyterLab) share the
binary, its offline command line and the marks that skip them where it is missing.
"""

from __future__ import annotations

from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--enable-unsafe-swiftshader"]  # software WebGL for the 3-D scene
MARKS = [
    pytest.mark.browser,
    pytest.mark.slow,
    pytest.mark.skipif(not CHROMIUM.exists(),
                       reason="needs Debian's chromium at /usr/bin/chromium "
                              "(apt-get install chromium)"),
]


def launch(playwright):
    """Start headless Chromium from a ``sync_playwright()`` context."""
    return playwright.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=ARGS)
