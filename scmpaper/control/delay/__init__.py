"""Time delays as extra states: continuous time approximation (CTA) and exact references.

Section 2.1 of Hernández et al. (2013) removes the input delay of
``x' = A x + B u(t - tau)`` (3) by the extended state (4)

    z(t) = [x(t), u(t - tau_N), u(t - tau_{N-1}), ..., u(t - tau_1)]

on a mesh ``0 = tau_0 < tau_1 < ... < tau_N = tau``, and an interpolation of
``u(t - theta)`` over the mesh gives the delay-free system (5)
``z' = Abar z + Bbar u``, ``y = Cbar z`` [42, 43].

The interpolation is a semi-discretisation of the transport equation that any
delayed signal obeys: ``v(t, theta) = u(t - theta)`` satisfies
``v_t = -v_theta`` on ``0 <= theta <= tau`` with the inflow value
``v(t, 0) = u(t)``; the delayed input is the outflow ``v(t, tau)``. Replacing
``v_theta`` at the mesh nodes by a differentiation matrix gives the CTA.
Three schemes are provided (argument ``scheme``):

``"upwind1"``
    First order upwind differences on a uniform mesh,
    ``s_i' = (N / tau) (s_{i-1} - s_i)``: a chain of N first order lags whose
    transfer function is ``(1 + s tau / N)^{-N}``. The error of the
    characteristic roots falls like ``1/N``.
``"upwind2"``
    Second order upwind (backward) differences on a uniform mesh,
    ``s_i' = -(3 s_i - 4 s_{i-1} + s_{i-2}) / (2 h)``, with the (unique
    second order) central difference at the first node. Errors fall like
    ``1/N^2``.
``"chebyshev"``
    Chebyshev spectral collocation: the nodes are the Chebyshev points mapped
    to ``[0, tau]`` and ``v_theta`` is the derivative of the polynomial that
    interpolates all N + 1 node values. The eigenfunctions of a delay system
    are exponentials in ``theta``, which are entire functions, so the error of
    the rightmost roots falls faster than any power of N (spectral, here
    geometric) until rounding (about 1e-13) takes over at N of 15 to 20. This
    is the pseudospectral discretisation of Breda, Maset and Vermiglio.

All three differentiate constants exactly, so every CTA has DC gain 1 from u
to the delayed input, and all three give stable transport blocks.

The exact references are the Lambert W roots of the scalar delay equation
``x' = a x + b x(t - tau)``, Newton refinement on an exact characteristic
function, and the D-subdivision boundary of the stability region of the
first order plant (17)-(18) under PI control. A method-of-steps integrator
gives exact delayed responses to check step responses against.

Modules
-------
:mod:`~scmpaper.control.delay.cta`
    The CTA (schemes, transport matrices, extended systems, closed loops).
:mod:`~scmpaper.control.delay.pade`
    Pade approximants as extra states.
:mod:`~scmpaper.control.delay.roots`
    Characteristic roots: sorting, matching, Lambert W, Newton refinement.
:mod:`~scmpaper.control.delay.pi_foptd`
    Exact references for the PI loop of (17)-(18).
:mod:`~scmpaper.control.delay.simulate`
    Exact delayed responses by the method of steps.

All public names are re-exported here, so ``delay.cta_input_delay_matrices``
and ``from scmpaper.control.delay import cta_input_delay_matrices`` both work.

References
----------
.. [42] Sun JQ (2008) A method of continuous time approximation of delayed
   dynamical systems. Commun Nonlinear Sci Numer Simul 14(4):998-1007.
.. [43] Song B, Sun JQ (2011) Lowpass filter-based continuous-time
   approximation of delayed dynamical systems. J Vib Control 17(8):1173-1183.
"""

from __future__ import annotations

from .cta import (
    SCHEMES,
    cta_input_delay,
    cta_input_delay_matrices,
    cta_nodes,
    cta_spectral_abscissa,
    cta_state_delay,
    extended_feedback,
    transport_matrices,
)
from .pade import pade_delay, pade_input_delay_matrices, pade_state_delay
from .pi_foptd import (
    pi_foptd_boundary,
    pi_foptd_d_curve,
    pi_foptd_exact_roots,
    pi_foptd_is_stable,
    pi_foptd_omega1,
    pi_foptd_quasipolynomial,
)
from .roots import (
    CharFn,
    feedback_root_error_curve,
    input_delay_charfn,
    lambert_roots,
    match_roots,
    refine_roots,
    rightmost,
    root_error_curve,
    unique_roots,
)
from .simulate import (
    extended_step_response,
    held_input,
    sampled_model_error,
    simulate_delayed_feedback,
    simulate_delayed_input,
)

__all__ = [
    "SCHEMES",
    "cta_nodes",
    "transport_matrices",
    "cta_input_delay_matrices",
    "cta_input_delay",
    "cta_state_delay",
    "pade_delay",
    "pade_input_delay_matrices",
    "pade_state_delay",
    "extended_feedback",
    "cta_spectral_abscissa",
    "rightmost",
    "match_roots",
    "lambert_roots",
    "unique_roots",
    "refine_roots",
    "input_delay_charfn",
    "root_error_curve",
    "feedback_root_error_curve",
    "pi_foptd_quasipolynomial",
    "pi_foptd_exact_roots",
    "pi_foptd_d_curve",
    "pi_foptd_omega1",
    "pi_foptd_boundary",
    "pi_foptd_is_stable",
    "simulate_delayed_feedback",
    "simulate_delayed_input",
    "extended_step_response",
    "held_input",
    "sampled_model_error",
    "CharFn",
]
