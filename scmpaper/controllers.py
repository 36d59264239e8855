"""Closed loops of a SISO plant under PID control, built for a batch of gains.

Conventions
-----------
A batch of closed loops is a :class:`ClosedLoop`: arrays whose first axis runs
over the n designs. The closed-loop state is ``[x, z]`` with x the plant state
and ``z = int_0^t (r - y) dt`` the integrator state; the input is the reference
r, the outputs are the plant output y and the control u.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np


@dataclass(frozen=True)
class ClosedLoop:
    """A batch of n closed loops ``w' = A w + B r``, ``y = C w + D r``, ``u = Cu w + Du r``.

    Shapes: A (n, s, s), B (n, s), C (n, s), D (n,), Cu (n, s), Du (n,).
    For a discrete-time batch, ``dt`` is the sample time and ``w(k+1) = A w(k) + B r``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Cu: np.ndarray
    Du: np.ndarray
    dt: float | None = None

    @property
    def n(self) -> int:
        return self.A.shape[0]

    def poles(self) -> np.ndarray:
        """Closed-loop eigenvalues, shape (n, s)."""
        return np.linalg.eigvals(self.A)

    def system(self, i: int) -> control.StateSpace:
        """Design i as a python-control system from r to [y, u] (for checks and plots)."""
        C = np.vstack([self.C[i], self.Cu[i]])
        D = np.array([[self.D[i]], [self.Du[i]]])
        args = (self.A[i], self.B[i][:, None], C, D)
        sys = control.ss(*args) if self.dt is None else control.ss(*args, self.dt)
        return sys


def siso_matrices(plant: control.StateSpace | control.TransferFunction):
    """Return (A, B, C, D) of a SISO plant as float arrays (A (s,s), B (s,), C (s,), D float)."""
    if isinstance(plant, control.TransferFunction):
        plant = control.tf2ss(plant)
    if not isinstance(plant, control.StateSpace):
        raise ValueError(f"plant must be a python-control StateSpace or TransferFunction; "
                         f"got {type(plant).__name__}")
    if plant.ninputs != 1 or plant.noutputs != 1:
        raise ValueError(f"plant must be SISO; got {plant.ninputs} inputs and "
                         f"{plant.noutputs} outputs")
    if not plant.isctime(strict=False) or (plant.dt not in (0, None)):
        raise ValueError(f"plant must be continuous-time; got dt={plant.dt!r}")
    A = np.asarray(plant.A, dtype=float)
    B = np.asarray(plant.B, dtype=float)[:, 0]
    C = np.asarray(plant.C, dtype=float)[0]
    D = float(np.asarray(plant.D, dtype=float)[0, 0])
    return A, B, C, D


def pid_closed_loop(plant: control.StateSpace | control.TransferFunction,
                    gains: np.ndarray) -> ClosedLoop:
    """Closed loops of `plant` under ``u = kp (r - y) + ki int (r - y) - kd y'``, eq. (24).

    The derivative acts on the output, not on the error, as in the paper; it
    is realisable without a filter when the plant has relative degree >= 2
    (``D = 0`` and ``C B = 0``), so that ``y' = C A x``.

    Parameters
    ----------
    plant : control.StateSpace or control.TransferFunction
        Continuous-time SISO plant.
    gains : ndarray, shape (n, 3)
        Rows ``[kp, ki, kd]``.

    Returns
    -------
    ClosedLoop
        State ``[x, z]``, shape s + 1 where s is the plant order.
    """
    A, B, C, D = siso_matrices(plant)
    gains = np.asarray(gains, dtype=float)
    if gains.ndim != 2 or gains.shape[1] != 3:
        raise ValueError(f"gains must have shape (n, 3) as rows [kp, ki, kd]; got {gains.shape}")
    if D != 0.0 or abs(C @ B) > 1e-12 * max(1.0, np.abs(C).max() * np.abs(B).max()):
        raise ValueError("plant must have relative degree >= 2 (D = 0 and C B = 0) for a "
                         "derivative on the output without a filter")
    kp, ki, kd = gains.T
    n, s = gains.shape[0], A.shape[0]
    CA = C @ A
    # u = kp r + Ku w with Ku = [-(kp C + kd C A), ki]
    Ku = np.empty((n, s + 1))
    Ku[:, :s] = -(kp[:, None] * C + kd[:, None] * CA)
    Ku[:, s] = ki
    Acl = np.zeros((n, s + 1, s + 1))
    Acl[:, :s, :s] = A
    Acl[:, :s, :] += B[None, :, None] * Ku[:, None, :]
    Acl[:, s, :s] = -C
    Bcl = np.zeros((n, s + 1))
    Bcl[:, :s] = kp[:, None] * B
    Bcl[:, s] = 1.0
    Ccl = np.zeros((n, s + 1))
    Ccl[:, :s] = C
    return ClosedLoop(A=Acl, B=Bcl, C=Ccl, D=np.zeros(n), Cu=Ku, Du=kp.copy())
