"""Shared test oracles: definitions straight from the paper, independent of scmpaper.

Tests import them as ``from conftest import brute_nondominated``; the ``bench/`` scripts
use them as the O(n^2) baseline of their timings.
"""

import numpy as np


def dominates_rows(A, B):
    """Row-wise Definition 1 (b): ``A[i] <= B[i]`` everywhere and ``<`` somewhere."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    return np.all(A <= B, axis=-1) & np.any(A < B, axis=-1)


def brute_nondominated(F, block=256):
    """Non-dominated mask by comparing every pair (Definitions 1 (b) and 2), in blocks.

    Rows holding NaN or inf are never non-dominated and dominate no other row.
    """
    F = np.asarray(F, dtype=float)
    finite = np.all(np.isfinite(F), axis=1)
    G = F[finite]
    keep = np.zeros(G.shape[0], dtype=bool)
    for lo in range(0, G.shape[0], block):
        B = G[lo:lo + block]
        le = np.ones((B.shape[0], G.shape[0]), dtype=bool)
        lt = np.zeros_like(le)
        for j in range(G.shape[1]):  # one objective at a time: 2-D comparisons are fast
            le &= G[None, :, j] <= B[:, None, j]
            lt |= G[None, :, j] < B[:, None, j]
        keep[lo:lo + block] = ~np.any(le & lt, axis=1)
    out = np.zeros(F.shape[0], dtype=bool)
    out[finite] = keep
    return out


def brute_weakly_nondominated(F):
    """Rows that no other row beats strictly in every objective (O(n^2), in blocks)."""
    F = np.asarray(F, dtype=float)
    finite = np.all(np.isfinite(F), axis=1)
    G = F[finite]
    keep = np.zeros(G.shape[0], dtype=bool)
    for lo in range(0, G.shape[0], 256):
        B = G[lo:lo + 256]
        lt = np.ones((B.shape[0], G.shape[0]), dtype=bool)
        for j in range(G.shape[1]):
            lt &= G[None, :, j] < B[:, None, j]
        keep[lo:lo + 256] = ~np.any(lt, axis=1)
    out = np.zeros(F.shape[0], dtype=bool)
    out[finite] = keep
    return out
