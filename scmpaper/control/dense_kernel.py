"""Small dense linear algebra of the compiled kernels (one design at a time, s <= 6).

Written out for numba: no LAPACK call per design, no allocation.
"""

from __future__ import annotations

from numba import njit

from .._backend import JIT


@njit(**JIT)
def solve(W, Y, s, m):
    """Overwrite Y (s, m) with W^{-1} Y by Gaussian elimination with partial pivoting.

    W (s, s) is overwritten too (the rows are swapped in place). Returns False for a
    singular W. As LAPACK's ``gesv`` (numpy's ``solve``) for the small systems of the
    compiled kernels.
    """
    for c in range(s):
        p = c
        big = abs(W[c, c])
        for r in range(c + 1, s):
            if abs(W[r, c]) > big:
                big = abs(W[r, c])
                p = r
        if big == 0.0:
            return False
        if p != c:
            for j in range(s):
                W[c, j], W[p, j] = W[p, j], W[c, j]
            for j in range(m):
                Y[c, j], Y[p, j] = Y[p, j], Y[c, j]
        for r in range(c + 1, s):
            f = W[r, c] / W[c, c]
            if f != 0.0:
                for j in range(c + 1, s):
                    W[r, j] -= f * W[c, j]
                for j in range(m):
                    Y[r, j] -= f * Y[c, j]
    for c in range(s - 1, -1, -1):
        for j in range(m):
            acc = Y[c, j]
            for k in range(c + 1, s):
                acc -= W[c, k] * Y[k, j]
            Y[c, j] = acc / W[c, c]
    return True


__all__ = ["solve"]
