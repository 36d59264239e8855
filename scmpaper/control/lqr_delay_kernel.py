"""Compiled twin of :mod:`.lqr_delay`: LQR gains of a delayed plant, its loop, its objectives.

For a batch of weights ``[Q_1, ..., Q_s, R]`` of a plant ``x(k+1) = Phi x + Gamma u(k-N) +
E r`` with N samples of input delay (s <= 2), one design at a time:

1. the s x s DARE of the delay-free plant ``(Phi, Gamma, diag(Q), R)`` by the structured
   doubling iteration of :func:`scmpaper.control.lqr.solve_dare` (same updates, same
   symmetrisation, same stopping test ``||dH||_F <= rtol ||H||_F``; the small solves by
   Gaussian elimination with partial pivoting, as LAPACK's ``gesv``);
2. the gain ``K0 = (R + Gamma' P Gamma)^{-1} Gamma' P Phi`` and the predictor gain
   ``K = K0 M`` of :func:`scmpaper.control.lqr.dlqr` (``M`` from the caller, shared);
3. the closed loop ``z(k+1) = (Az - Bz K) z(k) + Ez r`` of the shift register (19)-(20),
   stepped with the past controls in a history array (the register is a sliding window of
   it): ``s^2 + s + S`` multiplies a step instead of the ``S^2`` of a dense product;
4. the objectives of the registry from the samples: t_p, M_p and e_IAE as
   :func:`scmpaper.control.digital.step_objectives` (the settling band, the first sample
   within ``PEAK_TOL`` of the largest, the trapezoid rule); ISE, ITAE, t_r, t_s and u_max
   by the rules of :mod:`scmpaper.control.sampled` (the steady state from the
   ``(s + 1)``-dimensional fixed point of plant and register); 1/GM, -PM and M_s of the
   loop broken at the plant input (:mod:`.frequency_kernel`, ``DIGITAL_SHIFT``).

Stability: with the predictor gain the closed-loop spectrum is that of ``Phi - Gamma K0``
and N zeros (``M z`` is the predicted state ``x(k + N)``, which obeys
``xi(k+1) = (Phi - Gamma K0) xi(k)``, and the register empties in N steps), so the
spectral radius is that of an s x s matrix (closed form for s <= 2). A design whose DARE
does not converge is flagged for the numpy path (which gives it NaN).

The closed-loop pole frequencies, candidates of the sensitivity peak, are those of
``Phi - Gamma K0`` and 0 for the register's N poles at the origin (LAPACK finds those N
poles scattered around 0 at the size ``eps^(1/N)``, so the numpy path tries a few more
frequencies there; a difference only if the peak were at one of them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._backend import JIT as _JIT
from .continuous.sampled_kernel import BLOCK, abs_max, error_sums, first_at_least, settling_time
from .dense_kernel import solve as _solve
from .frequency_kernel import (
    DIGITAL_SHIFT,
    FL_CAND,
    FL_IM,
    FL_RE,
    FL_ROWS,
    frequency_objectives,
)
from .objectives_kernel import (
    E_IAE,
    FREQUENCY_FIRST,
    ISE,
    ITAE,
    M_P,
    N_FREQUENCY,
    N_OBJECTIVES,
    N_SAMPLED,
    SAMPLED_FIRST,
    T_P,
    T_R,
    T_S,
    U_MAX,
    row,
    wanted,
)

#: Largest plant order of the kernel (larger plants use the numpy path).
S_MAX = 2
# -- entries of the integer constants ic and the float constants fc
IC_STEPS, IC_MAX_ITER, IC_SIGNED, IC_TAIL = 0, 1, 2, 3
FC_DT, FC_RTOL, FC_SETTLE_TOL, FC_STAB_TOL, FC_PEAK_TOL = 0, 1, 2, 3, 4
# -- slots of the scratch ws (WS_SLOTS, max(s + 1, 2), width): the doubling iteration's
# eight matrices (_dare: A, G, H, W, X = W^-1 [A, G], A X, dH and a product)...
WS_A, WS_G, WS_H, WS_W, WS_X, WS_AX, WS_DH, WS_TMP = range(8)
WS_SLOTS = 8
# ... then the same slots hold the DARE solution P (H), Gamma' P, K0 and Phi - Gamma K0
# (the last also the fixed-point system of _steady_output)
WS_P, WS_GP, WS_K0, WS_F = WS_H, WS_AX, WS_DH, WS_TMP


@njit(**_JIT)
def _dare(Phi, Gam, q, r, rtol, max_iter, ws, piv):
    """Stabilising DARE solution of (Phi, Gamma, diag(q), r) into ``ws[WS_P]``; False if none.

    ws has shape (WS_SLOTS, s, 2 s): the slots ``WS_A`` ... ``WS_TMP``. (Over a screen: one
    doubling step, written out as the numpy path's products in its order.)
    """
    s = Phi.shape[0]
    A = ws[WS_A, :, :s]
    G = ws[WS_G, :, :s]
    H = ws[WS_H, :, :s]
    W = ws[WS_W, :, :s]
    X = ws[WS_X]
    AX = ws[WS_AX]
    dH = ws[WS_DH, :, :s]
    T = ws[WS_TMP, :, :s]
    for i in range(s):
        for j in range(s):
            A[i, j] = Phi[i, j]
            G[i, j] = Gam[i] * Gam[j] / r  # B R^-1 B'
            H[i, j] = 0.0
        H[i, i] = q[i]
    for i in range(s):  # symmetrise G as the numpy path does
        for j in range(i + 1, s):
            g = 0.5 * (G[i, j] + G[j, i])
            G[i, j] = g
            G[j, i] = g
    for _ in range(max_iter):
        # W = I + G H; X = W^-1 [A, G]
        for i in range(s):
            for j in range(s):
                acc = 0.0
                for k in range(s):
                    acc += G[i, k] * H[k, j]
                W[i, j] = acc + (1.0 if i == j else 0.0)
                X[i, j] = A[i, j]
                X[i, s + j] = G[i, j]
        if not _solve(W, X, s, 2 * s):
            return False
        # AX = A X; G += AX[:, s:] A'; dH = A' (H X[:, :s]); H += dH; A = AX[:, :s]
        for i in range(s):
            for j in range(2 * s):
                acc = 0.0
                for k in range(s):
                    acc += A[i, k] * X[k, j]
                AX[i, j] = acc
        for i in range(s):
            for j in range(s):
                acc = 0.0
                for k in range(s):
                    acc += AX[i, s + k] * A[j, k]
                G[i, j] += acc
                acc = 0.0
                for k in range(s):
                    acc += H[i, k] * X[k, j]
                T[i, j] = acc
        size = 0.0
        step = 0.0
        for i in range(s):
            for j in range(s):
                acc = 0.0
                for k in range(s):
                    acc += A[k, i] * T[k, j]
                dH[i, j] = acc
        for i in range(s):
            for j in range(s):
                H[i, j] += dH[i, j]
                A[i, j] = AX[i, j]
        for i in range(s):
            for j in range(i, s):
                g = 0.5 * (G[i, j] + G[j, i])
                G[i, j] = g
                G[j, i] = g
                h = 0.5 * (H[i, j] + H[j, i])
                H[i, j] = h
                H[j, i] = h
        for i in range(s):
            for j in range(s):
                size += H[i, j] * H[i, j]
                step += dH[i, j] * dH[i, j]
        size = math.sqrt(size)
        step = math.sqrt(step)
        if not (math.isfinite(size) and math.isfinite(step)):
            return False
        if step <= rtol * size:
            return True
    return False


@njit(inline="always", **_JIT)
def _dare2(Phi, Gam, q0, q1, r, rtol, max_iter, P):
    """:func:`_dare` for s = 2 with every matrix in registers; P (2, 2) receives the result.

    (Over a screen: the doubling step's products written out entry by entry, so that no
    matrix touches memory.)
    """
    a00, a01, a10, a11 = Phi[0, 0], Phi[0, 1], Phi[1, 0], Phi[1, 1]
    g00, g01 = Gam[0] * Gam[0] / r, Gam[0] * Gam[1] / r
    g10, g11 = Gam[1] * Gam[0] / r, Gam[1] * Gam[1] / r
    g01 = g10 = 0.5 * (g01 + g10)
    h00, h01, h10, h11 = q0, 0.0, 0.0, q1
    for _ in range(max_iter):
        # W = I + G H
        w00 = g00 * h00 + g01 * h10 + 1.0
        w01 = g00 * h01 + g01 * h11
        w10 = g10 * h00 + g11 * h10
        w11 = g10 * h01 + g11 * h11 + 1.0
        # X = W^-1 [A, G] by elimination with partial pivoting (rows y0, y1 of [A, G])
        y0 = (a00, a01, g00, g01)
        y1 = (a10, a11, g10, g11)
        if abs(w10) > abs(w00):
            w00, w01, w10, w11 = w10, w11, w00, w01
            y0, y1 = y1, y0
        if w00 == 0.0:
            return False
        f = w10 / w00
        w11 = w11 - f * w01
        if w11 == 0.0:
            return False
        x10 = (y1[0] - f * y0[0]) / w11
        x11 = (y1[1] - f * y0[1]) / w11
        x12 = (y1[2] - f * y0[2]) / w11
        x13 = (y1[3] - f * y0[3]) / w11
        x00 = (y0[0] - w01 * x10) / w00
        x01 = (y0[1] - w01 * x11) / w00
        x02 = (y0[2] - w01 * x12) / w00
        x03 = (y0[3] - w01 * x13) / w00
        # AX = A X
        p00, p01 = a00 * x00 + a01 * x10, a00 * x01 + a01 * x11
        p02, p03 = a00 * x02 + a01 * x12, a00 * x03 + a01 * x13
        p10, p11 = a10 * x00 + a11 * x10, a10 * x01 + a11 * x11
        p12, p13 = a10 * x02 + a11 * x12, a10 * x03 + a11 * x13
        # G += AX[:, 2:] A'
        g00 += p02 * a00 + p03 * a01
        g01 += p02 * a10 + p03 * a11
        g10 += p12 * a00 + p13 * a01
        g11 += p12 * a10 + p13 * a11
        # dH = A' (H X[:, :2])
        t00, t01 = h00 * x00 + h01 * x10, h00 * x01 + h01 * x11
        t10, t11 = h10 * x00 + h11 * x10, h10 * x01 + h11 * x11
        d00, d01 = a00 * t00 + a10 * t10, a00 * t01 + a10 * t11
        d10, d11 = a01 * t00 + a11 * t10, a01 * t01 + a11 * t11
        h00 += d00
        h01 += d01
        h10 += d10
        h11 += d11
        a00, a01, a10, a11 = p00, p01, p10, p11
        g01 = g10 = 0.5 * (g01 + g10)
        h01 = h10 = 0.5 * (h01 + h10)
        size = math.sqrt(h00 * h00 + h01 * h01 + h10 * h10 + h11 * h11)
        step = math.sqrt(d00 * d00 + d01 * d01 + d10 * d10 + d11 * d11)
        if not (math.isfinite(size) and math.isfinite(step)):
            return False
        if step <= rtol * size:
            P[0, 0], P[0, 1], P[1, 0], P[1, 1] = h00, h01, h10, h11
            return True
    return False


@njit(**_JIT)
def _spectral_radius(F, s):
    """Spectral radius of the s x s matrix F (closed form for s <= 2; else NaN)."""
    if s == 1:
        return abs(F[0, 0])
    if s == 2:
        tr = F[0, 0] + F[1, 1]
        det = F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]
        disc = 0.25 * tr * tr - det
        if disc >= 0.0:
            sq = math.sqrt(disc)
            return max(abs(0.5 * tr + sq), abs(0.5 * tr - sq))
        return math.sqrt(det)  # a complex pair: |lambda|^2 = det
    return np.nan


@njit(**_JIT)
def _pole_frequencies(F, s, dt, cand):
    """``|angle(lambda)| / dt`` of the eigenvalues of F (s <= 2), then 0 for the register."""
    if s == 1:
        cand[0] = (math.pi if F[0, 0] < 0.0 else 0.0) / dt
    else:
        tr = F[0, 0] + F[1, 1]
        det = F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]
        disc = 0.25 * tr * tr - det
        if disc >= 0.0:
            sq = math.sqrt(disc)
            for j, lam in enumerate((0.5 * tr + sq, 0.5 * tr - sq)):
                cand[j] = (math.pi if lam < 0.0 else 0.0) / dt
        else:
            cand[0] = cand[1] = abs(math.atan2(math.sqrt(-disc), 0.5 * tr)) / dt
    cand[s] = 0.0
    return s + 1


@njit(inline="always", **_JIT)
def _pad2(v, s, a, b):
    """Entry (a, b) of a matrix (or a of a vector, b < 0) of order s <= 2, zero-padded."""
    if b < 0:
        return v[a] if a < s else 0.0
    return v[a, b] if a < s and b < s else 0.0


@njit(inline="always", **_JIT)
def _control(K, s, N, x0, x1, vbuf, base):
    """``u = -K z`` with z = (x, the register window vbuf[base:base + N]): four partial sums
    (the dot product is latency bound)."""
    u0 = -(_pad2(K, s, 0, -1) * x0 + _pad2(K, s, 1, -1) * x1)
    u1 = u2 = u3 = 0.0
    j = 0
    while j + 4 <= N:
        u0 -= K[s + j] * vbuf[base + j]
        u1 -= K[s + j + 1] * vbuf[base + j + 1]
        u2 -= K[s + j + 2] * vbuf[base + j + 2]
        u3 -= K[s + j + 3] * vbuf[base + j + 3]
        j += 4
    while j < N:
        u0 -= K[s + j] * vbuf[base + j]
        j += 1
    return (u0 + u1) + (u2 + u3)


@njit(**_JIT)
def _loop2(Phi, Gam, E, Cx, K, s, N, n_steps, tail, vbuf, ys, us):
    """Step response from rest of the shift-register loop of a plant of order s <= 2.

    ``u(k) = -K z(k)``, ``x(k+1) = Phi x(k) + Gamma u(k-N) + E``, ``y = Cx x``; the past
    controls are the window ``vbuf[k:k+N]`` of the history (oldest first), the plant state
    is held in registers (padded with a zero state when s = 1). Fills ys and us
    (n_steps + 1,); returns (max y, sum |1 - y|, |1 - y(n_steps)|, max |1 - y| on the tail).
    """
    p00, p01, p10, p11 = _pad2(Phi, s, 0, 0), _pad2(Phi, s, 0, 1), _pad2(Phi, s, 1, 0), \
        _pad2(Phi, s, 1, 1)
    g0, g1 = _pad2(Gam, s, 0, -1), _pad2(Gam, s, 1, -1)
    e0, e1 = _pad2(E, s, 0, -1), _pad2(E, s, 1, -1)
    c0, c1 = _pad2(Cx, s, 0, -1), _pad2(Cx, s, 1, -1)
    for j in range(N):
        vbuf[j] = 0.0
    x0 = x1 = 0.0
    peak = 0.0  # y(0) = 0
    err_sum = 1.0  # |1 - y(0)|
    err_last = 1.0
    worst_tail = 1.0 if n_steps + 1 - tail <= 0 else 0.0  # is y(0) in the tail?
    ys[0] = 0.0
    first_tail = n_steps + 1 - tail
    for k in range(1, n_steps + 1):
        # u(k-1) = -K z(k-1), then z(k) = Az z(k-1) + Bz u(k-1) + Ez r
        base = k - 1
        u = _control(K, s, N, x0, x1, vbuf, base)
        us[base] = u
        oldest = vbuf[base] if N > 0 else u
        x0, x1 = (e0 + p00 * x0 + p01 * x1) + g0 * oldest, (e1 + p10 * x0 + p11 * x1) + g1 * oldest
        vbuf[base + N] = u
        y = c0 * x0 + c1 * x1
        ys[k] = y
        if y > peak:
            peak = y
        err = abs(1.0 - y)
        err_sum += err
        err_last = err
        if k >= first_tail and err > worst_tail:
            worst_tail = err
    us[n_steps] = _control(K, s, N, x0, x1, vbuf, n_steps)
    return peak, err_sum, err_last, worst_tail


@njit(**_JIT)
def _gain(Phi, Gam, M, x, rtol, max_iter, ws, piv, K):
    """The LQR gain ``K = K0 M`` of the weights x into K; ``K0`` left in ``ws[WS_K0, 0]``.

    False when the doubling iteration does not converge.
    """
    s = Phi.shape[0]
    r = x[s]
    P = ws[WS_P, :, :s]
    if s == 2:
        ok = _dare2(Phi, Gam, x[0], x[1], r, rtol, max_iter, P)
    else:
        ok = _dare(Phi, Gam, x[:s], r, rtol, max_iter, ws, piv)
    if not ok:
        return False
    den = r  # K0 = (R + G'PG)^-1 G'P Phi (m = 1: a scalar denominator)
    for a in range(s):
        for b in range(s):
            den += Gam[a] * P[a, b] * Gam[b]
    k0 = ws[WS_K0, 0, :s]
    for b in range(s):
        acc = 0.0
        for a in range(s):
            acc += Gam[a] * P[a, b]
        ws[WS_GP, 0, b] = acc  # G'P
    for j in range(s):
        acc = 0.0
        for a in range(s):
            acc += ws[WS_GP, 0, a] * Phi[a, j]
        k0[j] = acc / den
    for j in range(M.shape[1]):
        acc = 0.0
        for a in range(s):
            acc += k0[a] * M[a, j]
        K[j] = acc
    return True


@njit(**_JIT)
def _steady_output(Phi, Gam, E, Cx, K, s, N, W, Y, piv):
    """``y_ss``: the fixed point of plant and register, ``(I - Phi) x - Gamma u = E``,
    ``K_x x + (1 + sum_i K_{s+i}) u = 0``."""
    for i in range(s):
        for j in range(s):
            W[i, j] = (1.0 if i == j else 0.0) - Phi[i, j]
        W[i, s] = -Gam[i]
        Y[i, 0] = E[i]
        W[s, i] = K[i]
    reg = 1.0
    for i in range(N):
        reg += K[s + i]
    W[s, s], Y[s, 0] = reg, 0.0
    if not _solve(W, Y, s + 1, 1):
        return np.nan
    ys = 0.0
    for i in range(s):
        ys += Cx[i] * Y[i, 0]
    return ys


@njit(**_JIT)
def _exact(ys, n_steps, peak, err_sum, err_last, dt, signed, peak_tol, vals):
    """t_p, M_p, e_IAE of a settled response (digital.step_objectives)."""
    kp = 0
    for k in range(n_steps + 1):
        if ys[k] >= peak - peak_tol:
            kp = k
            break
    vals[T_P] = dt * kp
    vals[M_P] = peak - 1.0 if signed else max(0.0, peak - 1.0)
    vals[E_IAE] = dt * (err_sum - 0.5 * (1.0 + err_last))


@njit(**_JIT)
def _sampled(us, n_steps, dt, yss, need, w, v, Y, vals):
    """ISE, ITAE, t_r, t_s, u_max of the samples in Y (scmpaper.control.sampled's rules)."""
    m = n_steps + 1
    nb = (m + BLOCK - 1) // BLOCK
    for k in range(m, nb * BLOCK):
        Y[k // BLOCK, k % BLOCK] = 1.0  # beyond the last sample (its weights are 0)
    T = dt * n_steps
    if need[ISE] or need[ITAE]:
        vals[ISE], vals[ITAE] = error_sums(Y, nb, w, v)
    if need[T_R]:
        t_lo, k_lo = first_at_least(Y, 0, m, yss, 0.1, dt, T)
        t_hi, _ = first_at_least(Y, min(k_lo, m), m, yss, 0.9, dt, T)
        vals[T_R] = t_hi - t_lo
    if need[T_S]:
        vals[T_S] = settling_time(Y, m, yss, dt, T, m)
    if need[U_MAX]:
        vals[U_MAX] = abs_max(us, m, 0.0)
    for j in range(SAMPLED_FIRST, SAMPLED_FIRST + N_SAMPLED):
        if not math.isfinite(vals[j]):
            vals[j] = np.inf


@njit(**_JIT)
def _design(Phi, Gam, E, Cx, M, x, ic, fc, need, w, v, lc, omega, lw, Gr, Gi,
            ws, piv, vbuf, us, Y, ys, fl, vals, K):
    """All wanted objectives of one design into vals; False: hand over to numpy."""
    s, S = Phi.shape[0], M.shape[1]
    N = S - s
    n_steps, dt = ic[IC_STEPS], fc[FC_DT]
    if not _gain(Phi, Gam, M, x, fc[FC_RTOL], ic[IC_MAX_ITER], ws, piv, K):
        return False
    F = ws[WS_F, :s, :s]  # stability: spectrum of Phi - Gamma K0 and N zeros
    k0 = ws[WS_K0, 0]
    for a in range(s):
        for b in range(s):
            F[a, b] = Phi[a, b] - Gam[a] * k0[b]
    if not _spectral_radius(F, s) < 1.0 - fc[FC_STAB_TOL]:
        for j in range(N_OBJECTIVES):
            vals[j] = np.inf
        return True
    peak, err_sum, err_last, worst = _loop2(Phi, Gam, E, Cx, K, s, N, n_steps, ic[IC_TAIL],
                                            vbuf, ys, us)
    if not (worst <= fc[FC_SETTLE_TOL] and math.isfinite(err_sum)):
        for j in range(N_OBJECTIVES):
            vals[j] = np.inf
        return True
    _exact(ys, n_steps, peak, err_sum, err_last, dt, ic[IC_SIGNED], fc[FC_PEAK_TOL], vals)
    if wanted(need, SAMPLED_FIRST, N_SAMPLED):
        yss = _steady_output(Phi, Gam, E, Cx, K, s, N, ws[WS_F], ws[WS_GP], piv)
        _sampled(us, n_steps, dt, yss, need, w, v, Y, vals)
    if wanted(need, FREQUENCY_FIRST, N_FREQUENCY):
        n_cand = _pole_frequencies(F, s, dt, fl[FL_CAND])
        frequency_objectives(DIGITAL_SHIFT, K, lc, omega, lw, Gr, Gi, need[FREQUENCY_FIRST:],
                             fl[FL_CAND], n_cand, fl[FL_RE], fl[FL_IM], vals[FREQUENCY_FIRST:])
    return True


@njit(**_JIT)
def lqr_delay_objectives(Phi, Gam, E, Cx, M, X, ic, fc, need, cols, w, v, lc, omega, lw,
                         Gr, Gi, out, gains, status, ws, piv, vbuf, us, Y, ys, fl, vals):
    """Objectives ``cols`` of the LQR weights X (n, s + 1) into out (n, k); gains (n, S).

    ``Phi`` (s, s), ``Gam`` (s,), ``E`` (s,), ``Cx`` (s,): the discrete plant; ``M``
    (s, S): the predictor map of :func:`scmpaper.control.lqr.dlqr`; ``ic``, ``fc``: the
    constants at the named entries; ``need``, ``cols``: the objective codes wanted and
    their order; ``w``, ``v``: the sample weights; ``lc``, ``omega``, ``lw``, ``Gr``,
    ``Gi``: the digital loop's frequency data (:mod:`.frequency_kernel`); the rest is
    scratch (``ys`` a flat view of ``Y``: the samples go straight into their blocks).
    ``status`` 1 marks a design for the numpy path.
    """
    if Phi.shape[0] > S_MAX:  # the loop of _loop2 is written for s <= 2
        for i in range(X.shape[0]):
            status[i] = 1
        return
    for i in range(X.shape[0]):
        ok = _design(Phi, Gam, E, Cx, M, X[i], ic, fc, need, w, v, lc, omega, lw, Gr, Gi,
                     ws, piv, vbuf, us, Y, ys, fl, vals, gains[i])
        status[i] = 0 if ok else 1
        if ok:
            row(vals, cols, out[i])


def workspace(s: int, n_steps: int, S: int, m: int) -> tuple[np.ndarray, ...]:
    """The scratch of :func:`lqr_delay_objectives` (one set per thread).

    Parameters
    ----------
    s : int
        Plant order.
    n_steps : int
        Horizon in samples.
    S : int
        Extended state size s + N.
    m : int
        Points of the frequency grid.

    Returns
    -------
    tuple of ndarray
        ``(ws, piv, vbuf, us, Y, ys, fl, vals)``.
    """
    width = 2 * (s + 1)
    nb = -(-(n_steps + 1) // BLOCK)
    Y = np.zeros((nb, BLOCK))
    return (np.zeros((WS_SLOTS, max(s + 1, 2), width)), np.zeros(s + 1, dtype=np.int64),
            np.zeros(S - s + n_steps + 1), np.zeros(n_steps + 1), Y, Y.reshape(-1),
            np.zeros((FL_ROWS, max(m, S))), np.zeros(N_OBJECTIVES))


__all__ = ["S_MAX", "lqr_delay_objectives", "workspace"]
