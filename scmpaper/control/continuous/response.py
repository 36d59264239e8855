"""Closed-form step responses of batches of continuous LTI loops.

A batch of loops ``w' = A w + B r``, ``out = C w + D r`` (A (n, s, s), B (n, s), C (n, s),
D (n,)) is driven from rest by a unit step. With the modes of
:func:`scmpaper.control.continuous.modal.modal_decomposition`,

    out(t) = D + sum_j g_j (exp(lambda_j t) - 1) / lambda_j,

valid for unstable and singular ``A`` too; rows with a (nearly) defective ``A`` use the
exponential of an augmented matrix instead (exact for any ``A``).
:func:`step_response` gives one output; :func:`step_responses` gives the output y and the
control u of a closed loop from one shared decomposition, on a uniform grid by block powers.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .modal import as_batch, modal_decomposition

# Points evaluated at once by step_response (memory bound, not a per-design loop).
_CHUNK_POINTS = 2**20

def step_response(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                  t: np.ndarray) -> np.ndarray:
    """Closed-form unit step response from rest of a batch of continuous LTI systems.

    ``w' = A w + B r``, ``out = C w + D r``, ``w(0) = 0``, ``r = 1`` for ``t >= 0``:
    ``out(t) = D + sum_j g_j (exp(lambda_j t) - 1) / lambda_j`` (modal form, valid for
    unstable and singular ``A`` too). Rows with a (nearly) defective ``A`` use the
    exact ``out(t) = D + C int_0^t exp(A tau) d tau B`` from the exponential of the
    augmented matrix ``[[A, B], [0, 0]]``.

    Parameters
    ----------
    A : ndarray, shape (n, s, s)
    B : ndarray, shape (n, s)
    C : ndarray, shape (n, s)
    D : ndarray, shape (n,)
    t : ndarray, shape (m,)
        Times ``>= 0``, any order.

    Returns
    -------
    ndarray, shape (n, m)
        The output at the times t. Unstable designs grow (and may overflow to inf).
    """
    A, B, C, D = as_batch(A, B, C, D)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be a 1-D array of times; got shape {t.shape}")
    if not np.all(np.isfinite(t)) or np.any(t < 0):
        raise ValueError("t must hold finite times >= 0 (the step is applied at t = 0)")
    n, s = B.shape
    out = np.empty((n, t.size))
    if n == 0 or t.size == 0:
        return out
    lam, g, ok = modal_decomposition(A, B, C)
    rows = np.flatnonzero(ok)
    chunk = max(1, _CHUNK_POINTS // max(1, t.size * s))
    for lo in range(0, rows.size, chunk):  # chunks bound memory, not a per-design loop
        r = rows[lo:lo + chunk]
        out[r] = D[r, None] + _modal_phi_sum(lam[r], g[r], t)
    rows = np.flatnonzero(~ok)
    if rows.size:
        out[rows] = _expm_step_response(A[rows], B[rows], C[rows], D[rows], t)
    return out


def _modal_phi_sum(lam: np.ndarray, g: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``Re sum_j g_j phi(lambda_j, t)`` with ``phi = (exp(lambda t) - 1) / lambda``, (k, m)."""
    lt = lam[:, None, :] * t[None, :, None]
    small = np.abs(lam) < 1e-300
    with np.errstate(all="ignore"):
        phi = np.where(small[:, None, :], t[None, :, None],
                       np.expm1(lt) / np.where(small, 1.0, lam)[:, None, :])
    return np.einsum("kmj,kj->km", phi, g).real


def augmented_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``[[A, B, 0], [0, 0, 1], [0, 0, 0]]``: its exponential holds e^{At}, Phi1 B, Phi2 B.

    ``expm(N t)`` has ``e^{At}`` in its top left block, ``int_0^t e^{A tau} d tau B`` in
    column s and the double integral in column s + 1 (the step and ramp responses of any A,
    defective or singular included).

    Parameters
    ----------
    A : ndarray, shape (n, s, s)
        State matrices.
    B : ndarray, shape (n, s)
        Input columns.

    Returns
    -------
    ndarray, shape (n, s + 2, s + 2)
    """
    n, s = B.shape
    N = np.zeros((n, s + 2, s + 2))
    N[:, :s, :s] = A
    N[:, :s, s] = B
    N[:, s, s + 1] = 1.0
    return N


def _expm_step_response(A, B, C, D, t) -> np.ndarray:
    """Step response from ``expm([[A, B, 0], [0, 0, 1], [0, 0, 0]] t)`` (slow, exact)."""
    s = B.shape[1]
    N = augmented_matrix(A, B)
    F = scipy.linalg.expm(N[:, None] * t[None, :, None, None])
    return D[:, None] + np.einsum("ki,kmi->km", C, F[:, :, :s, s])


_CHUNK = 2**17  # complex exponentials per chunk (cache-sized; measured fastest)


def _exponentials(lam: np.ndarray, t: np.ndarray, block: int = 64) -> np.ndarray:
    """``exp(lambda_j t_i)``, shape (k, m, s); on a uniform grid by block powers.

    On ``t_i = i h`` the values are ``exp(lambda (b B h)) exp(lambda (j h))`` with
    ``i = b B + j``: two small tables of exponentials and one product each, instead of
    an exponential per entry (the product loses at most one rounding).
    """
    m = t.size
    h = t[1] - t[0] if m > 1 else 0.0
    uniform = m > 2 * block and t[0] == 0 and np.allclose(np.diff(t), h, rtol=1e-12, atol=0)
    if not uniform:
        return np.exp(lam[:, None, :] * t[None, :, None])
    nb = -(-m // block)
    head = np.exp(lam[:, None, :] * (h * block * np.arange(nb))[None, :, None])  # (k, nb, s)
    tail = np.exp(lam[:, None, :] * (h * np.arange(block))[None, :, None])  # (k, B, s)
    E = (head[:, :, None, :] * tail[:, None, :, :]).reshape(lam.shape[0], nb * block, -1)
    return E[:, :m]


def _final_values(A, B, C, D, Cu, Du, small, y0, u0) -> None:
    """Overwrite the modal final values y0, u0 with ``D - C A^{-1} B`` where A is regular.

    The modal sum's ``D - sum_j g_j / lambda_j`` carries the error of the eigenvectors (up
    to their condition number times the rounding): for a nearly double pole, whose modal
    gains are large and cancel, that constant error would sit on every sample of the tail.
    """
    regular = ~np.any(small, axis=1)
    if not regular.any():
        return
    with np.errstate(all="ignore"):
        try:
            x = np.linalg.solve(A[regular], B[regular][:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:  # a singular row: keep the modal values
            return
        ys = D[regular] - np.einsum("ni,ni->n", C[regular], x)
        us = Du[regular] - np.einsum("ni,ni->n", Cu[regular], x)
    ok = np.isfinite(ys) & np.isfinite(us)
    idx = np.flatnonzero(regular)[ok]
    y0[idx], u0[idx] = ys[ok], us[ok]


def step_responses(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                   Cu: np.ndarray, Du: np.ndarray,
                   t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form step responses of the output y and the control u of a batch of loops.

    The same modal sum as :func:`step_response`, with the exponentials
    ``exp(lambda_j t)`` computed once for both outputs and once per conjugate pair;
    rows whose eigenvectors are ill conditioned go through :func:`step_response` (its
    exact matrix-exponential path).

    Parameters
    ----------
    A : ndarray, shape (n, s, s)
        Closed-loop state matrices.
    B : ndarray, shape (n, s)
        Reference input columns.
    C, Cu : ndarray, shape (n, s)
        Output rows of y and of u.
    D, Du : ndarray, shape (n,)
        Feedthrough of the reference to y and to u.
    t : ndarray, shape (m,)
        Times ``>= 0``; a uniform grid from 0 is evaluated by block powers.

    Returns
    -------
    y, u : ndarray, shape (n, m)
    """
    A, B, C, D = as_batch(A, B, C, D)
    _, _, Cu, Du = as_batch(A, B, Cu, Du)
    n = A.shape[0]
    lam, gy, ok = modal_decomposition(A, B, C)
    _, gu, ok_u = modal_decomposition(A, B, Cu)
    ok &= ok_u
    y, u = np.empty((n, t.size)), np.empty((n, t.size))
    rows = np.flatnonzero(ok)
    if rows.size:
        # fold each conjugate pair into one mode with twice the weight (outputs are real)
        w = np.where(lam.imag > 0, 2.0, np.where(lam.imag == 0, 1.0, 0.0))[rows]
        lr = lam[rows]
        small = np.abs(lr) < 1e-300
        with np.errstate(all="ignore"):
            cy = np.where(small, 0.0, w * gy[rows] / np.where(small, 1.0, lr))
            cu = np.where(small, 0.0, w * gu[rows] / np.where(small, 1.0, lr))
        # a mode at lambda = 0 contributes g t (an integrator that is not cancelled)
        ty = np.where(small, w * gy[rows], 0.0).sum(axis=1).real
        tu = np.where(small, w * gu[rows], 0.0).sum(axis=1).real
        y0 = D[rows] - cy.sum(axis=1).real
        u0 = Du[rows] - cu.sum(axis=1).real
        _final_values(A[rows], B[rows], C[rows], D[rows], Cu[rows], Du[rows], small, y0, u0)
        chunk = max(1, _CHUNK // max(1, t.size * lam.shape[1]))
        for lo in range(0, rows.size, chunk):  # chunks bound memory, not a design loop
            sl = slice(lo, lo + chunk)
            with np.errstate(all="ignore"):
                E = _exponentials(lr[sl], t)
            r = rows[sl]
            y[r] = y0[sl, None] + ty[sl, None] * t + np.einsum("kmj,kj->km", E, cy[sl]).real
            u[r] = u0[sl, None] + tu[sl, None] * t + np.einsum("kmj,kj->km", E, cu[sl]).real
    rows = np.flatnonzero(~ok)
    if rows.size:
        y[rows] = step_response(A[rows], B[rows], C[rows], D[rows], t)
        u[rows] = step_response(A[rows], B[rows], Cu[rows], Du[rows], t)
    if t.size and t[0] == 0.0:  # at rest: the feedthroughs themselves, not the modal sums
        y[:, 0], u[:, 0] = D, Du
    return y, u
