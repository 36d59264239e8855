"""Compiled twin of :mod:`.exact`: exact t_p, max y and e_IAE of one low-order loop.

The algorithm of :func:`scmpaper.control.continuous.step_objectives`, one design at a time,
from the folded modes of :mod:`.modal_kernel` (``y = y_ss + Re sum_j coef_j exp(lambda_j t)``,
unit reference):

1. the mode-lifetime grid of ``exact._modal_grid`` (:func:`_grid`);
2. the grid walked in time order with each exponential advanced by one complex multiply
   per point (``exp(lambda (t + h)) = exp(lambda t) exp(lambda h)``), keeping only the
   brackets of the roots of y' and of ``y - 1`` (:func:`_walk`);
3. the settling test at ``t_final`` (:func:`_settled`);
4. the safeguarded refinement of every bracket (:func:`_refine`: the bracket kept,
   bisection when a step leaves it), started from the root of the cubic Hermite
   interpolant of the bracket's end values and slopes (known from the walk), stepping to
   the root of the cubic Taylor polynomial at each point and stopped once the next
   Taylor term predicts an error below ``1e-3 xtol``: about one evaluation per root
   instead of five; the value of y (and of its integral) at the root comes from the
   Taylor series of the last evaluation, whose step is then below ``1e-3 / max |lambda|``.
   A bracket past the death of an oscillatory mode may hold several roots of its ripple;
   there the numpy path's own iteration (:func:`_rtsafe`) picks the same one;
5. the peak (:func:`_peak`) and e_IAE (:func:`_iae`) from the refined roots.

The kernel returns the peak value ``max y``, not the overshoot: the overshoot convention is
applied by the caller, once for both backends. A design with more brackets than the
buffers hold, or with a non-finite result, is handed back (:data:`HAND_OVER`) for the numpy
path.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..._backend import JIT
from .modal_kernel import (
    COEF_ABS,
    COEF_IM,
    COEF_RE,
    INV_IM,
    INV_RE,
    LAM2_IM,
    LAM2_RE,
    LAM3_IM,
    LAM3_RE,
    LAM4_IM,
    LAM4_RE,
    LAM5_IM,
    LAM5_RE,
    LAM_ABS,
    LAM_IM,
    LAM_RE,
    STABLE,
    UNSTABLE,
    fold,
    loop_modes,
)
from .tolerances import (
    COND_COMPILED,
    MAX_ITER,
    MAX_POINTS,
    N_TAIL,
    NOISE_END,
    PTS_PER_HALF_PERIOD,
    PTS_PER_TIME_CONSTANT,
    SETTLE_FRACTION,
    STAB_TOL,
    TERM_TOL,
)

#: Status of a design: done (its objectives may be +inf: not settled).
DONE = 0
#: Status of a design: not for this kernel, the caller uses the numpy path.
HAND_OVER = 1

#: Rows of the bracket buffers: a design with more peaks or crossings goes to numpy.
BRACKETS = 4096
# -- columns of a bracket [a, b] of a root of f (the buffers pk and cx)
BR_A, BR_B = 0, 1  # the ends
BR_FA, BR_FB = 2, 3  # f at the ends
BR_DFA, BR_DFB = 4, 5  # f' at the ends
BR_BOUND = 6  # peaks: the bound y(a) + (b - a) sup |y'| on a local maximum inside
BR_ROOT = 7  # peaks: the refined root (NaN: skipped, it cannot beat the grid)
BR_YROOT = 8  # peaks: y at the root
BR_OWN = 9  # peaks: 1 when the bracket ends at the grid point of the grid maximum
PK_COLS = 10
CX_COLS = 6

# -- rows of the float scratch ex (EX_ROWS, s + 2) and the integer scratch iw
EX_W_RE, EX_W_IM = 0, 1  # coef_j exp(lambda_j t) during the walk, W(t_final) after it
EX_RHO_RE, EX_RHO_IM = 2, 3  # exp(lambda_j h) of the current grid segment
EX_LIFE = 4  # end-of-life time of each mode
EX_SEG_START, EX_SEG_LEN = 5, 6  # grid segments
EX_ROWS = 7
IW_COUNT, IW_ORDER = 0, 1  # points per segment; modes sorted by life
IW_ROWS = 2

# A root function within this many ulps of the size of its terms is zero to rounding.
_NOISE = 8.0 * 2.0**-52
# A refined local maximum beats the grid point that ends its own bracket unless that
# point is higher by more than this (relative): the grid value is never truly higher, and
# the walk's multiplied exponentials carry about one rounding per grid point.
_TIE = 1e-13
# Kinds of root function of _refine.
_SLOPE, _ERROR = 0, 1


# ------------------------------------------------------------------ evaluation

@njit(**JIT)
def _eval(x, q, md, yss, kind):
    """Value, five derivatives and integral of y at x from the folded modes ``md``.

    Returns ``(y, y', ..., y^(5), int_0^x y, size)``: direct exponentials, no recurrence;
    ``size`` is the sum of the magnitudes of the terms of y' (kind ``_SLOPE``) or of
    ``y - 1`` (kind ``_ERROR``), the scale of their rounding error.
    """
    y = yss
    d1 = d2 = d3 = d4 = d5 = 0.0
    integ = yss * x
    size = 0.0 if kind == _SLOPE else 1.0 + abs(yss)
    for j in range(q):
        lr, li, cr, ci = md[LAM_RE, j], md[LAM_IM, j], md[COEF_RE, j], md[COEF_IM, j]
        ex = math.exp(lr * x)
        if li == 0.0:
            w = cr * ex
            y += w
            d1 += lr * w
            d2 += md[LAM2_RE, j] * w
            d3 += md[LAM3_RE, j] * w
            d4 += md[LAM4_RE, j] * w
            d5 += md[LAM5_RE, j] * w
            integ += (w - cr) * md[INV_RE, j]
            size += abs(w) * (md[LAM_ABS, j] if kind == _SLOPE else 1.0)
        else:
            ang = li * x
            cs = math.cos(ang)
            sn = math.sin(ang)
            wr = ex * (cr * cs - ci * sn)
            wi = ex * (cr * sn + ci * cs)
            y += wr
            d1 += lr * wr - li * wi
            d2 += md[LAM2_RE, j] * wr - md[LAM2_IM, j] * wi
            d3 += md[LAM3_RE, j] * wr - md[LAM3_IM, j] * wi
            d4 += md[LAM4_RE, j] * wr - md[LAM4_IM, j] * wi
            d5 += md[LAM5_RE, j] * wr - md[LAM5_IM, j] * wi
            integ += (wr - cr) * md[INV_RE, j] - (wi - ci) * md[INV_IM, j]
            size += ex * md[COEF_ABS, j] * (md[LAM_ABS, j] if kind == _SLOPE else 1.0)
    return y, d1, d2, d3, d4, d5, integ, size


@njit(**JIT)
def _hermite_root(a, b, fa, fb, dfa, dfb):
    """Root in [a, b] of the cubic Hermite interpolant of (f, f') at a and b."""
    h = b - a
    u = fa / (fa - fb) if fa != fb else 0.5
    if not (u >= 0.0 and u <= 1.0):
        u = 0.5
    ga = dfa * h
    gb = dfb * h
    for _ in range(4):
        u2 = u * u
        u3 = u2 * u
        H = ((2.0 * u3 - 3.0 * u2 + 1.0) * fa + (u3 - 2.0 * u2 + u) * ga
             + (3.0 * u2 - 2.0 * u3) * fb + (u3 - u2) * gb)
        dH = ((6.0 * u2 - 6.0 * u) * fa + (3.0 * u2 - 4.0 * u + 1.0) * ga
              + (6.0 * u - 6.0 * u2) * fb + (3.0 * u2 - 2.0 * u) * gb)
        if dH == 0.0:
            break
        un = u - H / dH
        if not (un >= 0.0 and un <= 1.0):
            break
        u = un
    return a + u * h


@njit(**JIT)
def _taylor_step(f0, f1, f2, f3):
    """Step d to the root of the cubic Taylor polynomial: Newton, then three Newton steps."""
    d = -f0 / f1
    for _ in range(3):
        p = f0 + d * (f1 + d * (0.5 * f2 + d * f3 / 6.0))
        dp = f1 + d * (f2 + 0.5 * d * f3)
        d -= p / dp
    return d


@njit(**JIT)
def _refine(kind, br, xtol, lam_max, q, md, yss):
    """Root of y' (``_SLOPE``) or of y - 1 (``_ERROR``) in the bracket br; (x, y(x), int_0^x y).

    The safeguarded iteration of the numpy path (``exact._refine``: the bracket is kept, a
    step that leaves it or does not halve the previous one is replaced by bisection), with
    three changes that save evaluations: it starts from the root of the cubic Hermite
    interpolant of the bracket's end values and slopes; each step goes to the root of the
    cubic Taylor polynomial of f at the current point instead of the Newton point; and it
    stops as soon as a step is short (``step max|lambda| <= 1e-3``) and the next Taylor term
    predicts an error below ``1e-3 xtol``, or f is within rounding of zero. One evaluation
    per root is the rule. y and its integral at the root come from the Taylor series at
    the last point. (Over a screen: the iteration and its stopping rule read as one.)
    """
    a, b = br[BR_A], br[BR_B]
    x = _hermite_root(a, b, br[BR_FA], br[BR_FB], br[BR_DFA], br[BR_DFB])
    a_pos = br[BR_FA] > 0.0
    dx_old = b - a
    est_tol = 1e-3 * xtol
    for _ in range(MAX_ITER):
        y, d1, d2, d3, d4, d5, integ, size = _eval(x, q, md, yss, kind)
        if kind == _SLOPE:
            f0, f1, f2, f3, f4 = d1, d2, d3, d4, d5
        else:
            f0, f1, f2, f3, f4 = y - 1.0, d1, d2, d3, d4
        if abs(f0) <= _NOISE * size:  # zero to rounding: its sign means nothing
            return x, y, integ
        if (f0 > 0.0) == a_pos:
            a = x
        else:
            b = x
        d = _taylor_step(f0, f1, f2, f3)
        xn = x + d
        step = abs(d)
        ok = xn > a and xn < b and step < 0.5 * dx_old
        if not ok:
            xn = 0.5 * (a + b)
            step = abs(xn - x)
        dx_old = step
        done = step <= xtol or b - a <= xtol or xn == x
        if not done and ok and step * lam_max <= 1e-3:
            d2_ = d * d
            done = abs(f4) * d2_ * d2_ <= 24.0 * abs(f1) * est_tol
        if done:
            s = xn - x
            if abs(s) * lam_max <= 1e-3:  # Taylor from x: the remainder is below rounding
                return (xn, y + s * (d1 + s * (0.5 * d2 + s * (d3 / 6.0 + s * d4 / 24.0))),
                        integ + s * (y + s * (0.5 * d1 + s * (d2 / 6.0 + s * d3 / 24.0))))
            y, d1, d2, d3, d4, d5, integ, size = _eval(xn, q, md, yss, kind)
            return xn, y, integ
        x = xn
    y, d1, d2, d3, d4, d5, integ, size = _eval(x, q, md, yss, kind)
    return x, y, integ


@njit(**JIT)
def _rtsafe(kind, br, xtol, q, md, yss):
    """The numpy path's own iteration (``exact._refine``), step for step; (x, y(x), int y).

    Regula falsi start, then Newton steps kept inside the bracket and at least halving the
    previous step, bisection otherwise. For the brackets that may hold several roots (a
    grid segment past the death of an oscillatory mode: its ripple is below the grid's
    tolerance but still changes sign), where the faster iteration of :func:`_refine` could
    settle on another root than the numpy path does.
    """
    a, b, fa, fb = br[BR_A], br[BR_B], br[BR_FA], br[BR_FB]
    x = a - fa * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
    if not (math.isfinite(x) and x >= a and x <= b):
        x = 0.5 * (a + b)
    a_pos = fa > 0.0
    dx_old = b - a
    for _ in range(MAX_ITER):
        y, d1, d2, _, _, _, integ, _ = _eval(x, q, md, yss, kind)
        f, df = (d1, d2) if kind == _SLOPE else (y - 1.0, d1)
        if (f > 0.0) == a_pos:
            a = x
        else:
            b = x
        xn = x - f / df
        if not (math.isfinite(xn) and xn > a and xn < b and abs(xn - x) < 0.5 * dx_old):
            xn = 0.5 * (a + b)
        if f == 0.0:
            xn = x
        step = abs(xn - x)
        dx_old = step
        x = xn
        if f == 0.0 or step <= xtol or b - a <= xtol:
            break
    y, _, _, _, _, _, integ, _ = _eval(x, q, md, yss, kind)
    return x, y, integ


@njit(inline="always", **JIT)
def _ripple_step(q, md):
    """The grid step beyond which a bracket can hold a ripple of a dead oscillatory mode."""
    step = np.inf
    for j in range(q):
        if md[LAM_IM, j] != 0.0:
            step = min(step, math.pi / (PTS_PER_HALF_PERIOD * abs(md[LAM_IM, j])))
    return step


@njit(inline="always", **JIT)
def _root(kind, br, xtol, lam_max, q, md, yss, ripple):
    """:func:`_refine`, or :func:`_rtsafe` for a bracket wider than the ripple step."""
    if br[BR_B] - br[BR_A] > ripple:
        return _rtsafe(kind, br, xtol, q, md, yss)
    return _refine(kind, br, xtol, lam_max, q, md, yss)


# ------------------------------------------------------------------ the grid and the walk

@njit(inline="always", **JIT)
def _grid(q, md, T, ex, iw):
    """The grid of ``exact._modal_grid``: segments between the sorted end-of-life times.

    Segment j < q ends at the life of sorted mode j and has the smallest step of the modes
    still alive; segment q holds ``N_TAIL`` intervals to ``T``; segment q + 1 is T itself.
    """
    life, order = ex[EX_LIFE], iw[IW_ORDER]
    start, length, count = ex[EX_SEG_START], ex[EX_SEG_LEN], iw[IW_COUNT]
    for j in range(q):
        amp = md[COEF_ABS, j] * max(1.0, md[LAM_ABS, j])
        lf = math.log(TERM_TOL / amp) / md[LAM_RE, j] if amp > TERM_TOL else 0.0
        life[j] = min(T, max(0.0, lf))
        k = j  # insertion sort of the modes by life (stable)
        while k > 0 and life[order[k - 1]] > life[j]:
            order[k] = order[k - 1]
            k -= 1
        order[k] = j
    cap = float(MAX_POINTS // (q + 2))
    prev = 0.0
    for j in range(q):
        start[j] = prev
        length[j] = life[order[j]] - prev
        prev = life[order[j]]
    live = np.inf
    for j in range(q - 1, -1, -1):  # live step: the smallest over the modes still alive
        k = order[j]
        live = min(live, 1.0 / max(PTS_PER_HALF_PERIOD * abs(md[LAM_IM, k]) / math.pi,
                                   PTS_PER_TIME_CONSTANT * abs(md[LAM_RE, k])))
        if length[j] > 0.0:
            need = np.ceil(length[j] / live)
            count[j] = 1 if math.isnan(need) else int(min(cap, max(1.0, need)))
        else:
            count[j] = 0
    start[q], length[q] = prev, T - prev
    count[q] = N_TAIL if length[q] > 0.0 else 0
    start[q + 1], length[q + 1], count[q + 1] = T, 0.0, 1


@njit(inline="always", **JIT)
def _step(q, md, yss, wr, wi, rr, ri):
    """Advance every mode by its rho (``W_j <- W_j rho_j``); y, y' and y'' of the new point."""
    y = yss
    dy = 0.0
    d2y = 0.0
    for j in range(q):
        a, b = wr[j], wi[j]
        a, b = a * rr[j] - b * ri[j], a * ri[j] + b * rr[j]
        wr[j], wi[j] = a, b
        y += a
        dy += md[LAM_RE, j] * a - md[LAM_IM, j] * b
        d2y += md[LAM2_RE, j] * a - md[LAM2_IM, j] * b
    return y, dy, d2y


@njit(inline="always", **JIT)
def _rho(q, md, h, rr, ri):
    """``rho_j = exp(lambda_j h)`` of every mode: the step of a new grid segment."""
    for j in range(q):
        ea = math.exp(md[LAM_RE, j] * h)
        li = md[LAM_IM, j]
        rr[j], ri[j] = (ea, 0.0) if li == 0.0 else (ea * math.cos(li * h), ea * math.sin(li * h))


@njit(inline="always", **JIT)
def _visit(q, md, t, y, dy, d2y, pos, peaks, prev, pk, cx):
    """Compare the point (t, y, y', y'') with the one before and keep its brackets.

    ``prev = (t0, y0, e0, dy0, d2y0, pos0, best_y, best_t, n_pk, n_cx)``; returns it for
    this point (a count of -1: that buffer is full). ``peaks``: the interval may hold a
    local maximum (False on the tail, where every mode has died: the shared tail rule of
    ``exact._grid_objectives``).
    """
    t0, y0, e0, dy0, d2y0, pos0, best_y, best_t, n_pk, n_cx = prev
    e = y - 1.0
    if y > best_y:
        best_y, best_t = y, t
    if peaks and dy0 > 0.0 and dy <= 0.0 and n_pk >= 0:
        if n_pk == pk.shape[0]:
            n_pk = -1
        else:  # a local maximum in [t0, t] is at most y(t0) + (t - t0) sup |y'|
            sb = 0.0
            for j in range(q):
                sb += md[COEF_ABS, j] * md[LAM_ABS, j] * math.exp(md[LAM_RE, j] * t0)
            br = pk[n_pk]
            br[BR_A], br[BR_B], br[BR_FA], br[BR_FB] = t0, t, dy0, dy
            br[BR_DFA], br[BR_DFB], br[BR_BOUND] = d2y0, d2y, y0 + (t - t0) * sb
            n_pk += 1
    if pos0 != pos and n_cx >= 0:
        if n_cx == cx.shape[0]:
            n_cx = -1
        else:
            br = cx[n_cx]
            br[BR_A], br[BR_B], br[BR_FA], br[BR_FB] = t0, t, e0, e
            br[BR_DFA], br[BR_DFB] = dy0, dy
            n_cx += 1
    return t, y, e, dy, d2y, pos, best_y, best_t, n_pk, n_cx


@njit(inline="always", **JIT)
def _walk(q, md, yss, ex, iw, pk, cx):
    """Walk the grid in time order; returns (grid max, its first time, n_pk, n_cx).

    ``W_j = coef_j exp(lambda_j t)`` is advanced from point to point by
    ``rho_j = exp(lambda_j h)`` of the segment just left; the brackets of the roots of y'
    (y' from + to -, with the bound of the numpy path) go to pk, those of ``y - 1`` to
    cx (a count of -1: that buffer is full); ``W(T)`` is left in ``ex[EX_W_*]``. The tail
    (the intervals after every mode has died) opens no bracket of a peak.
    """
    wr, wi, rr, ri = ex[EX_W_RE], ex[EX_W_IM], ex[EX_RHO_RE], ex[EX_RHO_IM]
    start, length, count = ex[EX_SEG_START], ex[EX_SEG_LEN], iw[IW_COUNT]
    for j in range(q):  # t = 0, the first point of the grid: W = coef, rho = 1
        wr[j], wi[j] = md[COEF_RE, j], md[COEF_IM, j]
        rr[j], ri[j] = 1.0, 0.0
    y, dy, d2y = _step(q, md, yss, wr, wi, rr, ri)
    state = (0.0, y, y - 1.0, dy, d2y, y > 1.0, y, 0.0, 0, 0)
    started = False
    for g in range(q + 1):  # the segments with a step; their first point with the last rho
        n = count[g]
        if n == 0:
            continue
        h = length[g] / n
        if started:
            y, dy, d2y = _step(q, md, yss, wr, wi, rr, ri)
            state = _visit(q, md, start[g], y, dy, d2y, y > 1.0, True, state, pk, cx)
        started = True
        _rho(q, md, h, rr, ri)
        live = g < q
        for m in range(1, n):
            y, dy, d2y = _step(q, md, yss, wr, wi, rr, ri)
            state = _visit(q, md, start[g] + h * m, y, dy, d2y, y > 1.0, live, state, pk, cx)
    # the last point, T: rounding noise there, or, past the death of every mode, their
    # unresolved ripple (exact._grid_objectives), takes the sign of the point before
    y, dy, d2y = _step(q, md, yss, wr, wi, rr, ri)
    tail = count[q] > 0
    dead = q * TERM_TOL if tail else 0.0
    pos = y > 1.0
    if abs(y - 1.0) <= max(NOISE_END * max(1.0, abs(y)), dead):
        pos = state[5]
    state = _visit(q, md, start[q + 1], y, dy, d2y, pos, not tail, state, pk, cx)
    return state[6], state[7], state[8], state[9]


# ------------------------------------------------------------------ the objectives

@njit(inline="always", **JIT)
def _settled(q, md, T, ex):
    """Is the amplitude of the transient at T (from ``W(T)`` in ex) within SETTLE_FRACTION?

    Oscillations that turn at least half a period on [0, T] by their envelopes, the other
    modes summed (they need not cancel), as in ``exact._modal_objectives``.
    """
    flat = 0.0
    osc = 0.0
    for j in range(q):
        wr, wi = ex[EX_W_RE, j], ex[EX_W_IM, j]
        if abs(md[LAM_IM, j]) * T >= math.pi:
            osc += math.sqrt(wr * wr + wi * wi)
        else:
            flat += wr
    return abs(flat) + osc <= SETTLE_FRACTION


@njit(inline="always", **JIT)
def _peak(q, md, yss, lam_max, xtol, grid_max, grid_t, pk, n_pk, ripple):
    """``(t_p, max y)``: the grid maximum, then every local maximum whose bracket can beat it."""
    ymax = grid_max
    for k in range(n_pk):
        br = pk[k]
        if br[BR_BOUND] < grid_max:
            br[BR_YROOT] = np.nan  # skipped, as in the numpy path
            continue
        x, yx, _ = _root(_SLOPE, br, xtol, lam_max, q, md, yss, ripple)
        br[BR_ROOT] = x
        br[BR_OWN] = 1.0 if br[BR_A] == grid_t or br[BR_B] == grid_t else 0.0
        br[BR_YROOT] = yx
        ymax = max(ymax, yx)
    tp = grid_t
    tie = _TIE * max(1.0, abs(grid_max))
    for k in range(n_pk):
        # a refined maximum wins over the grid; the last of equal ones wins (numpy's
        # rule), and within rounding it also wins over the grid point that ends its own
        # bracket (NaN, a skipped bracket, never wins)
        br = pk[k]
        if br[BR_YROOT] >= ymax or (br[BR_OWN] == 1.0 and br[BR_YROOT] >= grid_max - tie
                                    and br[BR_YROOT] >= ymax - tie):
            tp = br[BR_ROOT]
    return tp, ymax


@njit(inline="always", **JIT)
def _iae(q, md, yss, lam_max, xtol, T, ex, cx, n_cx, ripple):
    """``int_0^T |1 - y|``: the exact integral between consecutive zero crossings of 1 - y."""
    iae = 0.0
    g_prev = 0.0
    for k in range(n_cx):
        x, _, integ = _root(_ERROR, cx[k], xtol, lam_max, q, md, yss, ripple)
        g = x - integ
        iae += abs(g - g_prev)
        g_prev = g
    integ_T = yss * T
    for j in range(q):
        integ_T += ((ex[EX_W_RE, j] - md[COEF_RE, j]) * md[INV_RE, j]
                    - (ex[EX_W_IM, j] - md[COEF_IM, j]) * md[INV_IM, j])
    return iae + abs((T - integ_T) - g_prev)


@njit(**JIT)
def peak_and_iae(q, md, yss, lam_max, T, ex, iw, pk, cx, out):
    """``out[:3] = (t_p, max y, e_IAE)`` of one stable loop for r = 1; returns a status.

    :data:`DONE` (out may be +inf: not settled) or :data:`HAND_OVER` (too many brackets,
    a non-finite result: the numpy path).
    """
    _grid(q, md, T, ex, iw)
    best_y, best_t, n_pk, n_cx = _walk(q, md, yss, ex, iw, pk, cx)
    if n_pk < 0 or n_cx < 0:
        return HAND_OVER
    if not _settled(q, md, T, ex):
        out[0] = out[1] = out[2] = np.inf
        return DONE
    xtol = 1e-12 * max(1.0, T)
    ripple = _ripple_step(q, md) * (1.0 + 1e-12)
    tp, ymax = _peak(q, md, yss, lam_max, xtol, best_y, best_t, pk, n_pk, ripple)
    iae = _iae(q, md, yss, lam_max, xtol, T, ex, cx, n_cx, ripple)
    if not (math.isfinite(tp) and math.isfinite(ymax) and math.isfinite(iae)):
        return HAND_OVER
    out[0], out[1], out[2] = tp, ymax, iae
    return DONE


@njit(**JIT)
def step_kernel(A, B, C, D, T, out, status, ws, N, md, ex, iw, pk, cx):
    """:func:`peak_and_iae` over a batch of loops: out (n, 3) = (t_p, max y, e_IAE).

    ``status[i]`` is :data:`HAND_OVER` for a loop the kernel does not trust (its poles do
    not separate, its eigenvector condition number is above ``COND_COMPILED``) or cannot
    finish; the buffers come from :func:`.modal_kernel.workspace` and :func:`workspace`.
    """
    for i in range(A.shape[0]):
        verdict, q, yss, _, lam_max = loop_modes(A[i], B[i], C[i], D[i], C[i], 0.0, False,
                                                 COND_COMPILED, STAB_TOL, ws, N, md, md)
        if verdict == UNSTABLE:
            out[i, 0] = out[i, 1] = out[i, 2] = np.inf
            status[i] = DONE
        elif verdict == STABLE:
            status[i] = peak_and_iae(q, md, yss, lam_max, T, ex, iw, pk, cx, out[i])
        else:
            status[i] = HAND_OVER


@njit(**JIT)
def modes_kernel(lam_re, lam_im, g_re, g_im, D, T, out, status, md, ex, iw, pk, cx):
    """:func:`peak_and_iae` over loops given by LAPACK's eigenvalues and modal gains.

    For loops of any order (the rows the numpy path would evaluate in modal form: stable,
    eigenvectors well conditioned); ``lam_*`` and ``g_*`` (n, s) are the real and imaginary
    parts of :func:`.modal.modal_decomposition`'s ``lam`` and ``g``.
    """
    s = lam_re.shape[1]
    for i in range(lam_re.shape[0]):
        q, yss, lam_max = fold(lam_re[i], lam_im[i], g_re[i], g_im[i], s, D[i], md)
        status[i] = peak_and_iae(q, md, yss, lam_max, T, ex, iw, pk, cx, out[i])


def workspace(s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Scratch of :func:`peak_and_iae` (one set per thread): ``(ex, iw, pk, cx)``.

    Parameters
    ----------
    s : int
        Most folded modes of a design (its state dimension).

    Returns
    -------
    tuple of ndarray
    """
    return (np.zeros((EX_ROWS, s + 2)), np.zeros((IW_ROWS, s + 2), dtype=np.int64),
            np.zeros((BRACKETS, PK_COLS)), np.zeros((BRACKETS, CX_COLS)))


__all__ = ["BRACKETS", "DONE", "HAND_OVER", "modes_kernel", "peak_and_iae", "step_kernel",
           "workspace"]
