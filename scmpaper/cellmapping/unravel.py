"""Hsu's unravelling algorithm for simple cell maps (Hsu 1987, ref. [26] of the paper).

A simple cell map on ``n`` cells is an int array ``image`` with ``image[i]`` the image cell of
cell ``i`` (Sect. 3.1, eq. (11)); as in Hsu's book, the sink is an ordinary cell of the array
that maps to itself, so it forms a group of its own. Every cell of a finite map ends up, after
finitely many steps, on a periodic cycle. The algorithm gives, for every cell,

* the **group number** ``g >= 1``: the periodic group (invariant set) the cell belongs to or is
  attracted by. Groups are numbered 1, 2, ... in the order the sequential algorithm discovers
  them: the sink first when it is given, then by the smallest cell index in each group's domain
  of attraction;
* the **period** ``p`` of that group (the number of cells on its cycle);
* the **step number** ``s``: how many steps the cell needs to reach the cycle; ``s = 0`` exactly
  for periodic cells, which are the Pareto set candidates of the method.

:func:`unravel_reference` is the sequential algorithm of the book, with its group-number array
holding the status ``0`` (virgin) and ``-1`` (under processing). :func:`unravel` computes the
same numbers with array operations (pointer doubling for the cycles, connected components of
the functional graph for the groups, a level-synchronous backward search for the step numbers),
for maps of 10^6 - 10^7 cells.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

VIRGIN = 0
"""Status of a cell not yet visited (Hsu's group-number array before processing)."""
UNDER_PROCESSING = -1
"""Status of a cell on the path being followed."""


class Unravelled(NamedTuple):
    """Group number (n,), period (n,) and step number (n,) of every cell; ``n_groups``."""

    group: np.ndarray
    period: np.ndarray
    step: np.ndarray
    n_groups: int

    @property
    def periodic(self) -> np.ndarray:
        """Bool mask (n,) of the periodic cells (step number 0)."""
        return self.step == 0


def _as_map(image: np.ndarray, sink: int | None) -> tuple[np.ndarray, int | None]:
    image = np.asarray(image)
    if image.ndim != 1:
        raise ValueError(f"image must be a 1-D int array; got shape {image.shape}")
    if image.size and not np.issubdtype(image.dtype, np.integer):
        raise ValueError(f"image must hold integers; got dtype {image.dtype}")
    image = image.astype(np.int64, copy=False)
    n = image.size
    if n and (image.min() < 0 or image.max() >= n):
        raise ValueError(f"image must hold cell indices in [0, {n}); got values in "
                         f"[{image.min()}, {image.max()}]")
    if sink is not None:
        sink = int(sink)
        if not 0 <= sink < n:
            raise ValueError(f"sink must be a cell index in [0, {n}); got {sink}")
        if image[sink] != sink:
            raise ValueError(f"sink must map to itself; image[{sink}] = {image[sink]}")
    return image, sink


def unravel_reference(image: np.ndarray, sink: int | None = None) -> Unravelled:
    """Hsu's sequential unravelling algorithm (a deliberately plain Python loop).

    Parameters
    ----------
    image : array_like of int, shape (n,)
        ``image[i]`` is the image cell of cell ``i``, in ``[0, n)``.
    sink : int, optional
        Index of the sink cell (which must map to itself); it is processed first, so its
        group number is 1.

    Returns
    -------
    Unravelled
        Group numbers (1-based), periods and step numbers.
    """
    image, sink = _as_map(image, sink)
    n = image.size
    group = np.full(n, VIRGIN, dtype=np.int64)
    period = np.zeros(n, dtype=np.int64)
    step = np.zeros(n, dtype=np.int64)
    n_groups = 0
    order = range(n) if sink is None else [sink, *(i for i in range(n) if i != sink)]
    for start in order:
        if group[start] != VIRGIN:
            continue
        path = []
        z = start
        while group[z] == VIRGIN:  # follow the trajectory, marking it "under processing"
            group[z] = UNDER_PROCESSING
            path.append(z)
            z = int(image[z])
        if group[z] == UNDER_PROCESSING:  # closed on itself: a new periodic group
            n_groups += 1
            first = path.index(z)
            p = len(path) - first
            for i, c in enumerate(path):
                group[c], period[c] = n_groups, p
                step[c] = max(first - i, 0)
        else:  # ran into a processed cell: join its group
            g, p, s = group[z], period[z], step[z]
            for i, c in enumerate(path):
                group[c], period[c], step[c] = g, p, s + len(path) - i
    return Unravelled(group, period, step, n_groups)


def cycle_mask(image: np.ndarray) -> np.ndarray:
    """Bool mask (n,) of the periodic cells of a functional graph, by pointer doubling.

    ``f^(2^k)`` maps every cell onto a cycle once ``2^k`` exceeds the longest transient; the
    image set of ``f^(2^k)`` shrinks with ``k`` and stops shrinking exactly when it is the set
    of cycle cells (``f^(2^k)`` is then a bijection of it), which ends the doubling early.

    Parameters
    ----------
    image : ndarray of int, shape (n,)
        ``image[i]`` is the image cell of cell ``i``, in ``[0, n)``; not checked (see
        :func:`unravel`).

    Returns
    -------
    ndarray of bool, shape (n,)
        True for the cells on a cycle (period >= 1), the periodic cells.
    """
    n = image.size
    # int32 halves the memory traffic of the gathers, which dominate the cost.
    jump = image.astype(np.int32 if n < 2**31 else np.int64)
    mask = np.zeros(n, dtype=bool)
    mask[jump] = True
    count = int(np.count_nonzero(mask))
    while True:
        jump = jump[jump]
        mask[:] = False
        mask[jump] = True
        new = int(np.count_nonzero(mask))
        if new == count:
            return mask
        count = new


def _cycle_labels(image: np.ndarray, cycle: np.ndarray) -> tuple[np.ndarray, int]:
    """Label (0-based) of the cycle of each cycle cell, shape (m,); and the number of cycles."""
    m = cycle.size
    if np.array_equal(image[cycle], cycle):  # only fixed points: the usual case here
        return np.arange(m, dtype=np.int64), m
    pos = np.full(image.size, -1, dtype=np.int64)
    pos[cycle] = np.arange(m)
    graph = sp.csr_matrix((np.ones(m, dtype=np.int8), (np.arange(m), pos[image[cycle]])),
                          shape=(m, m))
    n_cycles, labels = connected_components(graph, directed=True, connection="weak")
    return labels.astype(np.int64), int(n_cycles)


def _backward_search(image: np.ndarray, periodic: np.ndarray,
                     label: np.ndarray) -> np.ndarray:
    """Step numbers by a breadth-first search backwards from the cycles.

    Each level's cells inherit the cycle label of their image, filling ``label`` in place.
    """
    n = image.size
    src = np.flatnonzero(~periodic)
    # Predecessors grouped by image cell: a counting sort done by scipy's COO -> CSR.
    rev = sp.coo_matrix((np.ones(src.size, dtype=np.int8), (image[src], src)),
                        shape=(n, n)).tocsr()
    indptr, preds = rev.indptr.astype(np.int64), rev.indices
    step = np.zeros(n, dtype=np.int64)
    frontier = np.flatnonzero(periodic)
    level = 0
    while frontier.size:
        starts = indptr[frontier]
        counts = indptr[frontier + 1] - starts
        total = int(counts.sum())
        if total == 0:
            break
        # Concatenate the ranges [starts, starts + counts) without a Python loop.
        offsets = np.repeat(starts - np.cumsum(counts) + counts, counts)
        frontier = preds[offsets + np.arange(total)]
        level += 1
        step[frontier] = level
        label[frontier] = label[image[frontier]]
    return step


def unravel(image: np.ndarray, sink: int | None = None) -> Unravelled:
    """Vectorised unravelling; returns exactly what :func:`unravel_reference` returns.

    Parameters
    ----------
    image : array_like of int, shape (n,)
        ``image[i]`` is the image cell of cell ``i``, in ``[0, n)``.
    sink : int, optional
        Index of the sink cell (which must map to itself); its group is number 1.

    Returns
    -------
    Unravelled
        Group numbers (1-based), periods and step numbers.

    Notes
    -----
    Each weakly connected component of a functional graph holds exactly one cycle: the group
    is the cycle with its domain of attraction, and the period is the number of cycle cells in
    it. Cycles are found by pointer doubling (:func:`cycle_mask`); the cells of one cycle are
    labelled through connected components of the cycle cells alone; step numbers and labels
    spread to the transient cells by a backward breadth-first search. The reference
    algorithm numbers groups in the order it meets them, i.e. by the smallest cell index in
    each group (after the sink, if given).
    """
    image, sink = _as_map(image, sink)
    n = image.size
    if n == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Unravelled(empty, empty.copy(), empty.copy(), 0)
    periodic = cycle_mask(image)
    cycle = np.flatnonzero(periodic)
    cycle_label, n_groups = _cycle_labels(image, cycle)
    label = np.full(n, -1, dtype=np.int64)
    label[cycle] = cycle_label
    step = _backward_search(image, periodic, label)
    # Number the groups as the sequential algorithm meets them: by smallest member index.
    first = np.full(n_groups, n, dtype=np.int64)
    np.minimum.at(first, label, np.arange(n))
    if sink is not None:
        first[label[sink]] = -1  # processed first
    rank = np.empty(n_groups, dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(n_groups)
    group = rank[label] + 1
    period = np.bincount(cycle_label, minlength=n_groups)[label]
    return Unravelled(group, period, step, int(n_groups))
