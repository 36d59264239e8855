"""Plant models of the paper, as python-control objects and as plain matrices.

The two examples of Hernández et al. (2013), Section 4:

* the first order plus time delay (FOPTD) plant (17), augmented with the
  integral of the tracking error (18), for the LQR-weight design of Sect. 4.1;
* the lightly damped second order oscillator (23), for the PID-gain design of
  Sect. 4.2.

python-control's state-space objects carry no delay, so the delay of the FOPTD
plant is kept beside the delay-free matrices; :mod:`scmpaper.control.digital` and
:mod:`scmpaper.control.delay` turn it into extra states.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from .._checks import positive


@dataclass(frozen=True)
class DelayedPlant:
    """A continuous LTI plant with an input delay and a reference input.

    ``x' = A x + B u(t - tau) + E r(t)``, ``y = C x``.

    Attributes
    ----------
    A, B, E, C : ndarray
        State, delayed-input, reference-input and output matrices, shapes
        (s, s), (s, 1), (s, 1) and (1, s).
    tau : float
        Input delay in seconds.
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    tau: float

    def ss(self) -> control.StateSpace:
        """The delay-free part as a python-control system with inputs [u, r] and output y."""
        D = np.zeros((1, 2))
        return control.ss(self.A, np.hstack([self.B, self.E]), self.C, D,
                          inputs=["u", "r"], outputs=["y"])


def foptd(K: float = 1.0, T: float = 1.0, tau: float = 0.5) -> DelayedPlant:
    """First order plus time delay plant (17) with integral augmentation (18).

    ``X(s) = K / (T s + 1) e^{-tau s} U(s)``; the state is ``[x1, x2]`` with
    ``x1 = x`` and ``x2' = x1 - r``, the integral of the tracking error.

    Parameters
    ----------
    K : float
        Static gain (paper: 1).
    T : float
        Time constant in seconds, > 0 (paper: 1).
    tau : float
        Input delay in seconds, >= 0 (paper: 0.5).

    Returns
    -------
    DelayedPlant

    References
    ----------
    Hernández et al. (2013), eqs. (17)-(18).
    """
    K = float(K)
    if not np.isfinite(K) or K == 0:
        raise ValueError(f"K must be finite and non-zero; got {K!r}")
    T = positive(T, "T")
    tau = positive(tau, "tau", allow_zero=True)
    A = np.array([[-1.0 / T, 0.0], [1.0, 0.0]])
    B = np.array([[K / T], [0.0]])
    E = np.array([[0.0], [-1.0]])
    C = np.array([[1.0, 0.0]])
    return DelayedPlant(A=A, B=B, E=E, C=C, tau=tau)


def oscillator(omega_n: float = 5.0, zeta: float = 0.01) -> control.StateSpace:
    """Second order oscillator (23): ``x'' + 2 zeta omega_n x' + omega_n^2 x = omega_n^2 u``.

    Parameters
    ----------
    omega_n : float
        Natural frequency in rad/s, > 0 (paper: 5).
    zeta : float
        Damping ratio, >= 0 (paper: 0.01).

    Returns
    -------
    control.StateSpace
        State ``[x, x']``, input u, output x.

    References
    ----------
    Hernández et al. (2013), eq. (23).
    """
    wn = positive(omega_n, "omega_n")
    z = positive(zeta, "zeta", allow_zero=True)
    A = np.array([[0.0, 1.0], [-wn * wn, -2.0 * z * wn]])
    B = np.array([[0.0], [wn * wn]])
    C = np.array([[1.0, 0.0]])
    return control.ss(A, B, C, 0.0, inputs=["u"], outputs=["y"])
