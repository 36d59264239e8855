"""Compiled twin of :mod:`.frequency`: margins and sensitivity peak of one loop at a time.

The steps of :func:`scmpaper.control.frequency.margins` for one design:

1. ``L`` on the shared grid (:func:`_grid`): the design-independent part of the loop
   comes tabulated from the caller (the plant's response, times each basis function of a
   controller linear in its variables), the design's part is formed here;
2. the gain crossovers (sign changes of ``|L|^2 - 1``) and the crossings of the negative
   real axis (sign changes of ``Im L`` next to ``Re L < 0``) bracketed on the grid and
   refined on ``log omega`` by Brent's method to about 1e-15 (the numpy path bisects 45
   times, to ``2^-45`` of a grid step: the same roots to rounding);
3. PM and GM picked as python-control's ``stability_margins`` picks them (smallest
   ``|PM|``; GM closest to 1 in log scale; the first crossing among ties);
4. the sensitivity peak: the best grid point refined by the same golden-section search
   over its two neighbours (40 steps), then the design's closed-loop pole frequencies as
   candidates.

Two loop families (``kind``), their constants in one float array ``lc`` at the named
offsets below:

:data:`CONTINUOUS_PID`
    ``L(j omega) = C(j omega) P(j omega) exp(-j omega tau)`` with C a controller structure
    of :data:`scmpaper.control.controllers.STRUCTURES` (design x: its variables) and P the
    plant's transfer function (numerator and denominator coefficients);
:data:`DIGITAL_SHIFT`
    the digital LQR loop of Sect. 4.1 broken at the plant input,
    ``L(z) = K (z I - Az)^{-1} Bz`` at ``z = exp(j omega dt)`` with the shift register
    (19)-(20): ``K_x (z I - Phi)^{-1} Gamma z^{-N} + sum_i K_{s+i} z^{-(N-i)}`` (design x:
    the gain K), for plants of order at most 2.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._backend import JIT
from .controllers_kernel import PD, PI, PIDF, PIDF_T

# -- the objectives of the family, in the order of scmpaper.control.frequency.FREQUENCY
GAIN_MARGIN, PHASE_MARGIN, M_S = 0, 1, 2
N_FREQUENCY = 3

# -- rows of the float scratch fl (FL_ROWS, max(m, s)): the loop's response on the grid
# (real and imaginary parts) and the candidate frequencies of the sensitivity peak
FL_RE, FL_IM, FL_CAND = 0, 1, 2
FL_ROWS = 3

# -- loop families
CONTINUOUS_PID, DIGITAL_SHIFT = 0, 1

# -- offsets in lc for CONTINUOUS_PID
LC_STRUCTURE, LC_FILTER_N, LC_DELAY, LC_NUM_LEN, LC_DEN_LEN = 0, 1, 2, 3, 4
LC_POLY = 5  # numerator then denominator, highest power first
# -- offsets in lc for DIGITAL_SHIFT
LC_DT, LC_ORDER, LC_N_DELAY = 0, 1, 2
LC_PHI = 3  # Phi (s, s) row by row, then Gamma (s,)

_BRENT_ITER = 100
_GOLDEN = 40
_DEG = 180.0 / math.pi


# ------------------------------------------------------------------ the loop

@njit(inline="always", **JIT)
def _cmul(ar, ai, br, bi):
    return ar * br - ai * bi, ar * bi + ai * br


@njit(**JIT)
def _derivative(structure, x, lc, w):
    """The derivative term's factor D(j omega) of ``kd D``: ``j omega``, filtered for pidf_*."""
    if structure == PIDF:
        tf = 1.0 / lc[LC_FILTER_N]
    elif structure >= PIDF_T:
        tf = x[3]
    else:
        return 0.0, w
    den = 1.0 + (w * tf) ** 2  # j w / (1 + j w tf)
    return w * w * tf / den, w / den


@njit(**JIT)
def _controller(structure, x, lc, w):
    """``C(j omega)`` of the controller structure for the design x."""
    kp = x[0]
    ki = 0.0 if structure == PD else x[1]
    kd = 0.0 if structure == PI else (x[1] if structure == PD else x[2])
    dr, di = _derivative(structure, x, lc, w)
    return kp + kd * dr, -ki / w + kd * di


@njit(**JIT)
def _plant(lc, w):
    """``P(j omega) exp(-j omega tau)`` from the plant's polynomials in lc."""
    nn, nd = int(lc[LC_NUM_LEN]), int(lc[LC_DEN_LEN])
    nr = ni = 0.0
    for k in range(nn):  # Horner at s = j w
        nr, ni = -ni * w + lc[LC_POLY + k], nr * w
    dr = di = 0.0
    for k in range(nd):
        dr, di = -di * w + lc[LC_POLY + nn + k], dr * w
    den = dr * dr + di * di
    pr, pi_ = (nr * dr + ni * di) / den, (ni * dr - nr * di) / den
    tau = lc[LC_DELAY]
    if tau == 0.0:
        return pr, pi_
    return _cmul(pr, pi_, math.cos(w * tau), -math.sin(w * tau))


@njit(**JIT)
def _digital(x, lc, w):
    """``K (z I - Az)^{-1} Bz`` of the shift-register loop at ``z = exp(j omega dt)``."""
    dt, s, nd = lc[LC_DT], int(lc[LC_ORDER]), int(lc[LC_N_DELAY])
    zr, zi = math.cos(w * dt), math.sin(w * dt)
    p = LC_PHI
    if s == 1:  # (z - phi)^{-1} gamma
        ar, ai = zr - lc[p], zi
        den = ar * ar + ai * ai
        vr, vi = lc[p + 1] * ar / den, -lc[p + 1] * ai / den
        lr, li = x[0] * vr, x[0] * vi
    else:  # (z I - Phi)^{-1} Gamma for s = 2, by the adjugate
        a, b, c, d = lc[p], lc[p + 1], lc[p + 2], lc[p + 3]
        g0, g1 = lc[p + 4], lc[p + 5]
        detr, deti = _cmul(zr - a, zi, zr - d, zi)
        detr -= b * c
        den = detr * detr + deti * deti
        # adj (zI - Phi) Gamma = [(z - d) g0 + b g1, c g0 + (z - a) g1]
        v0r, v0i = (zr - d) * g0 + b * g1, zi * g0
        v1r, v1i = c * g0 + (zr - a) * g1, zi * g1
        lr = x[0] * v0r + x[1] * v1r
        li = x[0] * v0i + x[1] * v1i
        lr, li = (lr * detr + li * deti) / den, (li * detr - lr * deti) / den
    # z^{-N} on the plant's part; the register slot i (u(k - N + i)) gives z^{-(N - i)}
    ur, ui = math.cos(-w * dt * nd), math.sin(-w * dt * nd)
    lr, li = _cmul(lr, li, ur, ui)
    for i in range(nd):
        ang = -w * dt * (nd - i)
        lr += x[s + i] * math.cos(ang)
        li += x[s + i] * math.sin(ang)
    return lr, li


@njit(**JIT)
def loop_value(kind, x, lc, w):
    """``L(j omega)`` (or at ``z = exp(j omega dt)``) of design x, as (re, im)."""
    if kind == DIGITAL_SHIFT:
        return _digital(x, lc, w)
    cr, ci = _controller(int(lc[LC_STRUCTURE]), x, lc, w)
    pr, pi_ = _plant(lc, w)
    return _cmul(cr, ci, pr, pi_)


@njit(**JIT)
def _grid(kind, x, lc, omega, Gr, Gi, Lr, Li):
    """L on the grid from the tabulated G (rows, m): ``sum_j x_j G_j`` where the loop is
    linear in the design (the digital loop: G = (zI - Az)^{-1} Bz; the PID structures
    without T_f: G_j = basis_j P), ``C(j omega) G_0`` (G_0 = P) for those with T_f."""
    m = omega.shape[0]
    if kind == DIGITAL_SHIFT or int(lc[LC_STRUCTURE]) < PIDF_T:
        for k in range(m):
            Lr[k] = 0.0
            Li[k] = 0.0
        for j in range(Gr.shape[0]):
            xj = x[j]
            gr, gi = Gr[j], Gi[j]
            for k in range(m):
                Lr[k] += xj * gr[k]
                Li[k] += xj * gi[k]
        return
    structure = int(lc[LC_STRUCTURE])
    for k in range(m):
        cr, ci = _controller(structure, x, lc, omega[k])
        Lr[k], Li[k] = _cmul(cr, ci, Gr[0, k], Gi[0, k])


# ------------------------------------------------------------------ roots and picks

@njit(**JIT)
def _f(which, kind, x, lc, v):
    """The crossover functions of v = log omega: ``|L|^2 - 1`` (which 0) or ``Im L`` (1)."""
    lr, li = loop_value(kind, x, lc, math.exp(v))
    return lr * lr + li * li - 1.0 if which == 0 else li


@njit(**JIT)
def _brent(which, kind, x, lc, a, b, fa, fb):
    """Root of ``_f`` in [a, b] (``fa fb < 0``) by Brent's method, to about 1e-15 in v."""
    c, fc = a, fa
    d = e = b - a
    for _ in range(_BRENT_ITER):
        if (fb > 0.0) == (fc > 0.0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * 2.2e-16 * abs(b) + 1e-16
        mid = 0.5 * (c - b)
        if abs(mid) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, q = 2.0 * mid * s, 1.0 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2.0 * mid * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * mid * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = mid
        else:
            d = e = mid
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, mid)
        fb = _f(which, kind, x, lc, b)
    return b


@njit(inline="always", **JIT)
def _changes(f0, f1):
    """A sign change between two finite values (numpy's signbit test)."""
    return (f0 < 0.0 or (f0 == 0.0 and math.copysign(1.0, f0) < 0.0)) != (
        f1 < 0.0 or (f1 == 0.0 and math.copysign(1.0, f1) < 0.0))


@njit(**JIT)
def _phase_margin(kind, x, lc, lw, Lr, Li):
    """``(PM, w_gc)``: the gain crossover with the smallest ``|PM|`` (deg); (inf, NaN) if none."""
    best = np.inf
    pm_best = np.inf
    w_best = np.nan
    m = lw.shape[0]
    f0 = Lr[0] * Lr[0] + Li[0] * Li[0] - 1.0
    for k in range(m - 1):
        f1 = Lr[k + 1] * Lr[k + 1] + Li[k + 1] * Li[k + 1] - 1.0
        # log|L| changes sign (|L|^2 - 1 is never -0.0); L = 0 or inf has no logarithm
        if (f0 < 0.0) != (f1 < 0.0) and -1.0 < f0 < np.inf and -1.0 < f1 < np.inf:
            v = _brent(0, kind, x, lc, lw[k], lw[k + 1], f0, f1)
            lr, li = loop_value(kind, x, lc, math.exp(v))
            deg = math.atan2(li, lr) * _DEG
            pm = (deg if deg >= 0.0 else deg + 360.0) - 180.0  # np.remainder(deg, 360) - 180
            if abs(pm) < best:
                best, pm_best, w_best = abs(pm), pm, math.exp(v)
        f0 = f1
    return pm_best, w_best


@njit(**JIT)
def _gain_margin(kind, x, lc, lw, Lr, Li):
    """``(GM, w_pc)``: the crossing of the negative real axis with GM closest to 1 (log
    scale); (inf, NaN) if none."""
    best = np.inf
    gm_best = np.inf
    w_best = np.nan
    for k in range(lw.shape[0] - 1):
        f0, f1 = Li[k], Li[k + 1]
        if not (Lr[k] < 0.0 or Lr[k + 1] < 0.0):
            continue
        if math.isfinite(f0) and math.isfinite(f1) and _changes(f0, f1):
            v = _brent(1, kind, x, lc, lw[k], lw[k + 1], f0, f1)
            lr, li = loop_value(kind, x, lc, math.exp(v))
            if lr < 0.0:
                gm = 1.0 / math.hypot(lr, li)
                if abs(math.log(gm)) < best:
                    best, gm_best, w_best = abs(math.log(gm)), gm, math.exp(v)
    return gm_best, w_best


@njit(inline="always", **JIT)
def _sens(kind, x, lc, v):
    """``|1 / (1 + L)|`` at omega = exp(v)."""
    lr, li = loop_value(kind, x, lc, math.exp(v))
    return 1.0 / math.hypot(1.0 + lr, li)


@njit(**JIT)
def _golden(kind, x, lc, a, b):
    """Maximiser of the sensitivity on [a, b] by golden section (numpy's ``_golden``)."""
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = _sens(kind, x, lc, c), _sens(kind, x, lc, d)
    for _ in range(_GOLDEN):
        if fc > fd:
            b = d
            c_new = b - g * (b - a)
            d, fd = c, fc
            c, fc = c_new, _sens(kind, x, lc, c_new)
        else:
            a = c
            d_new = a + g * (b - a)
            c, fc = d, fd
            d, fd = d_new, _sens(kind, x, lc, d_new)
    return 0.5 * (a + b)


@njit(**JIT)
def _sensitivity_peak(kind, x, lc, omega, lw, Lr, Li, cand, n_cand):
    """``(M_s, w_s)``: the grid peak refined by golden section, then the candidates."""
    m = omega.shape[0]
    k_best, d_best = 0, np.inf  # the smallest |1 + L|^2 (no square root on the grid)
    for k in range(m):
        d = (1.0 + Lr[k]) ** 2 + Li[k] * Li[k]
        if d < d_best or (d == 0.0 and d_best != 0.0):
            k_best, d_best = k, d
    s_best = 1.0 / math.hypot(1.0 + Lr[k_best], Li[k_best])
    if not math.isfinite(s_best):
        s_best = np.inf
    x_s = _golden(kind, x, lc, lw[max(k_best - 1, 0)], lw[min(k_best + 1, m - 1)])
    s_x = _sens(kind, x, lc, x_s)
    ms = max(s_best, s_x)
    w_s = math.exp(x_s) if s_x >= s_best else omega[k_best]
    sc_best, wc_best = -np.inf, np.nan
    for j in range(n_cand):
        c = cand[j] if cand[j] > 0.0 and math.isfinite(cand[j]) else omega[0]
        sc = _sens(kind, x, lc, math.log(c))
        if sc > sc_best:
            sc_best, wc_best = sc, c
    return (sc_best, wc_best) if sc_best > ms else (ms, w_s)


@njit(**JIT)
def frequency_objectives(kind, x, lc, omega, lw, Gr, Gi, need, cand, n_cand, Lr, Li, out):
    """``out[GAIN_MARGIN]`` = 1/GM, ``out[PHASE_MARGIN]`` = -PM, ``out[M_S]`` (where need).

    One stable design x; ``omega``, ``lw`` the grid and its logarithm, ``Gr``, ``Gi`` the
    tabulated part of L on it (see :func:`_grid`); ``cand[:n_cand]`` the closed-loop pole
    frequencies; ``Lr``, ``Li`` (m,) scratch.
    """
    _grid(kind, x, lc, omega, Gr, Gi, Lr, Li)
    if need[GAIN_MARGIN]:
        out[GAIN_MARGIN] = 1.0 / _gain_margin(kind, x, lc, lw, Lr, Li)[0]
    if need[PHASE_MARGIN]:
        pm = _phase_margin(kind, x, lc, lw, Lr, Li)[0]
        out[PHASE_MARGIN] = -(pm if math.isfinite(pm) else 180.0)
    if need[M_S]:
        out[M_S] = _sensitivity_peak(kind, x, lc, omega, lw, Lr, Li, cand, n_cand)[0]


@njit(**JIT)
def frequency_kernel(kind, X, lc, omega, lw, Gr, Gi, need, stable, cand, out, fl):
    """:func:`frequency_objectives` over a batch: out (n, N_FREQUENCY), +inf where unstable.

    ``stable`` (n,) from the caller's eigenvalues, ``cand`` (n, c) their frequencies; ``fl``
    (FL_ROWS, m) scratch.
    """
    for i in range(X.shape[0]):
        if stable[i]:
            frequency_objectives(kind, X[i], lc, omega, lw, Gr, Gi, need, cand[i],
                                 cand.shape[1], fl[FL_RE], fl[FL_IM], out[i])
        else:
            for j in range(N_FREQUENCY):
                out[i, j] = np.inf


# -- columns of margins_kernel's output: as the dict of frequency.margins
MG_GM, MG_PM, MG_W_PC, MG_W_GC, MG_M_S, MG_W_S = range(6)
N_MARGINS = 6


@njit(**JIT)
def margins_kernel(kind, X, lc, omega, lw, Gr, Gi, cand, out, fl):
    """GM, PM (deg), w_pc, w_gc, M_s, w_s of every design (columns ``MG_*``), as
    :func:`scmpaper.control.frequency.margins` gives them (stability not checked)."""
    for i in range(X.shape[0]):
        _grid(kind, X[i], lc, omega, Gr, Gi, fl[FL_RE], fl[FL_IM])
        out[i, MG_GM], out[i, MG_W_PC] = _gain_margin(kind, X[i], lc, lw, fl[FL_RE],
                                                                    fl[FL_IM])
        out[i, MG_PM], out[i, MG_W_GC] = _phase_margin(kind, X[i], lc, lw, fl[FL_RE],
                                                                     fl[FL_IM])
        out[i, MG_M_S], out[i, MG_W_S] = _sensitivity_peak(kind, X[i], lc, omega, lw,
                                                          fl[FL_RE], fl[FL_IM], cand[i],
                                                          cand.shape[1])


__all__ = ["CONTINUOUS_PID", "DIGITAL_SHIFT", "FL_ROWS", "N_FREQUENCY", "N_MARGINS",
           "frequency_kernel", "frequency_objectives", "loop_value", "margins_kernel"]
