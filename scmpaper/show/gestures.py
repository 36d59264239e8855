"""The live linked view's gestures: a rotation that starts on a point, a tap plotly missed.

In a live kernel the view's Python sees only what plotly's ``FigureWidget`` reports (see
:mod:`scmpaper.show.views`): clicks, and the camera after a drag. :func:`same_camera`
tells a real rotation from plotly reporting the layout's own camera back with its last
digits changed; :func:`tap_detector` is the small anywidget (``static/tap_detector.js``)
that watches the pointer in the browser and sends Python the hovered point of a short
click that plotly did not report.
"""

from __future__ import annotations

import functools
from pathlib import Path

#: plotly's scene camera where the layout leaves a part of it out.
_DEFAULT_CAMERA = {"eye": {"x": 1.25, "y": 1.25, "z": 1.25}, "center": {"x": 0, "y": 0, "z": 0},
                   "up": {"x": 0, "y": 0, "z": 1}, "projection": {"type": "perspective"}}


def _full_camera(cam: dict | None) -> dict:
    """`cam` with plotly's defaults for the parts it leaves out (None: the default camera)."""
    cam = cam or {}
    return {k: ({**v, **{a: b for a, b in (cam.get(k) or {}).items() if b is not None}})
            for k, v in _DEFAULT_CAMERA.items()}


def same_camera(a: dict | None, b: dict | None, tol: float = 1e-6) -> bool:
    """Whether two cameras are the same view.

    plotly reports its layout's camera back with the last digits changed, and either
    camera may leave parts at plotly's defaults.

    Parameters
    ----------
    a, b : dict or None
        Scene cameras as plotly JSON (``eye``, ``center``, ``up``, ``projection``); None
        is plotly's default camera.
    tol : float
        Largest difference of a coordinate that is float noise.

    Returns
    -------
    bool

    Examples
    --------
    >>> same_camera({"eye": {"x": 1.25 + 1e-15}}, None)
    True
    >>> same_camera({"eye": {"x": 2.0}}, None)
    False
    """
    fa, fb = _flatten(_full_camera(a)), _flatten(_full_camera(b))
    if fa.keys() != fb.keys():
        return False
    return all(abs(fa[k] - fb[k]) <= tol if isinstance(fa[k], float) and isinstance(fb[k], float)
               else fa[k] == fb[k] for k in fa)


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        elif v is not None:
            out[prefix + k] = float(v) if isinstance(v, int | float) else v
    return out


def tap_detector(key: str):
    """The anywidget that sends a short click plotly did not report (see tap_detector.js).

    Parameters
    ----------
    key : str
        CSS class of the view's box: the detector watches the scatter inside it.

    Returns
    -------
    anywidget.AnyWidget
        An invisible widget whose ``tap`` trait becomes ``{"i": index, "n": count}`` at
        each such click.
    """
    import ipywidgets as w

    return _tap_detector_class()(key=key, layout=w.Layout(height="0px", width="0px"))


@functools.cache
def _tap_detector_class() -> type:
    """The widget class, made once, in the live view only (it needs anywidget)."""
    import anywidget
    import traitlets

    class TapDetector(anywidget.AnyWidget):
        # the live view's click fallback, run next to the FigureWidget scatter
        _esm = (Path(__file__).with_name("static") / "tap_detector.js").read_text(
            encoding="utf-8")
        key = traitlets.Unicode("").tag(sync=True)
        tap = traitlets.Dict({}).tag(sync=True)

    return TapDetector


__all__ = ["same_camera", "tap_detector"]
