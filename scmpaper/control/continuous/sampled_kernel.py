"""Compiled twin of :mod:`.sampled`: ISE, ITAE, t_r, t_s and u_max of one low-order loop.

The numpy path evaluates the closed-form response on the ``n_samples`` uniform points of
``[0, t_final]`` for a whole batch and reads the objectives off the samples
(:func:`scmpaper.control.sampled.sampled_objectives`). Here, one design at a time, from the
folded modes of :mod:`.modal_kernel`:

1. a table of ``rho_j^k`` (``rho_j = exp(lambda_j h)``, k < :data:`BLOCK`) per mode, built by
   doubling (at most seven roundings an entry), and ``rho_j^BLOCK``;
2. the samples ``y_k = y_ss + Re sum_j coef_j rho_j^k`` into a buffer of blocks: one start
   value per block and mode, then two multiply-adds per sample and mode in a loop the
   compiler vectorises (:func:`_samples`);
3. ISE and ITAE as the dot products ``sum w_k e_k^2`` and ``sum v_k |e_k|`` with the
   weights of :func:`scmpaper.control.sampled.quadrature_weights` (Simpson and trapezoid,
   zero beyond the last sample); t_r and t_s by the crossing rules of
   :mod:`scmpaper.control.sampled` (linear interpolation between the samples on each side);
4. u_max as the largest ``|u_k|``, the samples of u made block by block until the
   envelope ``|u_ss| + sum_j |coef_j| exp(Re lambda_j t)`` (it only decreases) cannot beat
   the largest so far.

The envelope of ``y - y_ss`` also settles the settling test on the last tenth of the
horizon and bounds the search for t_s without reading every sample: a block whose envelope
is inside the band with a margin far above rounding holds no sample outside it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..._backend import JIT
from ..sampled import RISE_LEVELS, SETTLING_BAND
from .modal_kernel import (
    COEF_ABS,
    COEF_IM,
    COEF_RE,
    LAM_IM,
    LAM_RE,
    STABLE,
    UNSTABLE,
    final_values,
    fold,
    loop_modes,
)
from .tolerances import COND_COMPILED, SETTLE_FRACTION, STAB_TOL

#: Samples per block of the sample buffers.
BLOCK = 128
# -- the objectives of the family, in the order of scmpaper.control.sampled.SAMPLED
ISE, ITAE, T_R, T_S, U_MAX = 0, 1, 2, 3, 4
N_SAMPLED = 5
# -- rows of a mode's table of powers tab[j] (TAB_ROWS, BLOCK + 1); column BLOCK: rho^BLOCK
TAB_RE, TAB_IM = 0, 1
TAB_ROWS = 2
# -- status of a design (as in .exact_kernel)
DONE, HAND_OVER = 0, 1

# Sums in any order (vectorised): the result moves by rounding only. Not "nnan"/"ninf":
# an overflowing sample must still give inf.
_FAST = {"reassoc", "contract", "nsz"}
_LO, _HI = RISE_LEVELS
# A mode this many times larger than the output gets its start value in every block from
# its own exponential instead of the running product.
_LARGE_MODE = 8.0
# An envelope bound is trusted when it clears the threshold by this relative margin
# (the samples carry a few roundings of the size of their terms).
_MARGIN = 1e-9


@njit(inline="always", **JIT)
def _exp(lr, li, t):
    """``exp(lambda t)`` as (re, im)."""
    ea = math.exp(lr * t)
    return (ea, 0.0) if li == 0.0 else (ea * math.cos(li * t), ea * math.sin(li * t))


@njit(**JIT)
def _powers(lr, li, h, accurate, tab):
    """``tab[:, k] = rho^k`` (k < BLOCK) by doubling and ``tab[:, BLOCK] = rho^BLOCK``.

    Each doubling multiplies by ``rho^size``: squared from the previous one, or, when
    ``accurate``, its own exponential (the error of a power made by squaring grows with
    the exponent; made directly it stays at a rounding).
    """
    pr, pi_ = _exp(lr, li, h)
    tr, ti = tab[TAB_RE], tab[TAB_IM]
    tr[0], ti[0] = 1.0, 0.0
    size = 1
    while size < BLOCK:  # tab[size:2 size] = tab[:size] rho^size
        for k in range(size):
            tr[size + k] = tr[k] * pr - ti[k] * pi_
            ti[size + k] = tr[k] * pi_ + ti[k] * pr
        size *= 2
        pr, pi_ = _exp(lr, li, h * size) if accurate else (pr * pr - pi_ * pi_, 2.0 * pr * pi_)
    tr[BLOCK], ti[BLOCK] = pr, pi_


@njit(fastmath=_FAST, **JIT)
def _add_mode(row, cr, ci, tab):
    """``row[k] += Re(c rho^k)``, k < BLOCK: one mode's share of one block of samples."""
    tr, ti = tab[TAB_RE], tab[TAB_IM]
    for k in range(BLOCK):
        row[k] += cr * tr[k] - ci * ti[k]


@njit(inline="always", **JIT)
def _advance(cr, ci, tab):
    """``c rho^BLOCK``: a mode's start value for the next block."""
    Rr, Ri = tab[TAB_RE, BLOCK], tab[TAB_IM, BLOCK]
    return cr * Rr - ci * Ri, cr * Ri + ci * Rr


@njit(inline="always", **JIT)
def _large(md, j, yss):
    """A mode much larger than the output: the cancelling pair of a nearly double pole."""
    return md[COEF_ABS, j] > _LARGE_MODE * (1.0 + abs(yss))


@njit(**JIT)
def _samples(q, md, yss, h, nb, tab, Y):
    """``Y`` (nb blocks) = the samples ``y(k h)`` of the folded modes md (tables in tab).

    A mode's start value in each block is the previous one times ``rho^BLOCK``; a large
    mode's (:func:`_large`, whose roundings the output would not absorb) its own
    exponential, so that its samples carry a dozen roundings at most, as its table.
    """
    for i in range(nb):
        for k in range(BLOCK):
            Y[i, k] = yss
    for j in range(q):
        cr, ci = md[COEF_RE, j], md[COEF_IM, j]
        direct = _large(md, j, yss)
        for i in range(nb):
            if direct and i > 0:
                cr, ci = _start(md, j, i * BLOCK * h)
            _add_mode(Y[i], cr, ci, tab[j])
            if not direct:
                cr, ci = _advance(cr, ci, tab[j])


@njit(inline="always", **JIT)
def _start(md, j, t):
    """``coef_j exp(lambda_j t)`` as (re, im), from its own exponential."""
    er, ei = _exp(md[LAM_RE, j], md[LAM_IM, j], t)
    return md[COEF_RE, j] * er - md[COEF_IM, j] * ei, md[COEF_RE, j] * ei + md[COEF_IM, j] * er


@njit(fastmath=_FAST, **JIT)
def error_sums(Y, nb, w, v):
    """``(sum w_k (1 - y_k)^2, sum v_k |1 - y_k|)`` over the blocks i < nb."""
    s2 = 0.0
    s1 = 0.0
    for i in range(nb):
        row, wr, vr = Y[i], w[i], v[i]
        for k in range(BLOCK):
            e = 1.0 - row[k]
            s2 += wr[k] * (e * e)
            s1 += vr[k] * abs(e)
    return s2, s1


@njit(inline="always", **JIT)
def _envelope(q, md, t):
    """``sum_j |coef_j| exp(Re lambda_j t)``: a bound on ``|y(tau) - y_ss|`` for tau >= t."""
    env = 0.0
    for j in range(q):
        env += md[COEF_ABS, j] * math.exp(md[LAM_RE, j] * t)
    return env


@njit(inline="always", **JIT)
def _slack(q, md, yss):
    """Rounding allowance of a sample: the size of its terms times a margin."""
    size = abs(yss)
    for j in range(q):
        size += md[COEF_ABS, j]
    return _MARGIN * size


@njit(inline="always", **JIT)
def _bigger(best, x):
    """``max(best, |x|)``; a NaN wins, as in numpy's max."""
    x = abs(x)
    return best if x <= best else x


@njit(**JIT)
def abs_max(row, n, best):
    """``max(best, max_k |row_k|)`` over k < n (eight running maxima: no serial chain)."""
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = best
    k = 0
    while k + 8 <= n:
        a0, a1 = _bigger(a0, row[k]), _bigger(a1, row[k + 1])
        a2, a3 = _bigger(a2, row[k + 2]), _bigger(a3, row[k + 3])
        a4, a5 = _bigger(a4, row[k + 4]), _bigger(a5, row[k + 5])
        a6, a7 = _bigger(a6, row[k + 6]), _bigger(a7, row[k + 7])
        k += 8
    while k < n:
        a0 = _bigger(a0, row[k])
        k += 1
    return _bigger(_bigger(_bigger(a0, a1), _bigger(a2, a3)),
                   _bigger(_bigger(a4, a5), _bigger(a6, a7)))


@njit(**JIT)
def _u_max(q, mdu, uss, u0, m, h, tab, ub, base):
    """``max_k |u_k|``, block by block while the envelope of u can beat the largest so far.

    The first sample is ``u(0) = u0`` itself (the loop starts at rest), not the modal sum.
    """
    for j in range(q):
        base[0, j], base[1, j] = mdu[COEF_RE, j], mdu[COEF_IM, j]
    best = 0.0
    nb = (m + BLOCK - 1) // BLOCK
    for i in range(nb):
        if i > 0 and abs(uss) + _envelope(q, mdu, i * BLOCK * h) <= best:
            break  # no later sample can beat it: the envelope only decreases
        for k in range(BLOCK):
            ub[k] = uss
        for j in range(q):
            _add_mode(ub, base[0, j], base[1, j], tab[j])
            base[0, j], base[1, j] = _advance(base[0, j], base[1, j], tab[j])
        if i == 0:
            ub[0] = u0
        best = abs_max(ub, min(BLOCK, m - i * BLOCK), best)
    return best


@njit(inline="always", **JIT)
def _y(Y, k):
    return Y[k // BLOCK, k % BLOCK]


@njit(inline="always", **JIT)
def _time(k, h, m, T):
    """Sample time ``k h`` as np.linspace makes it (the last one is T itself)."""
    return T if k == m - 1 else k * h


@njit(**JIT)
def _settled(q, md, yss, Y, k_from, m, h):
    """``|y_k - yss| <= SETTLE_FRACTION`` for every sample k >= k_from (the numpy test)."""
    if _envelope(q, md, k_from * h) + _slack(q, md, yss) < SETTLE_FRACTION:
        return True
    for k in range(k_from, m):
        if not abs(_y(Y, k) - yss) <= SETTLE_FRACTION:
            return False
    return True


@njit(**JIT)
def first_at_least(Y, k_from, m, yss, level, h, T):
    """``(time, k)`` of the first crossing of ``y / yss - level`` to >= 0 (interpolated).

    ``_first_crossing`` of :mod:`scmpaper.control.sampled`: (inf, m) if it never does.
    """
    for k in range(k_from, m):
        g1 = _y(Y, k) / yss - level
        if g1 >= 0.0:
            if k == 0:
                return 0.0, 0
            g0 = _y(Y, k - 1) / yss - level
            frac = -g0 / (g1 - g0) if g1 != g0 else 0.0
            frac = min(1.0, max(0.0, frac))
            t0 = _time(k - 1, h, m, T)
            return t0 + frac * (_time(k, h, m, T) - t0), k
    return np.inf, m


@njit(inline="always", **JIT)
def _band_excess(Y, k, yss):
    """``|y_k / yss - 1| - SETTLING_BAND``: >= 0 outside the settling band."""
    return abs(_y(Y, k) / yss - 1.0) - SETTLING_BAND


@njit(**JIT)
def _inside_from(q, md, yss, m, h):
    """A sample index from which on every sample is inside the band (by the envelope)."""
    limit = SETTLING_BAND * abs(yss) * (1.0 - _MARGIN) - _slack(q, md, yss)
    for i in range((m + BLOCK - 1) // BLOCK):
        if _envelope(q, md, i * BLOCK * h) < limit:
            return i * BLOCK
    return m


@njit(**JIT)
def settling_time(Y, m, yss, h, T, inside):
    """t_s by the rule of :mod:`scmpaper.control.sampled` (from the last sample back).

    Every sample from ``inside`` on is known to be inside the band (m: none known).
    """
    last = _band_excess(Y, m - 1, yss)
    if last > 0.0:
        return np.inf
    if last >= 0.0:
        return T
    for k in range(min(m - 1, inside) - 1, -1, -1):
        g1 = _band_excess(Y, k, yss)
        if g1 >= 0.0:  # the last sample outside the band; k + 1 is inside
            g0 = _band_excess(Y, k + 1, yss)
            frac = min(1.0, max(0.0, -g0 / (g1 - g0)))
            b0 = T - _time(k + 1, h, m, T)
            return T - (b0 + frac * ((T - _time(k, h, m, T)) - b0))
    return 0.0


@njit(**JIT)
def _anchor(q, md, out0, out_ss):
    """The slowest real mode's coefficient from ``out(0) = out0``: ``out0 - out_ss - sum``
    of the other modes' (real parts).

    A slow real pole nearly cancelled by a zero (the PID zero near ``-k_i / k_p``) has a
    small residue that the characteristic polynomial gives only to a rounding of the
    size of the terms it cancels (2.9e-11 relative on one pidf_t design of the
    oscillator, where LAPACK's eigenvectors give 2e-14), and its error stays on the samples
    for as long as the slow mode lives (t_s 1.2e-9 away from the numpy path's). The
    final value (a solve) and the faster modes are accurate to a rounding, so the identity
    at t = 0 gives this coefficient to a rounding too.
    """
    k = -1
    slow = np.inf
    for j in range(q):
        if md[LAM_IM, j] == 0.0 and abs(md[LAM_RE, j]) < slow:
            k, slow = j, abs(md[LAM_RE, j])
    if k < 0:
        return
    c = out0 - out_ss
    for j in range(q):
        if j != k:
            c -= md[COEF_RE, j]
    md[COEF_RE, k], md[COEF_ABS, k] = c, abs(c)


@njit(**JIT)
def sampled_objectives(q, md, yss, y0, mdu, uss, u0, need, T, m, k_tail, w, v, tab, Y, ub,
                       out):
    """``out[ISE ... U_MAX]`` (where ``need``) of one stable loop for r = 1.

    m samples on [0, T], the first ones ``y(0) = y0`` and ``u(0) = u0`` (the feedthroughs:
    the loop starts at rest); ``w``, ``v`` (nb, BLOCK): the sample weights of ISE and ITAE,
    zero beyond the last sample; ``k_tail``: the first sample of the settling test;
    ``tab`` (s, TAB_ROWS, BLOCK + 1), ``Y`` (nb, BLOCK), ``ub`` (3, max(BLOCK, s)):
    scratch. Returns False for a loop that is not settled (out is then untouched).
    """
    nb = (m + BLOCK - 1) // BLOCK
    h = T / (m - 1)
    _anchor(q, md, y0, yss)
    if need[U_MAX]:
        _anchor(q, mdu, u0, uss)
    for j in range(q):
        _powers(md[LAM_RE, j], md[LAM_IM, j], h, _large(md, j, yss), tab[j])
    _samples(q, md, yss, h, nb, tab, Y)
    Y[0, 0] = y0
    if not _settled(q, md, yss, Y, k_tail, m, h):
        return False
    if need[ISE] or need[ITAE]:
        out[ISE], out[ITAE] = error_sums(Y, nb, w, v)
    if need[T_R]:
        t_lo, k_lo = first_at_least(Y, 0, m, yss, _LO, h, T)
        t_hi, _ = first_at_least(Y, min(k_lo, m), m, yss, _HI, h, T)
        out[T_R] = t_hi - t_lo
    if need[T_S]:
        out[T_S] = settling_time(Y, m, yss, h, T, _inside_from(q, md, yss, m, h))
    if need[U_MAX]:
        out[U_MAX] = _u_max(q, mdu, uss, u0, m, h, tab, ub[0], ub[1:])
    return True


@njit(**JIT)
def sampled_kernel(A, B, C, D, Cu, Du, need, T, m, k_tail, w, v, out, status,
                   ws, N, md, mdu, tab, Y, ub):
    """:func:`sampled_objectives` over a batch of loops; out (n, N_SAMPLED), status (n,).

    Unstable loops and loops that are not settled get +inf; ``status[i]`` is
    :data:`HAND_OVER` for a loop the kernel does not trust (the numpy path).
    """
    with_u = need[U_MAX] != 0
    for i in range(A.shape[0]):
        verdict, q, yss, uss, _ = loop_modes(A[i], B[i], C[i], D[i], Cu[i], Du[i], with_u,
                                             COND_COMPILED, STAB_TOL, ws, N, md, mdu)
        status[i] = DONE
        if verdict == STABLE:
            yss, uss = final_values(A[i], B[i], C[i], D[i], Cu[i], Du[i], with_u, yss, uss,
                                    ws, N)
            if not sampled_objectives(q, md, yss, D[i], mdu, uss, Du[i], need, T, m, k_tail,
                                      w, v, tab, Y, ub, out[i]):
                verdict = UNSTABLE
        if verdict == UNSTABLE:
            for j in range(N_SAMPLED):
                out[i, j] = np.inf
        elif verdict != STABLE:
            status[i] = HAND_OVER


@njit(**JIT)
def modes_kernel(lam_re, lam_im, gy_re, gy_im, gu_re, gu_im, D, Du, need, T, m, k_tail, w, v,
                 out, md, mdu, tab, Y, ub):
    """:func:`sampled_objectives` over stable loops given by LAPACK's modes (any order).

    ``lam_*``, ``gy_*``, ``gu_*`` (n, s): real and imaginary parts of the eigenvalues and
    of the modal gains of y and u (:func:`.modal.modal_decomposition`); unsettled loops
    get +inf.
    """
    s = lam_re.shape[1]
    for i in range(lam_re.shape[0]):
        q, yss, _ = fold(lam_re[i], lam_im[i], gy_re[i], gy_im[i], s, D[i], md)
        _, uss, _ = fold(lam_re[i], lam_im[i], gu_re[i], gu_im[i], s, Du[i], mdu)
        if not sampled_objectives(q, md, yss, D[i], mdu, uss, Du[i], need, T, m, k_tail, w,
                                  v, tab, Y, ub, out[i]):
            for j in range(N_SAMPLED):
                out[i, j] = np.inf


def workspace(s: int, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Scratch of :func:`sampled_objectives` for s states and m samples: ``(tab, Y, ub)``.

    Parameters
    ----------
    s : int
        Most folded modes of a design.
    m : int
        Number of samples.

    Returns
    -------
    tuple of ndarray
    """
    nb = -(-m // BLOCK)
    return (np.zeros((s, TAB_ROWS, BLOCK + 1)), np.zeros((nb, BLOCK)),
            np.zeros((3, max(BLOCK, s))))


def weights(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """The ISE and ITAE weights of the samples t as (nb, BLOCK) blocks, and ``k_tail``.

    Parameters
    ----------
    t : ndarray, shape (m,)
        The uniform sample times (np.linspace).

    Returns
    -------
    w, v : ndarray, shape (nb, BLOCK)
        :func:`scmpaper.control.sampled.quadrature_weights`, zero-padded.
    k_tail : int
        First sample of the settling test, ``t >= 0.9 t_final``.
    """
    from ..sampled import quadrature_weights

    m = t.size
    nb = -(-m // BLOCK)
    w, v = np.zeros(nb * BLOCK), np.zeros(nb * BLOCK)
    w[:m], v[:m] = quadrature_weights(t)
    return w.reshape(nb, BLOCK), v.reshape(nb, BLOCK), int(np.argmax(t >= 0.9 * t[-1]))


__all__ = ["BLOCK", "N_SAMPLED", "modes_kernel", "sampled_kernel", "sampled_objectives",
           "weights", "workspace"]
