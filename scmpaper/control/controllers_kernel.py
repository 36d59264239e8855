"""Compiled twin of :mod:`.controllers`: the closed loop of one design of a controller structure.

:func:`closed_loop` writes the matrices that :func:`.controllers.controller_closed_loop`
builds for a batch, for one design, with the same operations in the same order (so the
same numbers: the tests compare them bit for bit), into caller-provided buffers. The
structure is a code, the index of its name in
:data:`scmpaper.control.controllers.STRUCTURES`.
"""

from __future__ import annotations

from numba import njit

from .._backend import JIT

# -- structure codes: the order of controllers.STRUCTURES
PID, PID_ERROR, PIDF, PI, PD, PIDF_T, PIDF_TB, PIDF_TBC = range(8)
# -- rows of the loop's vectors (VEC_ROWS, S): the reference input and the two output rows
VEC_B, VEC_C, VEC_CU = 0, 1, 2
VEC_ROWS = 3


@njit(**JIT)
def _feedback(A, B, s, S, Acl, Ku):
    """``Acl[:s, :s] = A + B Ku[:s]`` and ``Acl[:s, s:] = B Ku[s:]`` (the plant's rows)."""
    for i in range(s):
        for j in range(s):
            Acl[i, j] = A[i, j] + B[i] * Ku[j]
        for j in range(s, S):
            Acl[i, j] = B[i] * Ku[j]


@njit(**JIT)
def _clear(Acl, vec, S):
    for i in range(S):
        for j in range(S):
            Acl[i, j] = 0.0
        vec[VEC_B, i] = vec[VEC_C, i] = vec[VEC_CU, i] = 0.0


@njit(**JIT)
def _filtered(A, B, C, x, Acl, vec):
    """pidf_t, pidf_tb, pidf_tbc: state [x, z, xf], ``T_f xf' = c r - y - xf``."""
    s = A.shape[0]
    kp, ki, kd, tf = x[0], x[1], x[2], x[3]
    b = x[4] if x.shape[0] > 4 else 1.0
    c = x[5] if x.shape[0] > 5 else 0.0
    g = kd / tf
    Ku = vec[VEC_CU]
    for j in range(s):
        Ku[j] = -(kp + g) * C[j]
    Ku[s], Ku[s + 1] = ki, -g
    du = kp * b + g * c
    _feedback(A, B, s, s + 2, Acl, Ku)
    for j in range(s):
        Acl[s, j] = -C[j]  # z' = r - y
        Acl[s + 1, j] = -C[j] / tf
    Acl[s + 1, s + 1] = -1.0 / tf
    for i in range(s):
        vec[VEC_B, i] = du * B[i]
    vec[VEC_B, s], vec[VEC_B, s + 1] = 1.0, c / tf
    return du


@njit(**JIT)
def _linear(structure, A, B, C, CA, filter_N, x, Acl, vec):
    """pid_error, pidf, pi, pd (controller_closed_loop's general branch)."""
    s = A.shape[0]
    kp = x[0]
    ki = 0.0 if structure == PD else x[1]
    kd = 0.0 if structure == PI else (x[1] if structure == PD else x[2])
    Ku = vec[VEC_CU]
    for j in range(s):
        Ku[j] = -kp * C[j]
    du = kp
    if structure == PD or structure == PID_ERROR:
        for j in range(s):
            Ku[j] -= kd * CA[j]
    if structure != PD:
        Ku[s] = ki
        for j in range(s):
            Acl[s, j] = -C[j]
        vec[VEC_B, s] = 1.0
    if structure == PIDF:
        N = filter_N
        for j in range(s):
            Ku[j] -= (kd * N) * C[j]
        Ku[s + 1] = -kd * N * N
        du += kd * N
        for j in range(s):
            Acl[s + 1, j] = -C[j]
        Acl[s + 1, s + 1] = -N
        vec[VEC_B, s + 1] = 1.0
    S = s + extra_states(structure)
    _feedback(A, B, s, S, Acl, Ku)
    for i in range(s):
        vec[VEC_B, i] += du * B[i]
    if structure == PID_ERROR:  # the kick kd delta(t): B' = B + A w0, Du' = Du + Ku w0
        for i in range(S):
            acc = 0.0
            for j in range(s):
                acc += Acl[i, j] * (kd * B[j])
            vec[VEC_B, i] = vec[VEC_B, i] + acc
        acc = 0.0
        for j in range(s):
            acc += Ku[j] * (kd * B[j])
        du = du + acc
    return du


@njit(inline="always", **JIT)
def extra_states(structure):
    """Controller states after the plant's: the integrator, then the filter's."""
    if structure == PD:
        return 0
    if structure == PIDF or structure >= PIDF_T:
        return 2
    return 1


@njit(**JIT)
def closed_loop(structure, A, B, C, CA, filter_N, x, Acl, vec):
    """The closed loop of design x: ``Acl`` (S, S) and ``vec[VEC_B, VEC_C, VEC_CU]``; Du.

    ``A`` (s, s), ``B``, ``C`` (s,): the plant (with its CTA states); ``CA = C A``; the
    loop has ``S = s + extra_states(structure)`` states and ``D = 0``. Returns ``Du``.
    """
    s = A.shape[0]
    S = s + extra_states(structure)
    _clear(Acl, vec, S)
    for j in range(s):
        vec[VEC_C, j] = C[j]
    if structure >= PIDF_T:
        return _filtered(A, B, C, x, Acl, vec)
    if structure != PID:
        return _linear(structure, A, B, C, CA, filter_N, x, Acl, vec)
    kp, ki, kd = x[0], x[1], x[2]  # pid_closed_loop: u = kp (r - y) + ki z - kd y'
    Ku = vec[VEC_CU]
    for j in range(s):
        Ku[j] = -(kp * C[j] + kd * CA[j])
    Ku[s] = ki
    _feedback(A, B, s, s + 1, Acl, Ku)
    for j in range(s):
        Acl[s, j] = -C[j]
        vec[VEC_B, j] = kp * B[j]
    vec[VEC_B, s] = 1.0
    return kp


__all__ = ["VEC_B", "VEC_C", "VEC_CU", "VEC_ROWS", "closed_loop", "extra_states"]
