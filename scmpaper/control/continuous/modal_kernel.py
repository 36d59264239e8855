"""Compiled twin of :mod:`.modal`: the poles and modal gains of one low-order loop.

For a loop ``w' = A w + B r``, ``y = C w + D r`` of order ``s <= S_MAX`` (the numpy path
calls LAPACK's eigensolver for a whole batch instead):

1. the characteristic polynomial and the matrices of ``adj(x I - A)`` by Faddeev-LeVerrier
   and its roots (:mod:`scmpaper.control.polyroots`);
2. the stability rule of :func:`.modal.stable_poles`;
3. the modal gains as residues, ``g_j = C adj(lambda_j I - A) B / p'(lambda_j)``, and the
   eigenvector condition number that the numpy path computes from V,
   ``||V||_F ||V^-1||_F = sqrt(s sum_j kappa_j^2)`` with the eigenvalue condition numbers
   ``kappa_j = ||adj(lambda_j I - A)||_F / |p'(lambda_j)|`` (for a simple eigenvalue the
   adjugate is ``p'(lambda) x y^T / (y^T x)``);
4. the *folded modes* of an output: ``out(t) = out_ss + Re sum_j coef_j exp(lambda_j t)``
   with one mode per conjugate pair (twice its coefficient ``g_j / lambda_j``), as columns
   of a table whose rows are named below (numba freezes module-level integers like
   literals, so ``md[LAM_RE, j]`` costs what ``md[0, j]`` does).

A loop the kernel does not trust -- roots that do not separate, an eigenvector condition
number above the caller's bound -- is reported as :data:`UNTRUSTED`; the caller sends it
to the numpy path (LAPACK).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..._backend import JIT
from ..dense_kernel import solve
from ..polyroots import S_MAX, leverrier, roots

# -- verdicts of :func:`poles`
#: The poles are trusted and the loop is stable.
STABLE = 0
#: Not for this kernel: the numpy path (LAPACK) decides.
UNTRUSTED = 1
#: Unstable by the rule of :func:`.modal.stable_poles`.
UNSTABLE = 2

# -- rows of a folded-mode table md (MD_ROWS, S_MAX): one column per folded mode
LAM_RE, LAM_IM = 0, 1  # lambda
COEF_RE, COEF_IM = 2, 3  # coef (a conjugate pair's twice its coefficient)
LAM2_RE, LAM2_IM = 4, 5  # lambda^2
LAM3_RE, LAM3_IM = 6, 7  # lambda^3
INV_RE, INV_IM = 8, 9  # 1 / lambda
LAM_ABS = 10  # |lambda|
COEF_ABS = 11  # |coef|
LAM4_RE, LAM4_IM = 12, 13  # lambda^4
LAM5_RE, LAM5_IM = 14, 15  # lambda^5
MD_ROWS = 16

# -- rows of the scratch table ws (WS_ROWS, S_MAX + 2) of one design
WS_POLY = 0  # characteristic polynomial, s + 1 coefficients
WS_RE, WS_IM = 1, 2  # the roots
WS_CNB = 3  # C N_k B, k < s
WS_GR, WS_GI = 4, 5  # modal gains of y
WS_KAPPA = 6  # ||N_k||_F
WS_DPR, WS_DPI = 7, 8  # p'(lambda_j)
WS_CNBU = 9  # Cu N_k B
WS_GUR, WS_GUI = 10, 11  # modal gains of u
WS_ABERTH = 12  # three rows of Aberth scratch
WS_ROWS = 15


@njit(**JIT)
def poles(A, stab_tol, ws, N):
    """Roots of ``det(x I - A)`` into ``ws[WS_RE]``, ``ws[WS_IM]``; the verdict.

    Also leaves the characteristic polynomial in ``ws[WS_POLY]`` and the adjugate's
    matrices in N. Returns (verdict, ``max |lambda|``).
    """
    s = A.shape[0]
    c = ws[WS_POLY]
    leverrier(A, c, N, s)
    re = ws[WS_RE]
    im = ws[WS_IM]
    if not roots(c, s, re, im, ws[WS_ABERTH:WS_ABERTH + 3]):
        return UNTRUSTED, 0.0
    big = 1.0  # the rule of modal.stable_poles
    worst = -np.inf
    for j in range(s):
        if not (math.isfinite(re[j]) and math.isfinite(im[j])):
            return UNTRUSTED, 0.0
        big = max(big, math.sqrt(re[j] * re[j] + im[j] * im[j]))
        worst = max(worst, re[j])
    if not worst < -stab_tol * big:
        return UNSTABLE, big
    return STABLE, big


@njit(**JIT)
def _project(N, s, B, C, out):
    """``out[k] = C N[k] B`` for k < s."""
    for k in range(s):
        acc = 0.0
        for i in range(s):
            row = 0.0
            for m in range(s):
                row += N[k, i, m] * B[m]
            acc += C[i] * row
        out[k] = acc


@njit(**JIT)
def _residue(cnb, s, lr, li, dpr, dpi, den):
    """``(sum_k lambda^(s-1-k) cnb[k]) / p'(lambda)``, as (re, im)."""
    nr, ni = 0.0, 0.0
    for k in range(s):
        nr, ni = nr * lr - ni * li + cnb[k], nr * li + ni * lr
    return (nr * dpr + ni * dpi) / den, (ni * dpr - nr * dpi) / den


@njit(**JIT)
def gains(N, B, C, Cu, with_u, ws):
    """Modal gains of y (and of u when ``with_u``) into ws; returns a bound on the condition.

    The bound on ``||V||_F ||V^-1||_F`` takes ``||adj(lambda I - A)||_F <= sum_k
    |lambda|^(s-1-k) ||N_k||_F`` (:func:`condition` computes the number itself, for the
    loops the bound does not clear). NaN when a root is multiple (``p'(lambda) = 0``).
    Conjugate roots take the conjugate gains of their partner.
    """
    s = B.shape[0]
    re, im = ws[WS_RE], ws[WS_IM]
    _project(N, s, B, C, ws[WS_CNB])
    if with_u:
        _project(N, s, B, Cu, ws[WS_CNBU])
    norms = ws[WS_KAPPA]
    for k in range(s):
        acc = 0.0
        for i in range(s):
            for m in range(s):
                acc += N[k, i, m] * N[k, i, m]
        norms[k] = math.sqrt(acc)
    kap2 = kappa2 = 0.0
    for j in range(s):
        if im[j] < 0.0:  # the conjugate of the previous root
            ws[WS_GR, j], ws[WS_GI, j] = ws[WS_GR, j - 1], -ws[WS_GI, j - 1]
            ws[WS_GUR, j], ws[WS_GUI, j] = ws[WS_GUR, j - 1], -ws[WS_GUI, j - 1]
            ws[WS_DPR, j], ws[WS_DPI, j] = ws[WS_DPR, j - 1], -ws[WS_DPI, j - 1]
            kap2 += kappa2
            continue
        dpr, dpi = 1.0, 0.0
        for i in range(s):
            if i != j:
                er, ei = re[j] - re[i], im[j] - im[i]
                dpr, dpi = dpr * er - dpi * ei, dpr * ei + dpi * er
        den = dpr * dpr + dpi * dpi
        if not den > 0.0:
            return np.nan
        ws[WS_DPR, j], ws[WS_DPI, j] = dpr, dpi
        mod = math.sqrt(re[j] * re[j] + im[j] * im[j])
        bound = 0.0
        for k in range(s):  # Horner in |lambda| over the norms of N[0], ..., N[s-1]
            bound = bound * mod + norms[k]
        kappa2 = bound * bound / den
        kap2 += kappa2
        ws[WS_GR, j], ws[WS_GI, j] = _residue(ws[WS_CNB], s, re[j], im[j], dpr, dpi, den)
        if with_u:
            ws[WS_GUR, j], ws[WS_GUI, j] = _residue(ws[WS_CNBU], s, re[j], im[j], dpr, dpi,
                                                    den)
    return math.sqrt(s * kap2)


@njit(**JIT)
def condition(N, s, ws):
    """``||V||_F ||V^-1||_F = sqrt(s sum_j kappa_j^2)``, ``kappa_j = ||adj(lambda_j I - A)||_F
    / |p'(lambda_j)|``, after :func:`gains` (which leaves ``p'(lambda_j)`` in ws)."""
    re, im = ws[WS_RE], ws[WS_IM]
    kap2 = 0.0
    for j in range(s):
        frob = 0.0
        for i in range(s):
            for m in range(s):
                ar, ai = 0.0, 0.0
                for k in range(s):  # Horner in lambda over N[0], ..., N[s-1]
                    ar, ai = ar * re[j] - ai * im[j] + N[k, i, m], ar * im[j] + ai * re[j]
                frob += ar * ar + ai * ai
        kap2 += frob / (ws[WS_DPR, j] ** 2 + ws[WS_DPI, j] ** 2)
    return math.sqrt(s * kap2)


@njit(**JIT)
def fold(re, im, gr, gi, s, D, md):
    """Folded modes of ``out = D + sum_j g_j (exp(lambda_j t) - 1) / lambda_j`` into md.

    Returns ``(q, out_ss, lam_max)``: the number of folded modes, the final value
    ``D - sum_j g_j / lambda_j`` and the largest ``|lambda|``. Roots come as real ones and
    conjugate pairs with the ``+`` member first (as :func:`.polyroots.roots` and LAPACK
    give them).
    """
    yss = D
    q = 0
    lam_max = 0.0
    for j in range(s):
        den = re[j] * re[j] + im[j] * im[j]
        pr = (gr[j] * re[j] + gi[j] * im[j]) / den  # g / lambda
        pi_ = (gi[j] * re[j] - gr[j] * im[j]) / den
        yss -= pr
        if im[j] < 0.0:
            continue
        w = 2.0 if im[j] > 0.0 else 1.0
        lr, li = re[j], im[j]
        md[LAM_RE, q], md[LAM_IM, q] = lr, li
        md[COEF_RE, q], md[COEF_IM, q] = w * pr, w * pi_
        md[LAM2_RE, q] = lr * lr - li * li
        md[LAM2_IM, q] = 2.0 * lr * li
        md[LAM3_RE, q] = md[LAM2_RE, q] * lr - md[LAM2_IM, q] * li
        md[LAM3_IM, q] = md[LAM2_RE, q] * li + md[LAM2_IM, q] * lr
        md[INV_RE, q] = lr / den
        md[INV_IM, q] = -li / den
        md[LAM4_RE, q] = md[LAM3_RE, q] * lr - md[LAM3_IM, q] * li
        md[LAM4_IM, q] = md[LAM3_RE, q] * li + md[LAM3_IM, q] * lr
        md[LAM5_RE, q] = md[LAM4_RE, q] * lr - md[LAM4_IM, q] * li
        md[LAM5_IM, q] = md[LAM4_RE, q] * li + md[LAM4_IM, q] * lr
        md[LAM_ABS, q] = math.sqrt(den)
        md[COEF_ABS, q] = math.sqrt(md[COEF_RE, q] ** 2 + md[COEF_IM, q] ** 2)
        lam_max = max(lam_max, md[LAM_ABS, q])
        q += 1
    return q, yss, lam_max


@njit(**JIT)
def loop_modes(A, B, C, D, Cu, Du, with_u, cond_max, stab_tol, ws, N, md, mdu):
    """Poles, trust and folded modes of y (md) and of u (mdu, when ``with_u``) of one loop.

    Returns ``(verdict, q, yss, uss, lam_max)``; q and the final values are set only for
    :data:`STABLE`.
    """
    verdict, big = poles(A, stab_tol, ws, N)
    if verdict != STABLE:
        return verdict, 0, 0.0, 0.0, big
    s = A.shape[0]
    cond = gains(N, B, C, Cu, with_u, ws)
    if not cond < cond_max:  # the bound did not clear it: the condition number itself
        if not (cond == cond and condition(N, s, ws) < cond_max):
            return UNTRUSTED, 0, 0.0, 0.0, big
    q, yss, lam_max = fold(ws[WS_RE], ws[WS_IM], ws[WS_GR], ws[WS_GI], s, D, md)
    uss = 0.0
    if with_u:
        _, uss, _ = fold(ws[WS_RE], ws[WS_IM], ws[WS_GUR], ws[WS_GUI], s, Du, mdu)
    return STABLE, q, yss, uss, lam_max


@njit(**JIT)
def final_values(A, B, C, D, Cu, Du, with_u, yss, uss, ws, N):
    """``D - C A^{-1} B`` and ``Du - Cu A^{-1} B`` of a stable loop, after :func:`loop_modes`.

    The final values of the sampled family, from a solve as the numpy path takes them
    (``response._final_values``). Not the modal ``D - sum_j g_j / lambda_j`` of
    :func:`fold`: its residues carry a rounding of the size of the modes, and so do the
    characteristic polynomial's ``p(0)`` and the adjugate's ``N[s-1]`` (cancellation in
    Faddeev-LeVerrier); that error sits on every sample of the tail, which ITAE weighs
    by t (2e-9 relative on pidf_t designs of the oscillator whose y_ss came out 1.7e-14
    below 1). ``N[0]`` and the Aberth rows of ws are overwritten (scratch once
    :func:`loop_modes` is done); yss and uss (the modal values) are returned for a
    singular or non-finite solve.
    """
    s = A.shape[0]
    W = N[0]
    x = ws[WS_ABERTH, :s].reshape((s, 1))
    for i in range(s):
        for j in range(s):
            W[i, j] = A[i, j]
        x[i, 0] = B[i]
    if not solve(W, x, s, 1):
        return yss, uss
    y, u = D, Du
    for i in range(s):
        y -= C[i] * x[i, 0]
        u -= Cu[i] * x[i, 0]
    if not (math.isfinite(y) and math.isfinite(u)):
        return yss, uss
    return y, (u if with_u else uss)


def workspace(s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Scratch of :func:`loop_modes` for loops of s states: ``(ws, N, md, mdu)``.

    Parameters
    ----------
    s : int
        State dimension (the adjugate's matrices N only for ``s <= S_MAX``; the mode
        tables md and mdu for the folded modes of LAPACK's eigenvalues too).

    Returns
    -------
    tuple of ndarray
    """
    k = s if s <= S_MAX else 1
    return (np.zeros((WS_ROWS, max(s, S_MAX) + 2)), np.zeros((k, k, k)),
            np.zeros((MD_ROWS, s)), np.zeros((MD_ROWS, s)))


__all__ = ["MD_ROWS", "STABLE", "S_MAX", "UNSTABLE", "UNTRUSTED", "condition",
           "final_values", "fold", "gains", "loop_modes", "poles", "workspace"]
