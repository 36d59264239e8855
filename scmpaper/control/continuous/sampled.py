"""ISE, ITAE, t_r, t_s and u_max of continuous loops, from their sampled step responses.

The objectives of :mod:`scmpaper.control.sampled` read off the closed-form response of each
loop on ``n_samples`` uniform points of ``[0, t_final]``. A design is +inf when it is
unstable, or when its ``|y - y_ss|`` exceeds :data:`.tolerances.SETTLE_FRACTION` anywhere
on the last 10 % of the horizon: a sampled test, not the modal-envelope test of
:func:`.exact.step_objectives` (which decides t_p, M_p and e_IAE), so a borderline design
can be finite in one and infinite in the other. A row whose eigenvalues LAPACK cannot
compute is NaN.

Two implementations (``backend``): ``"numpy"`` evaluates the responses of the whole batch
(:func:`.response.step_responses`) and reads the objectives off them; ``"compiled"`` runs the
kernel :mod:`.sampled_kernel` one design at a time (poles from the characteristic
polynomial up to ``S_MAX`` states; LAPACK's modes above that); rows it cannot trust go to
the numpy path. Both agree to rounding.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..._backend import check_backend, run_blocks
from ..sampled import SAMPLED, sampled_objectives
from .modal import as_batch, eigenvalues, modal_decomposition, stable_poles
from .response import step_responses
from .tolerances import SETTLE_FRACTION

# Designs per block of the numpy path (each holds 2 n_samples floats).
_BLOCK = 256


def _check_names(names: Sequence[str]) -> list[str]:
    names = list(names)
    bad = [nm for nm in names if nm not in SAMPLED]
    if bad:
        raise ValueError(f"names must be among {list(SAMPLED)}; got {bad}")
    return names


def sampled_step_objectives(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                            Cu: np.ndarray, Du: np.ndarray, names: Sequence[str], *,
                            t_final: float, n_samples: int = 2001,
                            backend: str | None = None) -> np.ndarray:
    """Sampled-response objectives of a batch of continuous loops, unit step from rest.

    Parameters
    ----------
    A : ndarray, shape (n, s, s)
        Closed-loop state matrices.
    B : ndarray, shape (n, s)
        Reference input columns.
    C, Cu : ndarray, shape (n, s)
        Output rows of y and of the control u.
    D, Du : ndarray, shape (n,)
        Feedthrough of the reference to y and to u.
    names : sequence of str
        Any of :data:`scmpaper.control.sampled.SAMPLED`.
    t_final : float
        Horizon (s).
    n_samples : int
        Uniform samples of ``[0, t_final]``, >= 3.
    backend : {"numpy", "compiled"}, optional
        Implementation; None for :func:`scmpaper._backend.default_backend`.

    Returns
    -------
    ndarray, shape (n, len(names))
        +inf for unstable or unsettled designs, NaN where the eigenvalues failed.
    """
    backend = check_backend(backend)
    names = _check_names(names)
    A, B, C, D = as_batch(A, B, C, D)
    _, _, Cu, Du = as_batch(A, B, Cu, Du)
    t = np.linspace(0.0, float(t_final), int(n_samples))
    if backend == "compiled":
        return _compiled(A, B, C, D, Cu, Du, names, t)
    return numpy_sampled(A, B, C, D, Cu, Du, names, t)


def numpy_sampled(A, B, C, D, Cu, Du, names: list[str], t: np.ndarray,
                  modal=None) -> np.ndarray:
    """The numpy path of :func:`sampled_step_objectives` on the sample times t.

    Parameters
    ----------
    A, B, C, D, Cu, Du : ndarray
        A validated batch.
    names : list of str
        Objectives.
    t : ndarray, shape (m,)
        ``np.linspace(0, t_final, n_samples)``.
    modal : callable, optional
        ``modal(lam, gy, gu, D, Du, names, t)`` -> values of the stable rows with trusted
        modes (the compiled kernel for loops above its order); None: the numpy code.

    Returns
    -------
    ndarray, shape (n, len(names))
    """
    out = np.empty((A.shape[0], len(names)))

    def run(b: slice) -> None:
        out[b] = _block(A[b], B[b], C[b], D[b], Cu[b], Du[b], names, t, modal)

    run_blocks(run, A.shape[0], _BLOCK)
    return out


def _block(A, B, C, D, Cu, Du, names, t, modal) -> np.ndarray:
    n = A.shape[0]
    vals = np.full((n, len(names)), np.inf)
    lam = eigenvalues(A)
    ok = np.flatnonzero(stable_poles(lam))
    if ok.size and modal is not None:
        lam_ok, gy, trusted = modal_decomposition(A[ok], B[ok], C[ok])
        _, gu, trusted_u = modal_decomposition(A[ok], B[ok], Cu[ok])
        trusted &= trusted_u
        fast = ok[trusted]
        vals[fast] = modal(lam_ok[trusted], gy[trusted], gu[trusted], D[fast], Du[fast],
                           names, t)
        ok = ok[~trusted]
    if ok.size:
        vals[ok] = _responses(A[ok], B[ok], C[ok], D[ok], Cu[ok], Du[ok], names, t)
    vals[~np.all(np.isfinite(lam), axis=1)] = np.nan  # eigenvalues failed: no verdict
    return vals


def _responses(A, B, C, D, Cu, Du, names, t) -> np.ndarray:
    """The objectives of stable loops from their sampled responses (numpy)."""
    y, u = step_responses(A, B, C, D, Cu, Du, t)
    yss = D - np.einsum("ni,ni->n", C, np.linalg.solve(A, B[:, :, None])[:, :, 0])
    tail = t >= 0.9 * t[-1]
    settled = np.abs(y[:, tail] - yss[:, None]).max(axis=1) <= SETTLE_FRACTION
    v = sampled_objectives(t, y, u, yss, names)
    v[~settled] = np.inf
    return v


def _kernel_inputs(names: list[str], t: np.ndarray):
    """The kernel's flags of the wanted objectives, weights and first tail sample."""
    from . import sampled_kernel as ks

    need = np.zeros(ks.N_SAMPLED, dtype=np.int8)
    need[[SAMPLED.index(nm) for nm in names]] = 1
    w, v, k_tail = ks.weights(t)
    return need, w, v, k_tail


def _columns(values: np.ndarray, names: list[str]) -> np.ndarray:
    """The kernel's (n, N_SAMPLED) values as the columns of `names`, non-finite as inf."""
    out = values[:, [SAMPLED.index(nm) for nm in names]]
    out[~np.isfinite(out)] = np.inf
    return out


def _compiled(A, B, C, D, Cu, Du, names: list[str], t: np.ndarray) -> np.ndarray:
    """The compiled path: kernel rows, then the numpy path for what it hands over."""
    from ..._backend import scratch
    from . import modal_kernel as km
    from . import sampled_kernel as ks  # numba is imported on first use only

    n, s = A.shape[:2]
    if s > km.S_MAX:
        return numpy_sampled(A, B, C, D, Cu, Du, names, t, _compiled_modal)
    need, w, v, k_tail = _kernel_inputs(names, t)
    A, B, C, D, Cu, Du = (np.require(M, float, ["C", "W"]) for M in (A, B, C, D, Cu, Du))
    values = np.empty((n, ks.N_SAMPLED))
    status = np.zeros(n, dtype=np.int8)
    m = t.size

    def run(b: slice) -> None:
        ks.sampled_kernel(A[b], B[b], C[b], D[b], Cu[b], Du[b], need, t[-1], m, k_tail, w, v,
                          values[b], status[b], *scratch(("modes", s), lambda: km.workspace(s)),
                          *scratch(("sampled", s, m), lambda: ks.workspace(s, m)))

    run_blocks(run, n)
    out = _columns(values, names)
    rest = np.flatnonzero(status != ks.DONE)
    if rest.size:
        out[rest] = numpy_sampled(A[rest], B[rest], C[rest], D[rest], Cu[rest], Du[rest],
                                  names, t)
    return out


def _compiled_modal(lam, gy, gu, D, Du, names, t) -> np.ndarray:
    """The compiled kernel on LAPACK's modes (loops above the kernel's order)."""
    from ..._backend import scratch
    from . import modal_kernel as km
    from . import sampled_kernel as ks

    k, s = lam.shape
    need, w, v, k_tail = _kernel_inputs(names, t)
    values = np.empty((k, ks.N_SAMPLED))
    parts = [np.ascontiguousarray(x) for x in (lam.real, lam.imag, gy.real, gy.imag,
                                                gu.real, gu.imag)]
    md = scratch(("lapack modes", s), lambda: np.zeros((km.MD_ROWS, s)))
    mdu = scratch(("lapack modes u", s), lambda: np.zeros((km.MD_ROWS, s)))
    ks.modes_kernel(*parts, np.ascontiguousarray(D, dtype=float),
                    np.ascontiguousarray(Du, dtype=float), need, t[-1], t.size, k_tail, w, v,
                    values, md, mdu, *scratch(("sampled", s, t.size),
                                              lambda: ks.workspace(s, t.size)))
    return _columns(values, names)


def warm_up() -> None:
    """Compile (or load from the cache) the compiled path of :func:`sampled_step_objectives`."""
    A = np.array([[[0.0, 1.0], [-4.0, -2.0]]] * 2)
    B = np.array([[0.0, 4.0]] * 2)
    C = np.array([[1.0, 0.0]] * 2)
    sampled_step_objectives(A, B, C, np.zeros(2), C, np.zeros(2), SAMPLED, t_final=10.0,
                            n_samples=101, backend="compiled")


__all__ = ["numpy_sampled", "sampled_step_objectives"]
