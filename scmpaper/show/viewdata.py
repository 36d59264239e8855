"""Response samples of a linked view's HTML mode and their compact encoding.

A rendered page has no kernel to compute ``problem.response(x)`` when a point is
clicked, so :class:`scmpaper.show.views.LinkedView` stores every design's step response
(output y and control u, the curves of the paper's Figs. 4 and 8) in the page:
resampled on one shared display grid (:func:`display_grid`, :func:`sample_responses`),
with each response's own peak (t_p and M_p of Sect. 3, objectives (15)-(16)) kept
exactly, and quantised to 12 bits per sample as plain strings (:func:`encode_signals`,
:func:`decode_signals`, :func:`response_store`). :func:`samples_for_budget` picks the
number of samples that keeps the page within a size budget.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: URL-safe base64 alphabet: two characters encode one 12-bit sample (see :func:`encode_signals`).
_ALPHABET = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"
_LEVELS = 4095


def display_grid(t: np.ndarray, n_samples: int, warp: float = 4.0) -> np.ndarray:
    """Time grid for drawing a response sampled at `t`, at most `n_samples` points.

    A response sampled on no more than `n_samples` points keeps its own grid (a
    digital loop, Sect. 4.1). Otherwise the grid is ``t0 + (T - t0) expm1(warp s) /
    expm1(warp)`` for s uniform in [0, 1]: dense where a step response moves fast
    (the first rise, near t = 0) and sparse in its slow tail.

    Parameters
    ----------
    t : array_like, shape (m,)
        Increasing sample times of the responses.
    n_samples : int
        Largest number of points of the display grid.
    warp : float
        How much denser the grid is at the start than at the end (> 0).

    Returns
    -------
    ndarray, shape (min(m, n_samples),)
        From ``t[0]`` to ``t[-1]``.
    """
    t = np.asarray(t, dtype=float)
    if t.size <= n_samples:
        return t.copy()
    s = np.linspace(0.0, 1.0, n_samples)
    return t[0] + (t[-1] - t[0]) * np.expm1(warp * s) / np.expm1(warp)


def sample_responses(problem: Any, X: np.ndarray, n_samples: int = 300) -> dict[str, np.ndarray]:
    """Step responses of a batch of designs, resampled for display.

    Parameters
    ----------
    problem : Problem
        Anything with ``response(x) -> (t, y, u)``.
    X : ndarray, shape (m, q)
        Designs.
    n_samples : int
        Points of the shared display grid (:func:`display_grid`).

    Returns
    -------
    dict
        ``t`` (n,) display grid; ``y``, ``u`` (m, n) output and control linearly
        interpolated from each design's own response; ``peak`` (m, 2) the time
        and value of each response's largest sample, so that the drawn peak is
        the response's own (t_p and M_p of Sect. 3) and not a grid point near it.

    Notes
    -----
    A problem with a batched ``responses(X) -> (t, Y, U)`` is asked for chunks of
    designs at once; otherwise this loops over ``response(x)``, one design at a time.
    """
    X = np.asarray(X, dtype=float)
    m = X.shape[0]
    if m == 0:
        empty = np.empty((0, 0))
        return {"t": np.empty(0), "y": empty, "u": empty, "peak": np.empty((0, 2))}
    batched = getattr(problem, "responses", None)
    chunks = ([batched(X[i:i + _CHUNK]) for i in range(0, m, _CHUNK)] if batched else
              [_stack([problem.response(x) for x in X])])
    t = display_grid(chunks[0].t, n_samples)
    Y = np.concatenate([_interp_rows(t, c.t, c.y) for c in chunks])
    U = np.concatenate([_interp_rows(t, c.t, c.u) for c in chunks])
    peak = np.concatenate([_peaks(c.t, c.y) for c in chunks])
    return {"t": t, "y": Y, "u": U, "peak": peak}


_CHUNK = 1000


def _stack(responses: list) -> Any:
    """One (t, Y, U) triple from single responses sharing their time grid."""
    from types import SimpleNamespace

    return SimpleNamespace(t=np.asarray(responses[0].t),
                           y=np.array([r.y for r in responses]),
                           u=np.array([r.u for r in responses]))


def _interp_rows(t: np.ndarray, tr: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Linear interpolation of every row of V (sampled at tr) at the times t."""
    j = np.clip(np.searchsorted(tr, t, side="right") - 1, 0, tr.size - 2)
    w = (t - tr[j]) / (tr[j + 1] - tr[j])
    return V[:, j] * (1 - w) + V[:, j + 1] * w


def _peaks(t: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Time and value of each row's largest sample, (m, 2)."""
    j = np.argmax(Y, axis=1)
    return np.column_stack([t[j], Y[np.arange(len(Y)), j]])


def encode_signals(V: np.ndarray) -> tuple[list[str], np.ndarray]:
    """Encode rows of `V` (m, n) as strings of 2 characters per sample, 12 bits each.

    Each row is scaled to its own range ``[lo, hi]`` and rounded to 4095 levels
    (an error of at most ``(hi - lo) / 8190``, far below a pixel). A plain JSON
    string per design keeps the page small and free of plotly's typed-array
    encoding (numpy arrays travel as base64 typed arrays in plotly >= 6).

    Parameters
    ----------
    V : array_like, shape (m, n)
        Signals, one per row, finite.

    Returns
    -------
    codes : list of str
        One string of length 2 n per row.
    limits : ndarray, shape (m, 2)
        ``[lo, hi]`` of each row.
    """
    V = np.asarray(V, dtype=float)
    lo = V.min(axis=1) if V.size else np.empty(0)
    hi = V.max(axis=1) if V.size else np.empty(0)
    span = np.where(hi > lo, hi - lo, 1.0)
    q = np.rint((V - lo[:, None]) / span[:, None] * _LEVELS).astype(np.int64)
    alpha = np.frombuffer(_ALPHABET, dtype=np.uint8)
    chars = np.stack([alpha[q >> 6], alpha[q & 63]], axis=-1).reshape(V.shape[0], -1)
    codes = [row.tobytes().decode("ascii") for row in chars]
    return codes, np.column_stack([lo, hi])


def decode_signals(codes: list[str], limits: np.ndarray) -> np.ndarray:
    """Inverse of :func:`encode_signals` (what the page's script does), shape (m, n).

    Parameters
    ----------
    codes : list of str
        One string of length 2 n per row.
    limits : array_like, shape (m, 2)
        ``[lo, hi]`` of each row.

    Returns
    -------
    ndarray, shape (m, n)
        The quantised signals; (0, 0) for no codes.
    """
    lut = np.zeros(256, dtype=np.int64)
    lut[np.frombuffer(_ALPHABET, dtype=np.uint8)] = np.arange(64)
    if not codes:
        return np.empty((0, 0))
    raw = lut[np.frombuffer("".join(codes).encode("ascii"), dtype=np.uint8)]
    q = (raw[0::2] * 64 + raw[1::2]).reshape(len(codes), -1)
    limits = np.asarray(limits, dtype=float)
    span = np.where(limits[:, 1] > limits[:, 0], limits[:, 1] - limits[:, 0], 1.0)
    return limits[:, :1] + q / _LEVELS * span[:, None]


def response_store(samples: dict[str, np.ndarray]) -> dict[str, Any]:
    """The JSON-ready per-design response store of the HTML view (see :func:`sample_responses`).

    Parameters
    ----------
    samples : dict of str to ndarray
        The output of :func:`sample_responses`: ``t``, ``y``, ``u`` and ``peak``.

    Returns
    -------
    dict
        ``t`` and ``peak`` as lists (6 significant digits); ``y`` and ``u`` as the codes
        of :func:`encode_signals`, with their limits ``ylim`` and ``ulim``.
    """
    y, ylim = encode_signals(samples["y"])
    u, ulim = encode_signals(samples["u"])
    return {"t": _round(samples["t"]), "y": y, "ylim": _round(ylim), "u": u,
            "ulim": _round(ulim), "peak": _round(samples["peak"])}


def _round(a: np.ndarray, digits: int = 6) -> list:
    """Nested lists of `a` rounded to `digits` significant digits (compact JSON)."""
    a = np.asarray(a, dtype=float)
    return np.vectorize(lambda v: float(f"{v:.{digits}g}"), otypes=[float])(a).tolist() \
        if a.size else a.tolist()


def samples_for_budget(m: int, budget_bytes: int, n_max: int = 300, n_min: int = 16) -> int:
    """Display samples per signal so that m designs' y and u fit in `budget_bytes`.

    Each sample of each signal costs 2 characters (:func:`encode_signals`).

    Parameters
    ----------
    m : int
        Number of designs.
    budget_bytes : int
        Bytes allowed for the codes of all designs.
    n_max, n_min : int
        Largest and smallest number of samples returned.

    Returns
    -------
    int
        ``budget_bytes // (4 m)`` clipped to ``[n_min, n_max]``; `n_max` when m <= 0.
    """
    if m <= 0:
        return n_max
    return int(np.clip(budget_bytes // (4 * m), n_min, n_max))


__all__ = ["decode_signals", "display_grid", "encode_signals", "response_store",
           "sample_responses", "samples_for_budget"]
