"""Muscle activation dynamics: excitation u → activation a.

- ``activation_derivative``: first-order dynamics with activation-dependent time constant, Winters (1995) "An
  improved muscle-reflex actuator for use in large-scale neuromusculoskeletal models", Ann Biomed Eng
  23:359-374, in the form of Thelen (2003) "Adjustment of muscle mechanics model parameters to simulate dynamic
  contractions in older adults", J Biomech Eng 125:70-77 (eqs. 1-2):
      da/dt = (u - a)/τ,  τ = τ_act (0.5 + 1.5a) if u > a,  τ_deact / (0.5 + 1.5a) otherwise.
- ``activation_derivative_smooth``: De Groote et al. (2016) Ann Biomed Eng 44:2922, the tanh-blended form used by
  OpenSim ``DeGrooteFregly2016Muscle::computeStateVariableDerivatives``.
- ``activation_step`` / ``excitation_for_activation``: exact one-step solution with τ frozen at the start of the
  step, and its inverse (how CMC inverts activation dynamics, Thelen & Anderson (2006) "Using computed muscle
  control to generate forward dynamic simulations of human walking from experimental data", J Biomech
  39:1107-1115).
- ``two_filter_activation_derivative``: Winters & Stark (1985) two cascaded first-order filters.

Time constants are in seconds; every function checks they are positive (``InputError``).
"""

from __future__ import annotations

import numpy as np

from drake_limb.errors import InputError
from drake_limb.muscles.autodiff import is_autodiff
from drake_limb.muscles.curves import _arg, _tanh

DEFAULT_TAU_ACT = 0.010
DEFAULT_TAU_DEACT = 0.040


def _check_positive(**values):
    for name, value in values.items():
        v = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise InputError(f"{name} must be positive and finite, got {value!r}")


def _floats(x):
    """Float array of ``x``; numpy object arrays (AutoDiffXd entries) pass through unchanged."""
    return x if is_autodiff(x) else np.asarray(x, dtype=float)


def _switched_tau(u, a, tau_act, tau_deact):
    # Thelen 2003 eq. 2: τ = τ_act (0.5 + 1.5a) if u > a, else τ_deact / (0.5 + 1.5a).
    z = 0.5 + 1.5 * a
    return np.where(u > a, tau_act * z, tau_deact / z)


def activation_derivative(u, a, tau_act=DEFAULT_TAU_ACT, tau_deact=DEFAULT_TAU_DEACT):
    """da/dt = (u - a)/τ(u, a) (Thelen 2003 eqs. 1-2; Winters 1995). Floats / float arrays (switches on u > a)."""
    _check_positive(tau_act=tau_act, tau_deact=tau_deact)
    u, a = np.asarray(u, dtype=float), np.asarray(a, dtype=float)
    return (u - a) / _switched_tau(u, a, tau_act, tau_deact)


def activation_derivative_smooth(u, a, tau_act=DEFAULT_TAU_ACT, tau_deact=DEFAULT_TAU_DEACT, smoothing=10.0):
    """Smooth (tanh-blended) activation dynamics of De Groote et al. 2016; scalar-generic (AutoDiffXd ok).

    f = 0.5 tanh(b (u - a)), z = 0.5 + 1.5a,
    da/dt = [(f + 0.5)/(τ_act z) + (0.5 - f) z/τ_deact] (u - a).

    ``smoothing`` is b. OpenSim's default ``activation_dynamics_smoothing`` is 0.1 (the 2016 paper's value), which
    makes f ≈ 0 over u - a ∈ [-1, 1], i.e. activation and deactivation nearly equally fast; OpenSim recommends 10
    (opensim-core issue #3990, PR #4007), the default here. As b → ∞ this tends to ``activation_derivative``.
    """
    _check_positive(tau_act=tau_act, tau_deact=tau_deact, smoothing=smoothing)
    u, a = _arg(u), _arg(a)
    f = 0.5 * _tanh(smoothing * (u - a))
    z = 0.5 + 1.5 * a
    return ((f + 0.5) / (tau_act * z) + (0.5 - f) * z / tau_deact) * (u - a)


def activation_step(u, a, dt, tau_act=DEFAULT_TAU_ACT, tau_deact=DEFAULT_TAU_DEACT, check=True):
    """Activation after one step of length dt with constant u and τ frozen at its start-of-step value:

    a_next = u + (a - u) exp(-dt/τ(u, a))   (exact solution of da/dt = (u - a)/τ for constant τ).
    ``check=False`` skips the parameter check (hot loops that checked once at construction). u, a: floats or
    object arrays of AutoDiffXd (the switch of τ on u > a is then piecewise).
    """
    if check:
        _check_positive(tau_act=tau_act, tau_deact=tau_deact, dt=dt)
    u, a = _floats(u), _floats(a)
    return u + (a - u) * np.exp(-dt / _switched_tau(u, a, tau_act, tau_deact))


def excitation_for_activation(a_target, a, dt, tau_act=DEFAULT_TAU_ACT, tau_deact=DEFAULT_TAU_DEACT, check=True):
    """Excitation u ∈ [0, 1] that makes ``activation_step(u, a, dt)`` reach ``a_target`` (CMC-style inversion).

    τ is chosen by the sign of a_target - a (activating: τ_act (0.5 + 1.5a), else τ_deact/(0.5 + 1.5a)); this is
    consistent with ``activation_step`` because a_next lies between a and u. Solving
    a_target = u + (a - u) e, e = exp(-dt/τ), for u gives u = (a_target - a e)/(1 - e); then clipped to [0, 1]
    (a target out of reach in one step gets the saturated excitation).
    """
    if check:
        _check_positive(tau_act=tau_act, tau_deact=tau_deact, dt=dt)
    a_target, a = _floats(a_target), _floats(a)
    z = 0.5 + 1.5 * a
    tau = np.where(a_target > a, tau_act * z, tau_deact / z)
    e = np.exp(-dt / tau)
    return np.clip((a_target - a * e) / (1.0 - e), 0.0, 1.0)


def two_filter_activation_derivative(u, N, A, T_ne=0.030, T_na=0.040, M_fe=1.0):
    """Winters & Stark (1985) excitation-activation dynamics as two cascaded first-order filters.

    Winters JM, Stark L (1985) "Analysis of fundamental human movement patterns through the use of in-depth
    antagonistic muscle models", IEEE Trans Biomed Eng 32(10):826-839:
        T_ne dN/dt = u/M_fe - N     (neural excitation N)
        T_na dA/dt = N - A          (activation A)
    Returns (dN/dt, dA/dt); scalar-generic.

    Defaults: T_ne = 30 ms (neural excitation) and T_na = 40 ms (activation), values of the tens-of-ms order
    Winters & Stark use for these two filters; they were NOT checked against the paper's parameter tables (no
    copy was at hand), so set them per muscle from the source before relying on them. M_fe = 1 means u is
    already normalized to the maximal excitation.
    """
    _check_positive(T_ne=T_ne, T_na=T_na, M_fe=M_fe)
    u, N, A = _arg(u), _arg(N), _arg(A)
    return (u / M_fe - N) / T_ne, (N - A) / T_na


__all__ = [
    "activation_derivative", "activation_derivative_smooth", "activation_step", "excitation_for_activation",
    "two_filter_activation_derivative", "DEFAULT_TAU_ACT", "DEFAULT_TAU_DEACT",
]
