"""A linked view as HTML: the page fragment, a standalone page, and the assets they load.

:func:`view_fragment` assembles what a rendered page holds for one linked view: the two
figures' ``div``\\ s, the JSON of both figures and of the response store in a
``<script type="application/json">`` element, and the page script
(``static/linked_view.js``, shipped as package data) that draws them with plotly.js and
answers clicks. :func:`standalone_page` wraps a fragment in a page of its own, with
plotly.js from a file beside it (:func:`copy_plotlyjs`, from the installed ``plotly``
package: no CDN).
"""

from __future__ import annotations

import functools
import html
import json
import os
from pathlib import Path
from typing import Any

from .._files import atomic_copy


@functools.cache
def page_script() -> str:
    """The linked view's page script (``static/linked_view.js``), read once.

    It mirrors :meth:`scmpaper.show.views.LinkedView._apply`, ``show_space`` and the peak
    insertion, and decodes the store as :func:`scmpaper.show.viewdata.decode_signals`
    does. ``__UID__`` stands for the view's element id.

    Returns
    -------
    str
    """
    return (Path(__file__).with_name("static") / "linked_view.js").read_text(
        encoding="utf-8")


def json_for_script(obj: Any) -> str:
    """`obj` as compact JSON that is safe inside a ``<script>`` element.

    Parameters
    ----------
    obj : object
        Anything :func:`json.dumps` takes.

    Returns
    -------
    str
        The JSON with every ``</`` escaped, so that no ``</script>`` ends the element.

    Examples
    --------
    >>> json_for_script({"a": "</script>"})
    '{"a":"<\\\\/script>"}'
    """
    return json.dumps(obj, separators=(",", ":")).replace("</", "<\\/")


def view_fragment(uid: str, payload: dict[str, Any],
                  include_plotlyjs: bool | str = False) -> str:
    """The HTML of one linked view: its element, its data and its script.

    Parameters
    ----------
    uid : str
        Element id of the view; the figures are ``<uid>-scatter`` and ``<uid>-response``.
    payload : dict
        ``store`` (the response store), ``scatter`` and ``response`` (the figures as
        plotly JSON), as the page script reads them.
    include_plotlyjs : bool or str
        False: the page loads plotly.js itself (``scmpaper render`` pages do, in
        ``<head>``); True: inline it (about 4.7 MB); a str: the path or URL of a
        ``plotly.min.js`` to load with a script tag (use a local relative path).

    Returns
    -------
    str
    """
    parts = []
    if include_plotlyjs is True:
        from plotly.offline import get_plotlyjs

        parts.append(f"<script>{get_plotlyjs()}</script>")
    elif isinstance(include_plotlyjs, str):
        parts.append(f'<script src="{html.escape(include_plotlyjs)}"></script>')
    parts.append(
        # the script sizes both figures to the width the page gives the view
        f'<div id="{uid}" class="scmpaper-linked-view" style="display:flex;flex-wrap:wrap;'
        f'align-items:flex-start;width:100%;min-height:420px">'
        f'<div id="{uid}-scatter"></div><div id="{uid}-response"></div></div>')
    parts.append(f'<script type="application/json" id="{uid}-data">'
                 f"{json_for_script(payload)}</script>")
    parts.append(f"<script>{page_script().replace('__UID__', uid)}</script>")
    return "\n".join(parts)


def standalone_page(fragment: str, title: str) -> str:
    """A whole HTML page holding `fragment`.

    Parameters
    ----------
    fragment : str
        HTML of the page's body, e.g. :func:`view_fragment` with a plotly.js script tag.
    title : str
        The page's title (escaped).

    Returns
    -------
    str
    """
    return ("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>"
            f"{html.escape(title)}</title></head><body>\n{fragment}\n</body></html>\n")


def plotlyjs_source() -> Path:
    """The plotly.min.js that the installed plotly package ships (no network needed).

    Returns
    -------
    Path
    """
    import plotly

    return Path(plotly.__file__).parent / "package_data" / "plotly.min.js"


def copy_plotlyjs(dest: str | os.PathLike) -> Path:
    """Copy the plotly.min.js shipped with the plotly package to `dest` (atomically).

    Parameters
    ----------
    dest : path-like
        Target file.

    Returns
    -------
    Path
    """
    return atomic_copy(plotlyjs_source(), dest)


__all__ = ["copy_plotlyjs", "json_for_script", "page_script", "plotlyjs_source",
           "standalone_page", "view_fragment"]
