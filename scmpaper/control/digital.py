"""Digital control of a plant with input delay: discretisation and sampled step responses.

The discrete half of Sect. 4.1 of Hernández et al. (2013):

* :func:`zoh` discretises ``x' = A x + B u`` with a zero-order hold;
* :func:`delay_samples` and :func:`input_delay_extension` turn an input delay
  of N whole samples into the exact shift register of past controls (19)-(20);
* :func:`step_response` and :func:`step_objectives` compute the sampled unit
  step response of a batch of discrete closed loops and the objectives
  ``[t_p, M_p, e_IAE]`` of (15)-(16) from it.

Conventions
-----------
A batch of n discrete closed loops is ``w(k+1) = A w(k) + B r``, ``out(k) = C w(k)``
with A (n, S, S), B (n, S), C (n, S); the first axis runs over designs.
Responses start from rest, ``w(0) = 0``, with a unit step ``r(k) = 1`` for k >= 0,
and are sampled at k = 0..n_steps.

Why doubling and not eigenvalues: the closed loop of an LQR with input delay has
a defective eigenvalue at 0 (the shift register is a Jordan block), so an
eigendecomposition is ill conditioned. The Markov parameters ``C A^i B`` are
built instead by repeated doubling, ``log2(n_steps)`` rounds of batched
matrix products, with no Python loop over time steps.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .._checks import positive
from .overshoot import apply as apply_overshoot
from .overshoot import check as check_overshoot

#: Relative tolerance for ``tau / dt`` to count as a whole number of samples.
DELAY_RTOL = 1e-9
#: Loops with spectral radius >= 1 - STABILITY_TOL count as unstable.
STABILITY_TOL = 1e-9
#: Default "settled" band: |r - y(k)| <= SETTLE_TOL |r| over the last SETTLE_FRACTION
#: of the horizon.
SETTLE_TOL = 0.02
SETTLE_FRACTION = 0.1
#: Samples within PEAK_TOL |r| of the largest one count as ties for t_p.
PEAK_TOL = 1e-9
#: Designs per block in the batched computations (a cache-sized working set).
BLOCK = 512


def delay_samples(tau: float, dt: float) -> int:
    """Number of samples N = tau / dt of an input delay.

    Parameters
    ----------
    tau : float
        Delay in seconds, finite and >= 0.
    dt : float
        Sample time in seconds, finite and > 0.

    Returns
    -------
    int
        N, with ``abs(tau / dt - N) <= DELAY_RTOL * max(1, N)``.

    Raises
    ------
    ValueError
        If tau is negative or not finite, dt is not positive, or tau is not a
        whole number of samples (the exact extension (19)-(20) needs one).

    References
    ----------
    Hernández et al. (2013), Sect. 4.1: tau = 0.5 s, dt = 0.05 s, N = 10.
    """
    tau_f = float(tau)
    if not np.isfinite(tau_f) or tau_f < 0:
        raise ValueError(f"tau must be finite and >= 0; got {tau!r}")
    dt_f = positive(dt, "dt")
    ratio = tau_f / dt_f
    n = round(ratio)
    if abs(ratio - n) > DELAY_RTOL * max(1.0, abs(ratio)):
        raise ValueError(f"tau must be a whole number of samples dt: tau={tau!r}, dt={dt!r} "
                         f"gives tau/dt={ratio!r}")
    return int(n)


def _as_matrix(M: np.ndarray, name: str, rows: int | None = None) -> np.ndarray:
    """Return M as a finite 2-D float array (a 1-D array becomes a column)."""
    arr = np.asarray(M, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array; got shape {arr.shape}")
    if rows is not None and arr.shape[0] != rows:
        raise ValueError(f"{name} must have {rows} rows; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation of ``x' = A x + B u``.

    ``x(k+1) = Phi x(k) + Gamma u(k)`` with ``Phi = e^{A dt}`` and
    ``Gamma = int_0^dt e^{A s} ds B``, both read off the exponential of the
    block matrix ``[[A, B], [0, 0]] dt`` (exact also for singular A).

    Parameters
    ----------
    A : ndarray, shape (s, s)
    B : ndarray, shape (s, m) (a 1-D array is taken as one column)
    dt : float
        Sample time, > 0.

    Returns
    -------
    Phi : ndarray, shape (s, s)
    Gamma : ndarray, shape (s, m)
    """
    A = _as_matrix(A, "A")
    s = A.shape[0]
    if A.shape != (s, s):
        raise ValueError(f"A must be square; got shape {A.shape}")
    B = _as_matrix(B, "B", rows=s)
    dt = positive(dt, "dt")
    m = B.shape[1]
    M = np.zeros((s + m, s + m))
    M[:s, :s] = A
    M[:s, s:] = B
    eM = scipy.linalg.expm(M * dt)
    return eM[:s, :s], eM[:s, s:]


def input_delay_extension(Phi: np.ndarray, Gamma: np.ndarray, E: np.ndarray | None,
                          n_delay: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact extended state (19)-(20) of a discrete plant with an input delay of N samples.

    The plant ``x(k+1) = Phi x(k) + Gamma u(k-N) + E r(k)`` becomes the delay-free
    ``z(k+1) = Az z(k) + Bz u(k) + Ez r(k)`` in the state

    ``z(k) = [x(k), u(k-N), u(k-N+1), ..., u(k-1)]``,

    where the past controls form a shift register and the new control u(k)
    enters its last slot. For N = 0, ``z = x`` and ``(Az, Bz, Ez) = (Phi, Gamma, E)``.

    Parameters
    ----------
    Phi : ndarray, shape (s, s)
    Gamma : ndarray, shape (s, m)
        Delayed-input matrix (m = 1 in the paper).
    E : ndarray, shape (s, p), or None
        Reference-input matrix; None means no reference input (p = 1, zero).
    n_delay : int
        N >= 0, the delay in samples (see :func:`delay_samples`).

    Returns
    -------
    Az : ndarray, shape (s + m N, s + m N)
    Bz : ndarray, shape (s + m N, m)
    Ez : ndarray, shape (s + m N, p)

    References
    ----------
    Hernández et al. (2013), eqs. (19)-(20).
    """
    Phi = _as_matrix(Phi, "Phi")
    s = Phi.shape[0]
    if Phi.shape != (s, s):
        raise ValueError(f"Phi must be square; got shape {Phi.shape}")
    Gamma = _as_matrix(Gamma, "Gamma", rows=s)
    E = np.zeros((s, 1)) if E is None else _as_matrix(E, "E", rows=s)
    nd = float(n_delay)
    if not np.isfinite(nd) or nd != round(nd) or nd < 0:
        raise ValueError(f"n_delay must be a whole number >= 0; got {n_delay!r}")
    N, m = int(round(nd)), Gamma.shape[1]
    if N == 0:
        return Phi.copy(), Gamma.copy(), E.copy()
    S = s + m * N
    Az = np.zeros((S, S))
    Az[:s, :s] = Phi
    Az[:s, s:s + m] = Gamma  # the oldest control u(k-N) drives the plant
    # shift register: slot j+1 moves to slot j
    Az[s:S - m, s + m:] = np.eye(m * (N - 1))
    Bz = np.zeros((S, m))
    Bz[S - m:, :] = np.eye(m)  # the new control u(k) enters the last slot
    Ez = np.zeros((S, E.shape[1]))
    Ez[:s] = E
    return Az, Bz, Ez


def _as_loops(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, ...]:
    """Validate a batch of discrete loops: A (n, S, S), B (n, S), C (n, S), all finite."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    if A.ndim != 3 or A.shape[1] != A.shape[2]:
        raise ValueError(f"A must have shape (n, S, S); got {A.shape}")
    n, S = A.shape[:2]
    for name, M in (("B", B), ("C", C)):
        if M.shape != (n, S):
            raise ValueError(f"{name} must have shape (n, S) = {(n, S)} to match A; got {M.shape}")
    for name, M in (("A", A), ("B", B), ("C", C)):
        if not np.all(np.isfinite(M)):
            raise ValueError(f"{name} must be finite")
    return A, B, C


def _steps(n_steps: int) -> int:
    v = float(n_steps)
    if not np.isfinite(v) or v != round(v) or v < 0:
        raise ValueError(f"n_steps must be a whole number >= 0; got {n_steps!r}")
    return int(round(v))


def _markov(A: np.ndarray, B: np.ndarray, C: np.ndarray,
            n_terms: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Markov parameters ``h(i) = C A^i B`` for i < n_terms, by doubling.

    Meet in the middle: with a block length b (a power of two near
    sqrt(n_terms)), ``h(a b + j) = (C A^(a b)) (A^j B)``. The right factors
    ``V[:, j] = A^j B`` (j < b) double as ``V[:, L + j] = A^L V[:, j]``, the left
    ones ``W[:, a] = C A^(a b)`` as ``W[:, L + a] = W[:, a] A^(L b)``, squaring
    the power of A in between; about log2(n_terms) squarings and
    2 sqrt(n_terms) vector products in all, then one small product W V'.

    Returns h (n, n_terms), the highest power ``A^L`` formed and its exponent
    L >= n_terms / 2 (for the stability certificate). Unstable loops may
    overflow to inf or NaN; callers mask them.
    """
    n, S = B.shape
    b = 1 << max(0, round(0.5 * np.log2(max(n_terms, 1))))
    n_blocks = -(-n_terms // b)
    with np.errstate(over="ignore", invalid="ignore"):
        V = B[:, None, :]  # rows A^j B
        P, L = A, 1  # P = A^L
        while L < b:
            V = np.concatenate([V, V @ np.swapaxes(P, 1, 2)], axis=1)
            P, L = P @ P, 2 * L
        W = C[:, None, :]  # rows C A^(a b)
        La = 1
        while La < n_blocks:
            need = min(La, n_blocks - La)
            W = np.concatenate([W, W[:, :need] @ P], axis=1)
            La *= 2
            if La < n_blocks:
                P, L = P @ P, 2 * L
        h = (W @ np.swapaxes(V, 1, 2)).reshape(n, -1)[:, :n_terms]
    return h, P, L


def step_response(A: np.ndarray, B: np.ndarray, C: np.ndarray, n_steps: int) -> np.ndarray:
    """Sampled unit step response of a batch of discrete loops.

    ``w(k+1) = A w(k) + B r``, ``out(k) = C w(k)``, ``w(0) = 0``, ``r = 1``, so
    ``out(k) = sum_{i<k} C A^i B``. The Markov parameters come from
    ``ceil(log2(n_steps))`` doubling rounds of batched matrix products (no loop
    over time steps, no eigendecomposition), then a cumulative sum.

    Parameters
    ----------
    A : ndarray, shape (n, S, S)
    B, C : ndarray, shape (n, S)
    n_steps : int
        Horizon, >= 0.

    Returns
    -------
    ndarray, shape (n, n_steps + 1)
        ``out(k)`` for k = 0..n_steps. Unstable loops may hold inf or NaN.
    """
    A, B, C = _as_loops(A, B, C)
    n_steps = _steps(n_steps)
    n = A.shape[0]
    out = np.zeros((n, n_steps + 1))
    if n == 0 or n_steps == 0:
        return out
    with np.errstate(over="ignore", invalid="ignore"):
        for i in range(0, n, BLOCK):
            j = min(n, i + BLOCK)
            h, _, _ = _markov(A[i:j], B[i:j], C[i:j], n_steps)
            np.cumsum(h, axis=1, out=out[i:j, 1:])
    return out


def stable_poles(lam: np.ndarray, tol: float = STABILITY_TOL) -> np.ndarray:
    """Rows of eigenvalues ``lam`` (n, s) of a stable discrete loop: spectral radius < 1 - tol.

    Parameters
    ----------
    lam : ndarray of complex, shape (n, s)
        Closed-loop eigenvalues, one row per design.
    tol : float
        Stability margin: a row is stable when every ``|lam| < 1 - tol``.

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    lam = np.asarray(lam)
    if lam.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    return np.abs(lam).max(axis=1) < 1.0 - tol


def _stable(A: np.ndarray, P: np.ndarray, L: int, tol: float) -> np.ndarray:
    """Rows with spectral radius < 1 - tol.

    Cheap certificate first: ``rho(A) <= ||A^L||_F^(1/L)`` for any L, and A^L is
    a by-product of the doubling. Rows it cannot certify get exact eigenvalues.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        norm = np.sqrt(np.einsum("nij,nij->n", P, P))
        ok = np.isfinite(norm) & (norm < (1.0 - tol) ** L)
    rest = np.flatnonzero(~ok)
    if rest.size:
        ok[rest] = stable_poles(np.linalg.eigvals(A[rest]), tol)
    return ok


def step_objectives(A: np.ndarray, B: np.ndarray, C: np.ndarray, *, dt: float, n_steps: int,
                    reference: float = 1.0, settle_tol: float = SETTLE_TOL,
                    settle_fraction: float = SETTLE_FRACTION,
                    stability_tol: float = STABILITY_TOL,
                    overshoot: str = "clipped") -> np.ndarray:
    """Objectives ``[t_p, M_p, e_IAE]`` (15)-(16) of the sampled step responses of a batch.

    The loops are driven by the step ``r(k) = reference`` from rest, so the
    output is ``y(k) = reference * out(k)`` with ``out`` from :func:`step_response`,
    at ``t = k dt``, k = 0..n_steps (``T_ss = n_steps dt``).

    * ``t_p = dt * argmax_k y(k)``: time of the largest sample on the horizon,
      as in python-control's ``step_info``; samples within ``PEAK_TOL |r|``
      (1e-9) of the largest count as ties and the first of them is taken, so
      that a response settled to round-off does not let rounding choose t_p.
      For a negative reference, the largest ``y / r``.
    * ``M_p = max(0, (max_k y(k) - r) / r)``: overshoot as a fraction (the paper
      prints percent); for a negative reference, ``max(0, max_k y(k) / r - 1)``. With
      ``overshoot="signed"`` the clip at 0 is left out (:mod:`scmpaper.control.overshoot`).
    * ``e_IAE``: the trapezoid rule over the samples,
      ``dt * (sum_k |r - y(k)| - (|r - y(0)| + |r - y(n_steps)|) / 2)``. The
      output of a ZOH-driven plant is continuous (not piecewise constant)
      between samples, and the trapezoid is exact for a piecewise linear one;
      its error is O(dt^2) per sample away from sign changes of r - y.

    Loops that are unstable (spectral radius >= 1 - stability_tol) or not
    settled (``|r - y(k)| > settle_tol |r|`` for some k in the last
    ``settle_fraction`` of the horizon) get ``+inf`` in every objective; the
    result never holds NaN.

    Parameters
    ----------
    A : ndarray, shape (n, S, S)
    B, C : ndarray, shape (n, S)
    dt : float
        Sample time, > 0.
    n_steps : int
        Horizon in samples, >= 1.
    reference : float
        Step height r, finite and non-zero.
    settle_tol, settle_fraction : float
        The "settled" criterion above (defaults 0.02 and 0.1).
    stability_tol : float
        Margin of the stability test.
    overshoot : {"clipped", "signed"}
        Convention of M_p, see :mod:`scmpaper.control.overshoot`.

    Returns
    -------
    ndarray, shape (n, 3)
        Columns t_p (s), M_p (fraction), e_IAE (s).

    References
    ----------
    Hernández et al. (2013), eqs. (15)-(16).
    """
    A, B, C = _as_loops(A, B, C)
    dt = positive(dt, "dt")
    n_steps = _steps(n_steps)
    if n_steps < 1:
        raise ValueError(f"n_steps must be >= 1; got {n_steps!r}")
    r = float(reference)
    if not np.isfinite(r) or r == 0:
        raise ValueError(f"reference must be finite and non-zero; got {reference!r}")
    settle_tol = positive(settle_tol, "settle_tol", allow_zero=True)
    settle_fraction = positive(settle_fraction, "settle_fraction")
    if settle_fraction > 1:
        raise ValueError(f"settle_fraction must be in (0, 1]; got {settle_fraction!r}")
    stability_tol = positive(stability_tol, "stability_tol", allow_zero=True)
    check_overshoot(overshoot)
    n = A.shape[0]
    F = np.full((n, 3), np.inf)
    # blocks keep the working set in cache: fresh multi-megabyte temporaries
    # cost more in page faults than the arithmetic on them
    for i in range(0, n, BLOCK):
        j = min(n, i + BLOCK)
        F[i:j] = _block_objectives(A[i:j], B[i:j], C[i:j], dt, n_steps, settle_tol,
                                   settle_fraction, stability_tol)
    F[:, 1] = apply_overshoot(F[:, 1], overshoot)
    F[:, 2] *= abs(r)
    return F


def _block_objectives(A, B, C, dt, n_steps, settle_tol, settle_fraction,
                      stability_tol) -> np.ndarray:
    """:func:`step_objectives` of one block of loops, for a unit reference."""
    n = A.shape[0]
    F = np.full((n, 3), np.inf)
    h, P, L = _markov(A, B, C, n_steps)
    ok = _stable(A, P, L, stability_tol)
    out = np.zeros((n, n_steps + 1))
    out[ok, 1:] = np.cumsum(h[ok], axis=1)  # out = y / r on the stable rows
    err = np.abs(1.0 - out)  # |r - y| / |r|
    tail = max(1, int(np.ceil(settle_fraction * n_steps)))
    ok &= err[:, -tail:].max(axis=1) <= settle_tol
    if not ok.any():
        return F
    out, err = out[ok], err[ok]
    peak = out.max(axis=1)
    # first sample within PEAK_TOL of the maximum: a plateau (a response
    # settled to round-off) must not let rounding pick t_p
    k_peak = np.argmax(out >= (peak - PEAK_TOL)[:, None], axis=1)
    F[ok, 0] = dt * k_peak
    F[ok, 1] = peak - 1.0  # signed overshoot
    F[ok, 2] = dt * (err.sum(axis=1) - 0.5 * (err[:, 0] + err[:, -1]))
    return F


__all__ = ["delay_samples", "input_delay_extension", "step_objectives", "step_response", "zoh"]
