"""Batched discrete-time LQR: the DARE by structured doubling, and the gains.

For ``z(k+1) = A z(k) + B u(k)`` and the cost (21)

``J = 1/2 sum_k z(k)' Q z(k) + u(k)' R u(k)``

the optimal control is ``u(k) = -K z(k)`` with ``K = (R + B' P B)^{-1} B' P A`` and
P the stabilising solution of the discrete algebraic Riccati equation (DARE)

``P = A' P A - A' P B (R + B' P B)^{-1} B' P A + Q``.

The factor 1/2 in (21) scales J but not its minimiser, so K does not see it.

The DARE is solved for a whole batch of weights at once by the structured
doubling algorithm (SDA) of Chu, Fan and Lin (2005): with ``G = B R^{-1} B'``,

``A_{j+1} = A_j (I + G_j H_j)^{-1} A_j``,
``G_{j+1} = G_j + A_j (I + G_j H_j)^{-1} G_j A_j'``,
``H_{j+1} = H_j + A_j' H_j (I + G_j H_j)^{-1} A_j``,

starting from ``(A, G, Q)``. H_j converges quadratically to P (the error
falls like ``rho(A - B K)^(2^(j+1))``). Unlike Schur or sign-function methods
on the symplectic pencil it never inverts A, which matters here: the shift
register of the delayed input (19)-(20) makes A singular. ``I + G_j H_j`` is
always invertible because G_j and H_j are symmetric positive semidefinite.

For the input-delay structure (19)-(20) with Q on the plant states only,
:func:`dlqr` by default skips the shift register altogether: the gain is the
delay-free LQR gain applied to the predicted state ``x(k+N)`` (exact; see
:func:`input_delay_slots`), a 2 x 2 DARE in Sect. 4.1 instead of a 12 x 12 one.

References
----------
Hernández et al. (2013), eq. (21).
E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling algorithm
for continuous-time algebraic Riccati equations", Linear Algebra Appl. 396
(2005) 55-80; and W.-W. Lin, S.-F. Xu, SIAM J. Matrix Anal. Appl. 28 (2006)
26-39 for the discrete-time convergence theory.
"""

from __future__ import annotations

import numpy as np

#: Relative tolerance for symmetry and semidefiniteness of Q and R.
SYMMETRY_RTOL = 1e-10
#: Matrix entries per block of the doubling iterations (a cache-sized working set):
#: blocks of BLOCK_ENTRIES // S**2 designs.
BLOCK_ENTRIES = 1 << 16


def _batched(M: np.ndarray, name: str, shape: str) -> np.ndarray:
    """M as a finite float array of 3 dims (a shared 2-D matrix gets a batch axis of 1)."""
    arr = np.asarray(M, dtype=float)
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3:
        raise ValueError(f"{name} must have shape {shape} or (n, {shape[1:-1]}); "
                         f"got shape {np.shape(M)}")
    # one sum is a cheap finiteness test; only its overflow needs the full check
    with np.errstate(over="ignore", invalid="ignore"):
        total = arr.sum()
    if not np.isfinite(total) and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _check_weight(M: np.ndarray, name: str, *, definite: bool) -> None:
    """Check a batch of weights is symmetric and positive (semi)definite, naming `name`.

    Diagonal weights (the paper's) are checked on the diagonal alone; others by
    their symmetric part's smallest eigenvalue, with a relative slack for PSD.
    """
    if M.shape[0] == 0:
        return
    d = np.diagonal(M, axis1=1, axis2=2)
    if np.count_nonzero(M) != np.count_nonzero(d):  # not diagonal
        scale = np.maximum(1.0, np.abs(M).max(axis=(1, 2)))
        asym = np.abs(M - np.swapaxes(M, 1, 2)).max(axis=(1, 2))
        bad = np.flatnonzero(asym > SYMMETRY_RTOL * scale)
        if bad.size:
            raise ValueError(f"{name} must be symmetric; rows {bad[:5].tolist()} are not")
        low = np.linalg.eigvalsh(M)[:, 0]
    else:
        low = d.min(axis=1)
        scale = np.maximum(1.0, np.abs(d).max(axis=1))
    bad = np.flatnonzero(~(low > 0) if definite else low < -SYMMETRY_RTOL * scale)
    if bad.size:
        what = "positive definite" if definite else "positive semidefinite"
        raise ValueError(f"{name} must be symmetric {what}; rows {bad[:5].tolist()} are not")


def _validate(A, B, Q, R):
    """Check shapes and weights; return float arrays with a (possibly size-1) batch axis."""
    A = _batched(A, "A", "(S, S)")
    B = _batched(B, "B", "(S, m)")
    Q = _batched(Q, "Q", "(S, S)")
    R = _batched(R, "R", "(m, m)")
    S = A.shape[1]
    if A.shape[2] != S:
        raise ValueError(f"A must be square; got shape {A.shape[1:]}")
    m = B.shape[2]
    if B.shape[1] != S:
        raise ValueError(f"B must have {S} rows to match A; got shape {B.shape[1:]}")
    if Q.shape[1:] != (S, S):
        raise ValueError(f"Q must have shape (n, {S}, {S}) to match A; got {Q.shape}")
    if R.shape[1:] != (m, m):
        raise ValueError(f"R must have shape (n, {m}, {m}) to match B; got {R.shape}")
    sizes = {M.shape[0] for M in (A, B, Q, R) if M.shape[0] != 1}
    if len(sizes) > 1:
        raise ValueError(f"A, B, Q and R must share the batch size n; got sizes "
                         f"{[M.shape[0] for M in (A, B, Q, R)]}")
    _check_weight(Q, "Q", definite=False)
    _check_weight(R, "R", definite=True)
    n = sizes.pop() if sizes else 1
    return A, B, Q, R, n


def _sda(A: np.ndarray, G: np.ndarray, H: np.ndarray, rtol: float,
         max_iter: int) -> tuple[np.ndarray, np.ndarray]:
    """SDA iterations on a batch; returns (P, converged). Converged rows leave the batch."""
    n, S = H.shape[:2]
    P = np.full((n, S, S), np.nan)
    done = np.zeros(n, dtype=bool)
    active = np.arange(n)
    A = np.broadcast_to(A, (n, S, S))
    eye = np.eye(S)
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(max_iter):
            W = eye + G @ H
            X = _solve(W, np.concatenate([A, G], axis=2))
            AX = A @ X
            At = np.swapaxes(A, 1, 2)
            G = G + AX[:, :, S:] @ At
            dH = At @ (H @ X[:, :, :S])
            H = H + dH
            A = AX[:, :, :S]
            G = 0.5 * (G + np.swapaxes(G, 1, 2))
            H = 0.5 * (H + np.swapaxes(H, 1, 2))
            size = np.sqrt(np.einsum("nij,nij->n", H, H))
            step = np.sqrt(np.einsum("nij,nij->n", dH, dH))
            finite = np.isfinite(size) & np.isfinite(step)
            conv = finite & (step <= rtol * size)
            if conv.any():
                P[active[conv]] = H[conv]
                done[active[conv]] = True
            keep = finite & ~conv
            if not keep.any():
                break
            if not keep.all():
                active, A, G, H = active[keep], A[keep], G[keep], H[keep]
    return P, done


def _solve(W: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Batched ``W^{-1} Y``; NaN rows instead of an error where W is singular."""
    try:
        return np.linalg.solve(W, Y)
    except np.linalg.LinAlgError:  # only after a row diverged: go row by row
        X = np.full(Y.shape, np.nan)
        for i in range(W.shape[0]):
            try:
                X[i] = np.linalg.solve(W[i], Y[i])
            except np.linalg.LinAlgError:
                pass
        return X


def _rows(M: np.ndarray, i: int, j: int) -> np.ndarray:
    """Rows i:j of a batched argument; a shared one (batch axis 1) as it is."""
    return M if M.shape[0] == 1 else M[i:j]


def _riccati(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, n: int,
             rtol: float, max_iter: int, on_fail: str) -> np.ndarray:
    """SDA on validated, batch-axis arrays, block by block; see :func:`solve_dare`."""
    S = B.shape[1]
    P = np.empty((n, S, S))
    done = np.empty(n, dtype=bool)
    # blocks keep the working set in cache (fresh large temporaries page-fault)
    block = max(1, BLOCK_ENTRIES // S**2)
    for i in range(0, n, block):
        j = min(n, i + block)
        Ab, Bb, Rb = _rows(A, i, j), _rows(B, i, j), _rows(R, i, j)
        G = Bb @ np.linalg.solve(Rb, np.swapaxes(Bb, 1, 2))  # B R^-1 B'
        G = np.broadcast_to(0.5 * (G + np.swapaxes(G, 1, 2)), (j - i, S, S))
        H = np.broadcast_to(_rows(Q, i, j), (j - i, S, S))
        P[i:j], done[i:j] = _sda(Ab, G, H, rtol, max_iter)
    if on_fail == "raise" and not done.all():
        bad = np.flatnonzero(~done)
        raise np.linalg.LinAlgError(
            f"DARE did not converge in {max_iter} doubling steps for rows "
            f"{bad[:5].tolist()} ({bad.size} in all): no stabilising solution?")
    return P


def _check_options(rtol: float, max_iter: int, on_fail: str) -> None:
    if on_fail not in ("raise", "nan"):
        raise ValueError(f"on_fail must be 'raise' or 'nan'; got {on_fail!r}")
    if not (np.isfinite(rtol) and 0 < rtol < 1):
        raise ValueError(f"rtol must be in (0, 1); got {rtol!r}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise ValueError(f"max_iter must be a whole number >= 1; got {max_iter!r}")


def solve_dare(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, *,
               rtol: float = 1e-14, max_iter: int = 64, on_fail: str = "raise") -> np.ndarray:
    """Stabilising solutions of a batch of discrete algebraic Riccati equations.

    ``P = A' P A - A' P B (R + B' P B)^{-1} B' P A + Q`` for each design, by the
    structured doubling algorithm (see the module docstring); A is never inverted.

    Parameters
    ----------
    A : ndarray, shape (S, S) or (n, S, S)
        Shared or batched state matrix.
    B : ndarray, shape (S, m) or (n, S, m)
        Shared or batched input matrix.
    Q : ndarray, shape (n, S, S)
        Symmetric positive semidefinite state weights (a 2-D array is one shared weight).
    R : ndarray, shape (n, m, m)
        Symmetric positive definite input weights.
    rtol : float
        Convergence test ``||H_{j+1} - H_j||_F <= rtol ||H_{j+1}||_F``.
    max_iter : int
        Doubling steps; 64 resolves closed-loop spectral radii up to 1 - 1e-17.
    on_fail : {"raise", "nan"}
        What to do with rows that do not converge (no stabilising solution, e.g.
        (A, B) not stabilisable or (Q, A) with unobservable modes on the unit circle):
        raise ``numpy.linalg.LinAlgError`` naming them, or return NaN in those rows.

    Returns
    -------
    ndarray, shape (n, S, S)
        n is the common batch size (1 if every argument is 2-D).

    Raises
    ------
    ValueError
        For wrong shapes, non-finite input, Q not symmetric PSD or R not
        symmetric positive definite (before any iteration).
    numpy.linalg.LinAlgError
        For rows that did not converge, if ``on_fail="raise"``.
    """
    _check_options(rtol, max_iter, on_fail)
    A, B, Q, R, n = _validate(A, B, Q, R)
    if n == 0:
        return np.empty((0,) + A.shape[1:])
    return _riccati(A, B, Q, R, n, rtol, max_iter, on_fail)


def lqr_gain(A: np.ndarray, B: np.ndarray, P: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``K = (R + B' P B)^{-1} B' P A`` for a batch; shapes as in :func:`dlqr`, P (n, S, S).

    Parameters
    ----------
    A : ndarray, shape (S, S) or (n, S, S)
        Shared or batched state matrix.
    B : ndarray, shape (S, m) or (n, S, m)
        Shared or batched input matrix.
    P : ndarray, shape (n, S, S)
        Solutions of the DARE, e.g. from :func:`solve_dare`.
    R : ndarray, shape (n, m, m)
        Input weights.

    Returns
    -------
    ndarray, shape (n, m, S)
        The gains of ``u(k) = -K z(k)``; no checks are made.
    """
    A, B, P, R = (np.asarray(M, dtype=float) for M in (A, B, P, R))
    BtP = np.swapaxes(B, -1, -2) @ P
    return np.linalg.solve(R + BtP @ B, BtP @ A)


def input_delay_slots(A: np.ndarray, B: np.ndarray, Q: np.ndarray) -> int:
    """Number N of trailing input-delay slots of a shared (A, B) that the LQR can deflate.

    Detects, exactly, the structure of :func:`scmpaper.control.digital.input_delay_extension`:
    ``z = [x, u(k-N), ..., u(k-1)]`` (each slot m wide, x of size s = S - m N),

    ``A = [[Phi, Gamma, 0], [0, 0, I], [0, 0, 0]]``, ``B = [0; 0; I]``,

    with Q zero outside its leading s x s block. Returns 0 if there is none,
    if A or B is batched, or if Q weights the past controls.

    Parameters
    ----------
    A : ndarray, shape (S, S) or (1, S, S)
        State matrix shared by the batch; a batch of several matrices gives 0.
    B : ndarray, shape (S, m) or (1, S, m)
        Input matrix shared by the batch.
    Q : ndarray, shape (S, S) or (n, S, S)
        State weights (shared or batched).

    Returns
    -------
    int
        The largest N >= 1 with that structure, or 0.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    Q = np.asarray(Q, dtype=float)
    if A.ndim == 3:
        A = A[0] if A.shape[0] == 1 else None
    if B.ndim == 3:
        B = B[0] if B.shape[0] == 1 else None
    if A is None or B is None or Q.ndim not in (2, 3):
        return 0
    S, m = B.shape
    Qb = Q.reshape((-1,) + Q.shape[-2:])
    for N in range((S - 1) // m, 0, -1):
        s = S - m * N
        shift = np.eye(m * N, k=m)
        expected_B = np.zeros((S, m))
        expected_B[S - m:] = np.eye(m)
        if (np.array_equal(B, expected_B) and np.array_equal(A[s:, s:], shift)
                and not A[s:, :s].any() and not A[:s, s + m:].any()
                and not Qb[:, s:, :].any() and not Qb[:, :, s:].any()):
            return N
    return 0


def _dlqr_delay(A, B, Q, R, n, N, rtol, max_iter, on_fail) -> np.ndarray:
    """Gains of an input-delay system from the delay-free DARE (a predictor).

    With ``x(k+1) = Phi x(k) + Gamma u(k-N)`` and the cost on x and u only, the
    states ``xi(k) = x(k+N)`` obey ``xi(k+1) = Phi xi(k) + Gamma u(k)`` and carry
    the whole controllable cost, so ``u(k) = -K0 xi(k)`` with K0 the LQR gain of
    ``(Phi, Gamma, Qx, R)``, and ``xi(k) = Phi^N x(k) + sum_i Phi^(N-1-i) Gamma u(k-N+i)``
    is the prediction from z(k). Hence ``K = K0 [Phi^N, Phi^(N-1) Gamma, ..., Gamma]``,
    exact, from an s x s DARE instead of an (s + m N) x (s + m N) one.
    """
    S, m = B.shape[1:]
    s = S - m * N
    Phi, Gam = A[:, :s, :s], A[:, :s, s:s + m]
    Qx = Q[:, :s, :s]
    P0 = _riccati(Phi, Gam, Qx, R, n, rtol, max_iter, on_fail)
    K0 = lqr_gain(Phi, Gam, P0, R)  # (n, m, s)
    M = np.empty((s, S))
    blk = Gam[0]
    for i in range(N - 1, -1, -1):  # the slot of u(k-N+i) gets Phi^(N-1-i) Gamma
        M[:, s + m * i:s + m * (i + 1)] = blk
        blk = Phi[0] @ blk
    M[:, :s] = np.linalg.matrix_power(Phi[0], N)
    return K0 @ M


#: The doubling iteration's defaults (the compiled Sect. 4.1 kernel uses the same).
RTOL, MAX_ITER = 1e-14, 64


def dlqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, *,
         method: str = "auto", rtol: float = RTOL, max_iter: int = MAX_ITER,
         on_fail: str = "raise") -> np.ndarray:
    """Discrete LQR gains of a batch of weights, ``u(k) = -K z(k)``.

    Minimises (21) ``1/2 sum_k z' Q z + u' R u`` subject to ``z(k+1) = A z + B u``;
    ``K = (R + B' P B)^{-1} B' P A`` with P from :func:`solve_dare`.

    Parameters
    ----------
    A : ndarray, shape (S, S) or (n, S, S)
    B : ndarray, shape (S, m) or (n, S, m)
    Q : ndarray, shape (n, S, S)
    R : ndarray, shape (n, m, m)
    method : {"auto", "sda"}
        ``"sda"`` solves the full DARE. ``"auto"`` does the same unless (A, B, Q)
        has the input-delay structure (19)-(20) (see :func:`input_delay_slots`);
        then the gains come exactly from the delay-free DARE through the
        predictor ``x(k+N)`` (Sect. 4.1: a 2 x 2 DARE instead of 12 x 12).
    rtol, max_iter, on_fail
        As in :func:`solve_dare`.

    Returns
    -------
    ndarray, shape (n, m, S)
        The gains; NaN rows where the DARE failed and ``on_fail="nan"``.

    References
    ----------
    Hernández et al. (2013), eqs. (19), (21).
    """
    if method not in ("auto", "sda"):
        raise ValueError(f"method must be 'auto' or 'sda'; got {method!r}")
    _check_options(rtol, max_iter, on_fail)
    A, B, Q, R, n = _validate(A, B, Q, R)
    S, m = B.shape[1:]
    if n == 0:
        return np.empty((0, m, S))
    N = input_delay_slots(A, B, Q) if method == "auto" else 0
    if N:
        return _dlqr_delay(A, B, Q, R, n, N, rtol, max_iter, on_fail)
    P = _riccati(A, B, Q, R, n, rtol, max_iter, on_fail)
    return lqr_gain(A, B, P, R)


__all__ = ["MAX_ITER", "RTOL", "dlqr", "input_delay_slots", "lqr_gain", "solve_dare"]
