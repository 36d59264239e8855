"""Exact step-response objectives t_p, M_p and e_IAE of continuous LTI batches.

A batch of n closed loops ``w' = A w + B r``, ``y = C w + D r`` (shapes A (n, s, s),
B (n, s), C (n, s), D (n,)) is driven from rest by a step ``r(t) = r`` for ``t >= 0``.
For a diagonalisable ``A = V diag(lambda) V^{-1}`` the response is the modal sum

    y(t) = D r + r sum_j g_j (exp(lambda_j t) - 1) / lambda_j,
    g_j = (C V)_j (V^{-1} B)_j,

and, for a stable loop, ``y(t) = y_ss + sum_j c_j exp(lambda_j t)`` with
``c_j = r g_j / lambda_j`` and ``y_ss = r (D - C A^{-1} B)``. Its derivatives and its
integral are sums of the same exponentials, so the objectives of the paper's MOP (15)
-- the peak time t_p, the overshoot M_p and the integrated absolute error (16) --
follow exactly from the roots of ``y'`` and of ``y - r``, found by bracketing on a
per-design grid and refined by safeguarded Newton steps. Nothing snaps to a sampling
grid.

Rows whose eigenvector matrix is (nearly) singular -- a defective or nearly defective
``A``, where the modal coefficients blow up and cancel -- are evaluated instead from the
matrix exponential of an augmented matrix (exact for any ``A``), with the same
bracketing and refinement.

References
----------
Hernández et al. (2013), eqs. (15)-(16), (23)-(25).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg

from ..._backend import check_backend, run_blocks
from ..._checks import positive
from ..overshoot import apply as apply_overshoot
from ..overshoot import check as check_overshoot
from .modal import as_batch, as_reference, modal_decomposition, stable_poles
from .response import augmented_matrix
from .tolerances import (
    MAX_ITER,
    MAX_POINTS,
    N_TAIL,
    NOISE_END,
    PTS_PER_HALF_PERIOD,
    PTS_PER_TIME_CONSTANT,
    SETTLE_FRACTION,
    TERM_TOL,
)

# Grid points handled at once (memory bound, not a per-design loop).
_CHUNK_POINTS = 2**20
# The numpy path runs in blocks of _BLOCK designs on the package's threads
# (scmpaper._backend.run_blocks; numpy and LAPACK release the GIL).
_BLOCK = 8192

RootFunction = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


# ------------------------------------------------------------------------ evaluators

class _ModalEval:
    """Output, derivatives and integral of ``y = y_ss + Re sum_j coef_j exp(lambda_j t)``.

    ``coef`` already folds a conjugate pair into one mode with twice the coefficient,
    and the reference into the amplitude.
    """

    def __init__(self, lam: np.ndarray, coef: np.ndarray, yss: np.ndarray) -> None:
        self.lam, self.yss, self.q = lam, yss, lam.shape[1]
        self.c1 = coef * lam
        self.cm1 = coef / lam
        with np.errstate(divide="ignore"):
            # W = coef exp(lambda t) as one exponential; one gather serves lambda and log coef
            self.pack = np.concatenate([lam, np.log(coef)], axis=1)

    def _terms(self, rows, t):
        """Modes ``W_j = coef_j exp(lambda_j t)`` (p, q) and the eigenvalues (p, q)."""
        g = self.pack[rows]
        lam = g[:, :self.q]
        return np.exp(lam * t[:, None] + g[:, self.q:]), lam

    def y_dy(self, rows, t):
        W, lam = self._terms(rows, t)
        return self.yss[rows] + W.real.sum(axis=1), np.einsum("pj,pj->p", lam, W).real

    def dy_d2y(self, rows, t):
        W, lam = self._terms(rows, t)
        LW = lam * W
        return LW.real.sum(axis=1), np.einsum("pj,pj->p", lam, LW).real

    def slope_bound(self, rows, t):
        """Bound on ``|y'(tau)|`` for all ``tau >= t`` (every mode decays)."""
        decay = np.exp(self.lam[rows].real * t[:, None])
        return np.einsum("pj,pj->p", np.abs(self.c1[rows]), decay)

    def integral(self, rows, t):
        """``int_0^t y``."""
        em1 = np.expm1(self.lam[rows] * t[:, None])
        return self.yss[rows] * t + np.einsum("pj,pj->p", self.cm1[rows], em1).real


class _ExpmEval:
    """The same quantities from ``expm([[A, B, 0], [0, 0, 1], [0, 0, 0]] t)``, any A.

    With ``F = expm(N t)``: ``y = r (D + C F[:s, s])``, ``int_0^t y = r (D t + C F[:s, s+1])``,
    ``y' = r C F[:s, :s] B`` and ``y'' = r C A F[:s, :s] B``.
    """

    def __init__(self, A, B, C, D, r) -> None:
        self.N = augmented_matrix(A, B)
        self.s = B.shape[1]
        self.B, self.C, self.CA, self.D, self.r = B, C, np.einsum("ki,kij->kj", C, A), D, r

    def _F(self, rows, t):
        return scipy.linalg.expm(self.N[rows] * t[:, None, None])

    def _parts(self, rows, t):
        s = self.s
        F = self._F(rows, t)
        EB = np.einsum("pij,pj->pi", F[:, :s, :s], self.B[rows])
        return F, EB

    def y_dy(self, rows, t):
        F, EB = self._parts(rows, t)
        C = self.C[rows]
        y = self.D[rows] + np.einsum("pi,pi->p", C, F[:, :self.s, self.s])
        return self.r * y, self.r * np.einsum("pi,pi->p", C, EB)

    def dy_d2y(self, rows, t):
        _, EB = self._parts(rows, t)
        return (self.r * np.einsum("pi,pi->p", self.C[rows], EB),
                self.r * np.einsum("pi,pi->p", self.CA[rows], EB))

    def slope_bound(self, rows, t):
        return np.full(t.shape, np.inf)

    def integral(self, rows, t):
        F = self._F(rows, t)
        v = self.D[rows] * t + np.einsum("pi,pi->p", self.C[rows], F[:, :self.s, self.s + 1])
        return self.r * v


# ------------------------------------------------------------------ root refinement

def _refine(fun: RootFunction, rows: np.ndarray, a: np.ndarray, b: np.ndarray,
            fa: np.ndarray, fb: np.ndarray, xtol: float) -> np.ndarray:
    """Roots of ``f`` in brackets ``[a, b]`` (sign change), by safeguarded Newton.

    ``fun(rows, x) -> (f, f')``. Each iteration keeps the bracket, takes the Newton
    step when it stays inside and at least halves the previous step, and bisects
    otherwise (rtsafe); only unconverged brackets are evaluated again.
    """
    a, b = a.copy(), b.copy()
    with np.errstate(all="ignore"):
        x = a - fa * (b - a) / (fb - fa)  # regula falsi start
    x = np.where(np.isfinite(x) & (x >= a) & (x <= b), x, 0.5 * (a + b))
    a_pos = fa > 0
    dx_old = b - a
    act = np.arange(x.size)
    for _ in range(MAX_ITER):
        if act.size == 0:
            break
        xa, aa, ba = x[act], a[act], b[act]
        f, df = fun(rows[act], xa)
        right = (f > 0) == a_pos[act]  # the root lies right of xa
        aa = np.where(right, xa, aa)
        ba = np.where(right, ba, xa)
        with np.errstate(all="ignore"):
            xn = xa - f / df
        newton = np.isfinite(xn) & (xn > aa) & (xn < ba) & (np.abs(xn - xa) < 0.5 * dx_old[act])
        xn = np.where(newton, xn, 0.5 * (aa + ba))
        exact = f == 0
        xn = np.where(exact, xa, xn)
        step = np.abs(xn - xa)
        x[act], a[act], b[act], dx_old[act] = xn, aa, ba, step
        done = exact | (step <= xtol) | (ba - aa <= xtol)
        act = act[~done]
    return x


# ------------------------------------------------------------------------ the grid

def _flat_grid(starts: np.ndarray, lengths: np.ndarray, counts: np.ndarray):
    """Points of piecewise uniform per-row grids, flattened row-major.

    ``starts``, ``lengths``, ``counts`` have shape (k, p): segment j of row i holds
    ``counts[i, j]`` points ``starts + lengths * m / counts``, m = 0..counts-1.
    Returns (row, t), sorted by row and, within a row, by time.
    """
    k, p = counts.shape
    c = counts.ravel()
    seg = np.repeat(np.arange(c.size), c)
    first = np.cumsum(c) - c
    m = np.arange(seg.size) - first[seg]
    h = lengths.ravel() / np.maximum(c, 1)
    t = starts.ravel()[seg] + h[seg] * m
    return seg // p, t


def _mode_steps(lam: np.ndarray) -> np.ndarray:
    """Largest grid step each mode allows (half period and time-constant rules)."""
    with np.errstate(divide="ignore"):
        return 1.0 / np.maximum(PTS_PER_HALF_PERIOD * np.abs(lam.imag) / np.pi,
                                PTS_PER_TIME_CONSTANT * np.abs(lam.real))


def _modal_grid(lam: np.ndarray, coef: np.ndarray, T: float, r: float):
    """Per-row grids that follow the live modes, as (starts, lengths, counts), each (k, s+2).

    Mode j stays live until ``|c_j| max(1, |lambda_j|) exp(Re lambda_j t) < tol |r|``;
    between consecutive end-of-life times the step is the smallest step allowed by the
    modes still live; after all are dead, ``N_TAIL`` intervals reach ``T``; a last
    one-point segment puts ``T`` itself on the grid.
    """
    k, s = lam.shape
    amp = np.abs(coef) * np.maximum(1.0, np.abs(lam))
    tol = TERM_TOL * abs(r)
    with np.errstate(divide="ignore", invalid="ignore"):
        life = np.where(amp > tol, np.log(tol / np.where(amp > tol, amp, 1.0)) / lam.real, 0.0)
    life = np.clip(life, 0.0, T)
    order = np.argsort(life, axis=1)
    life_s = np.take_along_axis(life, order, axis=1)
    step_s = np.take_along_axis(_mode_steps(lam), order, axis=1)
    live_step = np.minimum.accumulate(step_s[:, ::-1], axis=1)[:, ::-1]  # min over modes >= j
    bounds = np.concatenate([np.zeros((k, 1)), life_s, np.full((k, 1), T)], axis=1)
    starts = bounds[:, :-1]
    lengths = np.diff(bounds, axis=1)  # (k, s + 1)
    counts = np.zeros((k, s + 2), dtype=np.int64)
    cap = MAX_POINTS // (s + 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        need = np.ceil(lengths[:, :s] / live_step)
    need = np.where(lengths[:, :s] > 0, np.clip(np.nan_to_num(need, posinf=cap), 1, cap), 0)
    counts[:, :s] = need
    counts[:, s] = np.where(lengths[:, s] > 0, N_TAIL, 0)
    counts[:, s + 1] = 1
    starts = np.concatenate([starts, np.full((k, 1), T)], axis=1)
    lengths = np.concatenate([lengths, np.zeros((k, 1))], axis=1)
    return starts, lengths, counts


def _uniform_grid(lam: np.ndarray, T: float):
    """One uniform grid over [0, T] per row, at the smallest step any mode allows."""
    k = lam.shape[0]
    step = np.min(_mode_steps(lam), axis=1)
    n_int = np.clip(np.nan_to_num(np.ceil(T / step), posinf=MAX_POINTS), 64, MAX_POINTS - 1)
    starts = np.column_stack([np.zeros(k), np.full(k, T)])
    lengths = np.column_stack([np.full(k, T), np.zeros(k)])
    counts = np.column_stack([n_int, np.ones(k)]).astype(np.int64)
    return starts, lengths, counts


# ------------------------------------------------------------------ the objectives

def _chunks(counts: np.ndarray) -> list[np.ndarray]:
    """Split rows so that each chunk holds about _CHUNK_POINTS grid points."""
    per_row = counts.sum(axis=1)
    chunk_id = (np.cumsum(per_row) - per_row) // _CHUNK_POINTS
    cuts = np.flatnonzero(np.diff(chunk_id)) + 1
    return np.split(np.arange(per_row.size), cuts)


def _grid_objectives(ev, row: np.ndarray, t: np.ndarray, k: int, T: float, r: float,
                     tail: np.ndarray | None = None):
    """Exact peak (t_p, max y) and e_IAE of k rows from their flattened grid (row, t).

    ``tail`` (k,): where each row's tail begins (every mode has died; +inf: no tail).
    """
    y, dy = ev.y_dy(row, t)
    same = row[1:] == row[:-1]
    xtol = 1e-12 * max(1.0, T)

    # peak: the largest of the grid values (0 and T are on the grid) and of the local
    # maxima, one in every + to - sign change of y'; a local maximum in [a, b] is at
    # most y(a) + (b - a) sup |y'|, so brackets that cannot beat the grid are skipped.
    # The tail rule (both backends): the tail, where every mode has died, opens no
    # bracket. A local maximum there is within the dead modes' bound of y_ss, and the
    # grid does not resolve it: the sign of y' on the tail is a ripple (an oscillatory
    # mode turns many times over it) or rounding, so the root a bracket there would give
    # is one of many and each backend's rounding picks its own.
    starts = np.flatnonzero(np.r_[True, ~same])
    best_y = np.maximum.reduceat(y, starts)
    hit = np.flatnonzero(y == best_y[row])
    best_t = t[hit[np.r_[True, row[hit][1:] != row[hit][:-1]]]]
    pk = np.flatnonzero(same & (dy[:-1] > 0) & (dy[1:] <= 0))
    if tail is not None:
        pk = pk[t[pk] < tail[row[pk]]]
    bound = y[pk] + (t[pk + 1] - t[pk]) * ev.slope_bound(row[pk], t[pk])
    pk = pk[~(bound < best_y[row[pk]])]
    tpk = _refine(ev.dy_d2y, row[pk], t[pk], t[pk + 1], dy[pk], dy[pk + 1], xtol)
    ypk = ev.y_dy(row[pk], tpk)[0]
    np.maximum.at(best_y, row[pk], ypk)
    win = ypk >= best_y[row[pk]]
    best_t[row[pk][win]] = tpk[win]

    # e_IAE: integrate r - y exactly between consecutive zero crossings. y(T) - r within
    # NOISE_END ulps of r is rounding noise; once every mode has died (the rows whose
    # grid has a tail, each mode below TERM_TOL |r|), anything within the q dead
    # modes' bound is a ripple the grid does not resolve. Its sign is then taken to be the
    # previous point's, so that neither can open a crossing on the tail.
    e = y - r
    pos = e > 0
    ends = np.r_[starts[1:] - 1, y.size - 1]
    level = NOISE_END * np.maximum(abs(r), np.abs(y[ends]))
    if tail is not None:
        level = np.where(np.isfinite(tail), np.maximum(level, _dead_level(ev, r)), level)
    quiet = np.abs(e[ends]) <= level
    quiet &= ends > starts
    pos[ends[quiet]] = pos[ends[quiet] - 1]
    cr = np.flatnonzero(same & (pos[:-1] != pos[1:]))
    crow = row[cr]

    def error(i, x):
        yi, dyi = ev.y_dy(i, x)
        return yi - r, dyi

    tcr = _refine(error, crow, t[cr], t[cr + 1], e[cr], e[cr + 1], xtol)
    n_cr = np.bincount(crow, minlength=k)
    before = np.cumsum(n_cr) - n_cr  # crossings in earlier rows
    node_row = np.empty(k * 2 + cr.size, dtype=np.int64)
    node_t = np.empty(node_row.size)
    pos0 = before + 2 * np.arange(k)
    node_row[pos0], node_t[pos0] = np.arange(k), 0.0
    node_row[pos0 + n_cr + 1], node_t[pos0 + n_cr + 1] = np.arange(k), T
    pos = np.arange(cr.size) - before[crow] + pos0[crow] + 1
    node_row[pos], node_t[pos] = crow, tcr
    G = r * node_t - ev.integral(node_row, node_t)  # int_0^t (r - y)
    dG = np.abs(np.diff(G))
    keep = node_row[1:] == node_row[:-1]
    iae = np.bincount(node_row[1:][keep], dG[keep], minlength=k)
    return best_t, best_y, iae


def _dead_level(ev, r: float) -> float:
    """The bound on ``|y - y_ss|`` once every mode has died: ``q TERM_TOL |r|``."""
    return ev.q * TERM_TOL * abs(r)


def _objectives(ev, starts, lengths, counts, T, r, tail: bool = False):
    """Run :func:`_grid_objectives` over row chunks; returns t_p, max y and e_IAE.

    ``tail``: the grid's next to last segment is the tail after every mode has died.
    """
    k = counts.shape[0]
    tp, ymax, iae = np.empty(k), np.empty(k), np.empty(k)
    for rows in _chunks(counts):  # chunks bound memory, not a per-design loop
        grow, gt = _flat_grid(starts[rows], lengths[rows], counts[rows])
        tail_from = None
        if tail:  # the tail's first point; +inf for rows whose modes live to T
            tail_from = np.where(counts[rows, -2] > 0, starts[rows, -2], np.inf)
        tp[rows], ymax[rows], iae[rows] = _grid_objectives(
            _Shifted(ev, rows), grow, gt, rows.size, T, r, tail_from)
    return tp, ymax, iae


class _Shifted:
    """View of an evaluator restricted to rows ``idx`` (local row i = global idx[i])."""

    def __init__(self, ev, idx: np.ndarray) -> None:
        self.ev, self.idx = ev, idx
        self.q = getattr(ev, "q", 0)

    def y_dy(self, rows, t):
        return self.ev.y_dy(self.idx[rows], t)

    def dy_d2y(self, rows, t):
        return self.ev.dy_d2y(self.idx[rows], t)

    def slope_bound(self, rows, t):
        return self.ev.slope_bound(self.idx[rows], t)

    def integral(self, rows, t):
        return self.ev.integral(self.idx[rows], t)


def _modal_objectives(lam, g, D, T, r) -> np.ndarray:
    """``[t_p, max y, e_IAE]`` of stable rows with a trusted modal form, (k, 3)."""
    c = r * g / lam
    yss = r * D - c.sum(axis=1).real
    # one mode per conjugate pair, with twice its coefficient; y is the real part
    weight = np.where(lam.imag > 0, 2.0, np.where(lam.imag == 0, 1.0, 0.0))
    coef = weight * c
    # amplitude of the transient at T: modes that turn less than half a period over
    # [0, T] are summed (they need not cancel), oscillations by their envelopes
    ET = coef * np.exp(lam * T)
    turning = np.abs(lam.imag) * T >= np.pi
    settle = (np.abs(np.where(turning, 0.0, ET).sum(axis=1).real)
              + np.where(turning, np.abs(ET), 0.0).sum(axis=1))
    # drop the folded conjugates: rows grouped by their number of distinct modes
    order = np.argsort(weight == 0, axis=1, kind="stable")
    lam, coef = np.take_along_axis(lam, order, axis=1), np.take_along_axis(coef, order, axis=1)
    n_modes = np.count_nonzero(weight, axis=1)
    tp, ymax, iae = np.empty(lam.shape[0]), np.empty(lam.shape[0]), np.empty(lam.shape[0])
    for q in np.unique(n_modes):  # at most s groups
        rows = np.flatnonzero(n_modes == q)
        lq, cq = lam[rows, :q], coef[rows, :q]
        starts, lengths, counts = _modal_grid(lq, cq, T, r)
        tp[rows], ymax[rows], iae[rows] = _objectives(
            _ModalEval(lq, cq, yss[rows]), starts, lengths, counts, T, r, tail=True)
    out = np.column_stack([tp, ymax, iae])
    out[settle > SETTLE_FRACTION * abs(r)] = np.inf
    return out


def _expm_objectives(A, B, C, D, lam, T, r) -> np.ndarray:
    """``[t_p, max y, e_IAE]`` of stable rows without a trusted modal form (slow path)."""
    ev = _ExpmEval(A, B, C, D, r)
    starts, lengths, counts = _uniform_grid(lam, T)
    tp, ymax, iae = _objectives(ev, starts, lengths, counts, T, r)
    # amplitude of the transient at T: largest |y - y_ss| over the last period of the
    # slowest oscillation that turns at least half a period on [0, T] (or at T alone)
    yss = r * (D - np.einsum("ki,ki->k", C, np.linalg.solve(A, B[:, :, None])[:, :, 0]))
    w = np.abs(lam.imag)
    w = np.where(w * T >= np.pi, w, np.inf).min(axis=1)
    window = np.where(np.isfinite(w), 2 * np.pi / w, 0.0)
    m = 64
    tt = T - window[:, None] * np.linspace(0.0, 1.0, m)[None, :]
    rows = np.repeat(np.arange(A.shape[0]), m)
    yt = ev.y_dy(rows, np.clip(tt.ravel(), 0.0, T))[0].reshape(-1, m)
    settle = np.max(np.abs(yt - yss[:, None]), axis=1)
    out = np.column_stack([tp, ymax, iae])
    out[settle > SETTLE_FRACTION * abs(r)] = np.inf
    return out


def step_objectives(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, *,
                    t_final: float, reference: float = 1.0,
                    overshoot: str = "clipped", backend: str | None = None) -> np.ndarray:
    """Exact ``[t_p, M_p, e_IAE]`` of the step responses of a batch of continuous LTI loops.

    The loops ``w' = A w + B r``, ``y = C w + D r`` start from rest and see the step
    ``r(t) = reference`` for ``t >= 0``. On ``[0, t_final]`` (``T_ss`` of the paper):

    * ``t_p`` is the time of the largest value of y (the global maximum, not the
      first peak; the convention of python-control's ``step_info`` and MATLAB's
      ``stepinfo``). It may be ``t_final`` for a response that creeps up.
    * ``M_p = max(0, (max y - r) / r)``, the overshoot as a fraction (not percent);
      ``(max y - r) / r`` with ``overshoot="signed"`` (:mod:`scmpaper.control.overshoot`).
    * ``e_IAE = int_0^t_final |r - y(t)| dt``, eq. (16).

    All three are exact up to round-off and a root tolerance of ``1e-12 t_final``:
    the peak is the largest of ``y(0)``, ``y(t_final)`` and ``y`` at every local
    maximum, found as a root of ``y'`` (a closed-form sum of exponentials); e_IAE is
    the sum of the exact integrals of ``r - y`` between the zero crossings of the error.
    Roots are bracketed on a per-design grid whose step is at most a quarter of the
    half period ``pi / |Im lambda|`` and one time constant ``1 / |Re lambda|`` of each
    mode still alive (a mode dies once its contribution to y and y' is below
    ``1e-8 |r|``); after all modes have died only a few grid intervals remain, so
    the cost per design is independent of ``t_final`` and of the slow modes. Pairs of
    roots closer than the step (tangencies) can be missed; they change the objectives
    only by the height of a bump that the grid does not see.

    Infinite objectives (all three ``+inf``) mark designs that are

    * unstable: ``max Re lambda >= -1e-9 max(1, max |lambda|)``;
    * not settled by ``t_final``: the amplitude of the transient ``y - y_ss`` at
      ``t_final`` exceeds ``0.5 |r|`` (``SETTLE_FRACTION``). The amplitude is the sum
      of ``|c_j| exp(Re lambda_j t_final)`` over the oscillatory modes plus the
      absolute value of the sum of the other modes (real, or turning less than half
      a period on ``[0, t_final]``); for defective ``A`` it is the largest ``|y - y_ss|``
      over the last period of the slowest oscillation. The paper's Fig. 8 design,
      with a slow pole near -0.07 and ``t_final = 20``, passes easily (its transient
      at 20 s is about 5e-3);
    * numerical failures of the transient (overflow): never NaN.

    A row whose eigenvalues LAPACK cannot compute (numpy path) is NaN in every objective: a
    failed evaluation, which :func:`scmpaper.cellmapping.scm.solve` counts (``n_nan``).

    Rows with a nearly defective ``A`` (eigenvector condition number above 1e6) are
    evaluated from the matrix exponential of an augmented matrix instead of the modal
    form: exact too, but much slower.

    Two implementations (``backend``), both on :func:`scmpaper._backend.threads` threads:
    ``"numpy"`` runs the batched array code of this module, in blocks of 8192 rows (numpy
    releases the GIL in its loops); ``"compiled"`` (the default) runs the numba kernel
    :mod:`.exact_kernel` (loops of up to ``S_MAX = 6`` states; larger ones use the numpy
    path). The
    kernel follows the same steps on the same grid and agrees with the numpy path to
    within the root tolerance (on 100,000 designs of Sect. 4.2: t_p within 2e-10 relative,
    e_IAE within 5e-10, M_p within 2e-14; the tests check 1e-9); rows it cannot trust --
    eigenvector condition number above 1e5 -- are handed to the numpy path.

    Parameters
    ----------
    A : ndarray, shape (n, s, s)
        Closed-loop state matrices.
    B : ndarray, shape (n, s)
        Reference input columns.
    C : ndarray, shape (n, s)
        Output rows.
    D : ndarray, shape (n,)
        Feedthrough of the reference.
    t_final : float
        End of the horizon, ``> 0`` (paper: ``T_ss = 20`` s for Sect. 4.2).
    reference : float, optional
        Step height r, finite and non-zero (default 1). By linearity, t_p and M_p are
        those of ``y / r`` (independent of r) and e_IAE scales with ``|r|``.
    overshoot : {"clipped", "signed"}
        Convention of M_p, see :mod:`scmpaper.control.overshoot`.
    backend : {"numpy", "compiled"}, optional
        Implementation; None (default) means
        :func:`scmpaper._backend.default_backend` ("compiled").

    Returns
    -------
    ndarray, shape (n, 3)
        Columns ``[t_p, M_p, e_IAE]``.

    References
    ----------
    Hernández et al. (2013), MOP (15) and eq. (16).
    """
    backend = check_backend(backend)
    A, B, C, D = as_batch(A, B, C, D)
    T = positive(t_final, "t_final")
    r = as_reference(reference)
    check_overshoot(overshoot)
    n = A.shape[0]
    if n == 0:
        return np.empty((0, 3))
    # by linearity the response to r is r times the unit one: t_p and M_p are those of
    # y / r (so a negative step peaks where y is most negative), e_IAE scales with |r|
    out = _compiled_peaks(A, B, C, D, T) if backend == "compiled" else numpy_peaks(A, B, C, D, T)
    out[:, 1] = apply_overshoot(out[:, 1] - 1.0, overshoot)  # from the peak of y / r
    out[:, 2] *= abs(r)
    return out


def numpy_peaks(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                T: float, modal: Callable | None = None) -> np.ndarray:
    """``[t_p, max y, e_IAE]`` for r = 1 by the numpy path, in blocks on the package's threads.

    Parameters
    ----------
    A, B, C, D : ndarray
        A validated batch (see :func:`step_objectives`).
    T : float
        Horizon ``t_final``.
    modal : callable, optional
        ``modal(lam, g, D, T)`` -> ``[t_p, max y, e_IAE]`` of the rows in modal form; the
        numpy code by default, the compiled kernel for loops above its order.

    Returns
    -------
    ndarray, shape (n, 3)
        The peak value ``max y`` in the middle column, not the overshoot.
    """
    out = np.empty((A.shape[0], 3))

    def run(b: slice) -> None:
        out[b] = _block_objectives(A[b], B[b], C[b], D[b], T, 1.0, modal)

    run_blocks(run, A.shape[0], _BLOCK)
    return out


def _compiled_peaks(A, B, C, D, T: float) -> np.ndarray:
    """``[t_p, max y, e_IAE]`` for r = 1 by the compiled kernels; what they hand over by numpy.

    Loops up to the kernel's order: poles and modes from the characteristic polynomial
    (:mod:`.modal_kernel`), one kernel call per block; larger ones: LAPACK's modes (the numpy
    path's) and the compiled walk (:func:`_compiled_modal`).
    """
    from ..._backend import scratch
    from . import exact_kernel as kx  # numba is imported on first use only
    from . import modal_kernel as km

    n, s = A.shape[:2]
    if s > km.S_MAX:
        return numpy_peaks(A, B, C, D, T, _compiled_modal)
    # writeable C arrays: numba compiles (and caches) one version per layout
    A, B, C, D = (np.require(M, float, ["C", "W"]) for M in (A, B, C, D))
    out = np.empty((n, 3))
    status = np.zeros(n, dtype=np.int8)

    def run(b: slice) -> None:
        ws, N, md, _ = scratch(("modes", s), lambda: km.workspace(s))
        kx.step_kernel(A[b], B[b], C[b], D[b], T, out[b], status[b], ws, N, md,
                       *scratch(("exact", s), lambda: kx.workspace(s)))

    run_blocks(run, n)
    rest = np.flatnonzero(status != kx.DONE)
    if rest.size:
        out[rest] = numpy_peaks(A[rest], B[rest], C[rest], D[rest], T)
    return out


def _compiled_modal(lam: np.ndarray, g: np.ndarray, D: np.ndarray, T: float) -> np.ndarray:
    """The compiled walk on modes from LAPACK: ``[t_p, max y, e_IAE]`` (k, 3), r = 1."""
    from ..._backend import scratch
    from . import exact_kernel as kx
    from . import modal_kernel as km

    k, s = lam.shape
    out = np.empty((k, 3))
    status = np.zeros(k, dtype=np.int8)
    parts = [np.ascontiguousarray(x) for x in (lam.real, lam.imag, g.real, g.imag)]
    md = scratch(("lapack modes", s), lambda: np.zeros((km.MD_ROWS, s)))
    kx.modes_kernel(*parts, np.ascontiguousarray(D, dtype=float), T, out, status, md,
                    *scratch(("exact", s), lambda: kx.workspace(s)))
    rest = np.flatnonzero(status != kx.DONE)
    if rest.size:
        out[rest] = _modal_objectives(lam[rest], g[rest], D[rest], T, 1.0)
    return out


def _block_objectives(A, B, C, D, T: float, r: float, modal=None) -> np.ndarray:
    """``[t_p, max y, e_IAE]`` of one block of validated rows (numpy path).

    ``modal(lam, g, D, T)`` (r = 1) replaces the numpy code of the rows in modal form.
    """
    out = np.full((A.shape[0], 3), np.inf)
    lam, g, trusted = modal_decomposition(A, B, C)
    stable = stable_poles(lam)
    with np.errstate(all="ignore"):
        rows = np.flatnonzero(stable & trusted)
        if rows.size:
            out[rows] = (_modal_objectives(lam[rows], g[rows], D[rows], T, r) if modal is None
                         else modal(lam[rows], g[rows], D[rows], T))
        rows = np.flatnonzero(stable & ~trusted)
        if rows.size:
            out[rows] = _expm_objectives(A[rows], B[rows], C[rows], D[rows], lam[rows], T, r)
    out[~np.all(np.isfinite(out), axis=1)] = np.inf
    out[~np.all(np.isfinite(lam), axis=1)] = np.nan  # the eigenproblem failed: no verdict
    return out


def warm_up() -> None:
    """Compile (or load from the cache) the compiled path of :func:`step_objectives`."""
    A = np.array([[[0.0, 1.0], [-4.0, -2.0]]] * 2)
    B = np.array([[0.0, 4.0]] * 2)
    C = np.array([[1.0, 0.0]] * 2)
    step_objectives(A, B, C, np.zeros(2), t_final=10.0, backend="compiled")
