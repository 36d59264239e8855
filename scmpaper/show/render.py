"""Where a figure goes: a live kernel's widgets, or static HTML for a page without a kernel.

The same notebook runs in two worlds. In a live kernel (JupyterLab) the linked view is a
widget whose clicks run Python; in the book (``scmpaper render``) every output must be
static HTML that works from disk. The switch between them is the environment variable
:data:`ENV_RENDER` alone, read at each call (no module state): ``SCMPAPER_RENDER=html``
means static pages. :func:`use_static_renderer` sets it, together with plotly's default
renderer, and the book's kernels run it before their first cell
(:data:`scmpaper.app.execution_cache.KERNEL_CONFIG`).

:func:`resolve_mode` answers ``"widget"`` or ``"html"`` for a view's ``mode="auto"``.
:data:`PLOTLY_CONFIG` is the plotly.js configuration of every figure drawn on a page:
the mouse wheel scrolls the page, not the 3-D scene under it (the zoom stays in the mode
bar), so a reader scrolling through the book is never caught by a figure.
"""

from __future__ import annotations

import os

ENV_RENDER = "SCMPAPER_RENDER"
#: plotly.js configuration of the figures on a page: sized by the page, the wheel scrolls.
PLOTLY_CONFIG = {"responsive": True, "scrollZoom": False, "displaylogo": False}
_MODES = ("auto", "widget", "html")


def static_pages() -> bool:
    """Whether this process writes static pages (``SCMPAPER_RENDER=html``).

    Returns
    -------
    bool
    """
    return os.environ.get(ENV_RENDER, "").lower() == "html"


def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython is a dependency of ipywidgets
        return False
    shell = get_ipython()
    return shell is not None and hasattr(shell, "kernel")


def resolve_mode(mode: str = "auto") -> str:
    """Return ``"widget"`` or ``"html"`` for `mode` (``"auto"``, ``"widget"`` or ``"html"``).

    Parameters
    ----------
    mode : {"auto", "widget", "html"}
        ``"auto"`` is ``"html"`` when this process writes static pages
        (:func:`static_pages`) or runs outside a kernel, ``"widget"`` in any other IPython
        kernel; the others are returned as they are.

    Returns
    -------
    str
        ``"widget"`` or ``"html"``.

    Raises
    ------
    ValueError
        For any other `mode`.

    Examples
    --------
    >>> resolve_mode("html"), resolve_mode("auto")  # no kernel here
    ('html', 'html')
    """
    if mode not in _MODES:
        raise ValueError(f"mode must be 'auto', 'widget' or 'html'; got {mode!r}")
    if mode != "auto":
        return mode
    if static_pages():
        return "html"
    return "widget" if _in_kernel() else "html"


def use_static_renderer() -> None:
    """Make this kernel write static HTML: plotly figures as HTML divs, linked views as HTML.

    Run in every kernel of the book build, before the first cell (the kernel
    configuration of :mod:`scmpaper.app.sphinx_ext`). The page loads plotly.js itself,
    from the site, so the divs carry neither plotly.js nor MathJax: plotly's own
    ``HtmlRenderer`` always adds a MathJax script from a CDN, this renderer none. The
    matplotlib figures of such a kernel carry the size of their smallest text in their PNG
    (:func:`scmpaper.show.figure_text.use_text_size_png`), so that a test of the built
    book can check that the text is readable at the width the page gives the figure.
    """
    import plotly.io as pio

    from .figure_text import use_text_size_png

    pio.renderers["scmpaper_html"] = _static_html_renderer()
    pio.renderers.default = "scmpaper_html"
    os.environ[ENV_RENDER] = "html"
    use_text_size_png()


def _static_html_renderer():
    """plotly renderer: a ``text/html`` div without plotly.js and without MathJax."""
    import plotly.io as pio
    from plotly.io._base_renderers import MimetypeRenderer

    class StaticHtml(MimetypeRenderer):
        def to_mimebundle(self, fig_dict):
            return {"text/html": pio.to_html(fig_dict, include_plotlyjs=False,
                                             include_mathjax=False, full_html=False,
                                             default_width="100%", default_height=525,
                                             validate=False, config=PLOTLY_CONFIG)}

    return StaticHtml()


__all__ = ["ENV_RENDER", "PLOTLY_CONFIG", "resolve_mode", "static_pages",
           "use_static_renderer"]
