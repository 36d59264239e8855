"""Compiled kernel of :class:`scmpaper.control.pid_loops.PIDLoops`: every objective, one pass.

For each design of a controller structure on a plant of order s (``s + extra <= S_MAX``
loop states), one call does what the numpy path does in four batched stages:

1. the closed loop (:func:`.controllers_kernel.closed_loop`);
2. its poles, their trust and the folded modes of y and u (:mod:`.continuous.modal_kernel`);
3. the objectives asked for, by family: t_p, M_p, e_IAE (:mod:`.continuous.exact_kernel`);
   ISE, ITAE, t_r, t_s, u_max (:mod:`.continuous.sampled_kernel`); 1/GM, -PM, M_s
   (:mod:`.frequency_kernel`, with the poles' frequencies as candidates of the peak);
4. the row in the order of the names, +inf where any objective is infinite and NaN where
   any is NaN (``objectives.assemble``).

A design the kernels do not trust (poles that do not separate, eigenvectors badly
conditioned, more brackets than the buffers hold) is handed back (``status`` 1); the
caller evaluates those rows on the family functions (LAPACK's modes).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._backend import JIT
from .continuous.exact_kernel import DONE, HAND_OVER, peak_and_iae
from .continuous.modal_kernel import UNSTABLE, UNTRUSTED, WS_IM, final_values, loop_modes
from .continuous.sampled_kernel import sampled_objectives
from .continuous.tolerances import COND_COMPILED, STAB_TOL
from .controllers_kernel import VEC_B, VEC_C, VEC_CU, closed_loop
from .frequency_kernel import CONTINUOUS_PID, FL_CAND, FL_IM, FL_RE, frequency_objectives
from .objectives_kernel import (
    EXACT_FIRST,
    FREQUENCY_FIRST,
    M_P,
    N_EXACT,
    N_FREQUENCY,
    N_SAMPLED,
    SAMPLED_FIRST,
    T_P,
    U_MAX,
    fill,
    row,
    wanted,
)

# -- entries of the integer constants ic
IC_STRUCTURE, IC_SAMPLES, IC_TAIL, IC_SIGNED = 0, 1, 2, 3
# -- entries of the float constants fc
FC_T, FC_FILTER_N = 0, 1


@njit(**JIT)
def _time_objectives(q, md, yss, mdu, final, du, lam_max, need, ic, fc, w, v, ex, iw, pk, cx,
                     tab, Y, ub, vals):
    """The two time-domain families of one stable loop into vals; returns a status.

    ``yss``: the modal final value of y (the exact family's); ``final``: the final values
    of y and u of the sampled family (:func:`.modal_kernel.final_values`).
    """
    T = fc[FC_T]
    if wanted(need, EXACT_FIRST, N_EXACT):
        if peak_and_iae(q, md, yss, lam_max, T, ex, iw, pk, cx, vals[T_P:]) == HAND_OVER:
            return HAND_OVER
        signed = vals[M_P] - 1.0  # from the peak of y: the overshoot rule (overshoot.apply)
        vals[M_P] = signed if ic[IC_SIGNED] else max(0.0, signed)
    if wanted(need, SAMPLED_FIRST, N_SAMPLED):
        if not sampled_objectives(q, md, final[0], 0.0, mdu, final[1], du, need[SAMPLED_FIRST:], T,
                                  ic[IC_SAMPLES], ic[IC_TAIL], w, v, tab, Y, ub,
                                  vals[SAMPLED_FIRST:]):
            fill(vals, SAMPLED_FIRST, N_SAMPLED, np.inf)
        for j in range(SAMPLED_FIRST, SAMPLED_FIRST + N_SAMPLED):
            if not math.isfinite(vals[j]):
                vals[j] = np.inf  # as sampled_objectives: a non-finite value is +inf
    return DONE


@njit(**JIT)
def pid_objectives(X, Ap, Bp, Cp, CA, ic, fc, need, cols, w, v, lc, omega, lw, Gr, Gi, out,
                   status, Acl, vec, ws, N, md, mdu, ex, iw, pk, cx, tab, Y, ub, fl, vals):
    """Objectives ``cols`` of the designs X (n, q) into out (n, k); status 1: hand over.

    ``Ap``, ``Bp``, ``Cp``, ``CA``: the plant (with its CTA states) and ``C A``; ``ic``,
    ``fc``: the constants at the named entries; ``need`` (N_OBJECTIVES,) int8, ``cols``
    (k,): the codes wanted and their order; ``w``, ``v``: the sample weights; ``lc``,
    ``omega``, ``lw``, ``Gr``, ``Gi``: the frequency grid and the plant's response on it
    (:mod:`.frequency_kernel`); the rest is scratch (one set per thread). Over a screen:
    the argument list.
    """
    S = Acl.shape[0]
    with_u = need[U_MAX] != 0
    sampled = wanted(need, SAMPLED_FIRST, N_SAMPLED)
    freq = wanted(need, FREQUENCY_FIRST, N_FREQUENCY)
    cand = fl[FL_CAND]
    for i in range(X.shape[0]):
        x = X[i]
        du = closed_loop(ic[IC_STRUCTURE], Ap, Bp, Cp, CA, fc[FC_FILTER_N], x, Acl, vec)
        verdict, q, yss, uss, lam_max = loop_modes(
            Acl, vec[VEC_B], vec[VEC_C], 0.0, vec[VEC_CU], du, with_u, COND_COMPILED,
            STAB_TOL, ws, N, md, mdu)
        status[i] = DONE
        if verdict == UNTRUSTED:
            status[i] = HAND_OVER
            continue
        if verdict == UNSTABLE:
            for j in range(cols.shape[0]):
                out[i, j] = np.inf
            continue
        final = (yss, uss)  # unused: only the sampled family reads final, from a solve
        if sampled:
            final = final_values(Acl, vec[VEC_B], vec[VEC_C], 0.0, vec[VEC_CU], du, with_u,
                                 yss, uss, ws, N)
        if _time_objectives(q, md, yss, mdu, final, du, lam_max, need, ic, fc, w, v, ex, iw,
                            pk, cx, tab, Y, ub, vals) == HAND_OVER:
            status[i] = HAND_OVER
            continue
        if freq:
            for j in range(S):
                cand[j] = abs(ws[WS_IM, j])
            frequency_objectives(CONTINUOUS_PID, x, lc, omega, lw, Gr, Gi,
                                 need[FREQUENCY_FIRST:], cand, S, fl[FL_RE], fl[FL_IM],
                                 vals[FREQUENCY_FIRST:])
        row(vals, cols, out[i])


__all__ = ["pid_objectives"]
