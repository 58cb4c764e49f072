"""Values and analytic partial derivatives of the muscle pieces the collocation constraints use (floats only).

Same equations as the scalar-generic ``drake_limb.muscles`` functions (and tested equal to them), differentiated
by hand with the curve derivatives of ``drake_limb.muscles.curves`` so that the constraint Jacobians can be
assembled without AutoDiff through the (float-only) muscle paths.

- ``rigid_tendon_force_partials``: F_T(l_MT, v_MT, a) of the rigid-tendon Hill muscle with constant-width
  pennation (``drake_limb.muscles.contraction``):
      l_M = sqrt((l_MT − l_TS)² + w²),  cos α = (l_MT − l_TS)/l_M,  ṽ_M = v_MT cos α/(v_max l_opt),
      F_T = F_max (a f_L(l̃_M) f_V(ṽ_M) + f_PE(l̃_M) + β ṽ_M) cos α,
  with  ∂l_M/∂l_MT = cos α,  ∂cos α/∂l_MT = w²/l_M³.  β is the fiber damping of OpenSim's DeGrooteFregly2016Muscle
  (``fiber_damping``; normalized damping force β ṽ_M added to the fiber force; 0 by default, as
  ``drake_limb.muscles``, which has none).
- ``activation_dynamics_partials``: ȧ = f(u, a) of De Groote et al. 2016 (``activation_derivative_smooth``):
      F = ½ tanh(b (u − a)), z = ½ + 1.5 a, g = (F + ½)/(τ_act z) + (½ − F) z/τ_deact, f = g (u − a).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_limb.muscles import curves
from drake_limb.muscles.contraction import _WIDTH_FLOOR, MuscleArrays


class MuscleForcePartials(NamedTuple):
    force: np.ndarray        # F_T (n,) [N]
    d_length: np.ndarray     # ∂F_T/∂l_MT [N/m]
    d_speed: np.ndarray      # ∂F_T/∂v_MT [N s/m]
    d_activation: np.ndarray  # ∂F_T/∂a [N]
    norm_fiber_length: np.ndarray


def rigid_tendon_force_partials(l_mt, v_mt, a, arrays: MuscleArrays, fiber_damping=None) -> MuscleForcePartials:
    l_mt, v_mt, a = (np.asarray(x, dtype=float) for x in (l_mt, v_mt, a))
    beta = 0.0 if fiber_damping is None else np.asarray(fiber_damping, dtype=float)
    w2 = np.maximum(arrays.width**2, (_WIDTH_FLOOR * arrays.l_opt) ** 2)
    along = l_mt - arrays.l_ts
    l_m = np.sqrt(along * along + w2)
    cos_a = along / l_m
    dcos = w2 / l_m**3                       # ∂cos α/∂l_MT
    nl = l_m / arrays.l_opt
    dnl = cos_a / arrays.l_opt               # ∂l̃_M/∂l_MT
    vscale = arrays.v_max * arrays.l_opt
    nv = v_mt * cos_a / vscale
    fl, dfl = curves.active_force_length(nl), curves.active_force_length_derivative(nl)
    fpe = curves.passive_force_length(nl, arrays.passive_strain)
    dfpe = curves.passive_force_length_derivative(nl, arrays.passive_strain)
    fv, dfv = curves.force_velocity(nv), curves.force_velocity_derivative(nv)
    Fm = arrays.F_max * (a * fl * fv + fpe + beta * nv)  # fiber force
    force = Fm * cos_a
    d_length = (arrays.F_max * ((a * dfl * fv + dfpe) * dnl + (a * fl * dfv + beta) * v_mt * dcos / vscale) * cos_a
                + Fm * dcos)
    d_speed = arrays.F_max * (a * fl * dfv + beta) * cos_a * cos_a / vscale
    d_activation = arrays.F_max * fl * fv * cos_a
    return MuscleForcePartials(force, d_length, d_speed, d_activation, nl)


def activation_dynamics_partials(u, a, tau_act, tau_deact, smoothing=10.0):
    """(f, ∂f/∂u, ∂f/∂a) of the De Groote smooth activation dynamics, element-wise."""
    u, a = np.asarray(u, dtype=float), np.asarray(a, dtype=float)
    d = u - a
    th = np.tanh(smoothing * d)
    F = 0.5 * th
    dF_du = 0.5 * smoothing * (1.0 - th * th)
    z = 0.5 + 1.5 * a
    g = (F + 0.5) / (tau_act * z) + (0.5 - F) * z / tau_deact
    k = 1.0 / (tau_act * z) - z / tau_deact   # ∂g/∂F
    dg_du = dF_du * k
    dg_da = -dF_du * k - 1.5 * (F + 0.5) / (tau_act * z * z) + 1.5 * (0.5 - F) / tau_deact
    return g * d, dg_du * d + g, dg_da * d - g
