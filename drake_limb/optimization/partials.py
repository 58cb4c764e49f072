"""Values and analytic partial derivatives of the muscle pieces the collocation constraints use (floats only).

Same equations as the scalar-generic ``drake_limb.muscles`` functions (and tested equal to them), differentiated
by hand with the curve derivatives of ``drake_limb.muscles.curves`` so that the constraint Jacobians can be
assembled without AutoDiff through the (float-only) muscle paths.

- ``rigid_tendon_force_partials``: F_T(l_MT, v_MT, a) of the rigid-tendon Hill muscle with constant-width
  pennation (``drake_limb.muscles.contraction``):
      l_M = sqrt((l_MT − l_TS)² + w²),  cos α = (l_MT − l_TS)/l_M,  ṽ_M = v_MT cos α/(v_max l_opt),
      F_T = F_max (a f_L(l̃_M) f_V(ṽ_M) + f_PE(l̃_M) + β ṽ_M) cos α,
  with  ∂l_M/∂l_MT = cos α,  ∂cos α/∂l_MT = w²/l_M³.  β is the fiber damping (normalized damping force β ṽ_M added
  to the fiber force; the muscles' own ``Muscle.fiber_damping``, 0 by default, unless a caller passes
  ``fiber_damping``, e.g. an OpenSim DeGrooteFregly2016Muscle's); f_PE with the muscles' passive zero-force length
  (``Muscle.passive_fiber_zero_length``), the curves the simulation uses.
- ``activation_dynamics_partials``: ȧ = f(u, a) of De Groote et al. 2016 (``activation_derivative_smooth``):
      F = ½ tanh(b (u − a)), z = ½ + 1.5 a, g = (F + ½)/(τ_act z) + (½ − F) z/τ_deact, f = g (u − a).
- ``elastic_tendon_partials``: the implicit fiber–tendon equilibrium of De Groote et al. 2016 (their
  "formulation with the normalized tendon force F̃ᵀ as state and its derivative as control"; OpenSim
  DeGrooteFregly2016Muscle ``calcEquilibriumResidual`` with ``calcFiberVelocityInfoHelper`` for the tendon-force
  state), with the tendon curve of ``curves`` (the one ``drake_limb.muscles.elastic_tendon`` simulates with):
      l̃_T = f_T⁻¹(F̃ᵀ) = ln((F̃ᵀ + c3)/c1)/k_T + c2,   l_T = l_TS l̃_T,   l̇_T = l_TS (f_T⁻¹)'(F̃ᵀ) dF̃ᵀ,
      (f_T⁻¹)' = 1/(k_T (F̃ᵀ + c3)),   (f_T⁻¹)'' = −k_T ((f_T⁻¹)')²,
      x = l_MT − l_T (fiber length along the tendon),  l_M = sqrt(x² + w²),  cos α = x/l_M,
      ẋ = v_MT − l̇_T,  v_M = ẋ cos α  (constant width: l_M l̇_M = x ẋ),  ṽ_M = v_M/(v_max l_opt),
      R = F̃ᵀ − (a f_L(l̃_M) f_V(ṽ_M) + f_PE(l̃_M) + β ṽ_M) cos α = 0,
  with ∂l̃_M/∂x = cos α/l_opt, ∂cos α/∂x = w²/l_M³, ∂ṽ_M/∂x = ẋ w²/(l_M³ v_max l_opt), ∂ṽ_M/∂ẋ = cos α/(v_max l_opt).
  At zero fiber velocity R = 0 is ``contraction.elastic_tendon_equilibrium``'s residual; for F̃ᵀ ≥ 0 (the
  collocation's bound) it is the simulation's force balance ``elastic_tendon._balance`` divided by F_max (the
  simulation clamps f_T at 0 below slack; the collocation's bound F̃ᵀ ≥ 0 is the same limit). The simulation's
  fiber velocity is the backward difference over its step, the collocation's the exact derivative above.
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
    beta = np.asarray(arrays.fiber_damping if fiber_damping is None else fiber_damping, dtype=float)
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
    fpe, dfpe = _passive(nl, arrays)
    fv, dfv = curves.force_velocity(nv), curves.force_velocity_derivative(nv)
    Fm = arrays.F_max * (a * fl * fv + fpe + beta * nv)  # fiber force
    force = Fm * cos_a
    d_length = (arrays.F_max * ((a * dfl * fv + dfpe) * dnl + (a * fl * dfv + beta) * v_mt * dcos / vscale) * cos_a
                + Fm * dcos)
    d_speed = arrays.F_max * (a * fl * dfv + beta) * cos_a * cos_a / vscale
    d_activation = arrays.F_max * fl * fv * cos_a
    return MuscleForcePartials(force, d_length, d_speed, d_activation, nl)


class ElasticTendonPartials(NamedTuple):
    residual: np.ndarray          # R (n,), normalized force
    d_length: np.ndarray          # ∂R/∂l_MT [1/m]
    d_speed: np.ndarray           # ∂R/∂v_MT [s/m]
    d_activation: np.ndarray      # ∂R/∂a
    d_force: np.ndarray           # ∂R/∂F̃ᵀ
    d_force_rate: np.ndarray      # ∂R/∂(dF̃ᵀ/dt) [s]
    fiber_length: np.ndarray      # l_M [m]
    norm_fiber_length: np.ndarray
    norm_fiber_velocity: np.ndarray
    cos_pennation: np.ndarray
    norm_tendon_length: np.ndarray


def _passive(nl, arrays: MuscleArrays):
    """(f_PE, f_PE') with the muscles' passive zero-force length (the curve the simulation uses)."""
    zero = arrays.passive_zero_length
    return (curves.passive_force_length(nl, arrays.passive_strain, zero),
            curves.passive_force_length_derivative(nl, arrays.passive_strain, zero))


def elastic_fiber_length(l_mt, norm_tendon_force, arrays: MuscleArrays) -> np.ndarray:
    """l_M [m] for musculotendon length ``l_mt`` and normalized tendon force F̃ᵀ (module docstring)."""
    l_t = arrays.l_ts * curves.tendon_force_length_inverse(np.asarray(norm_tendon_force, dtype=float),
                                                          arrays.tendon_strain)
    x = np.asarray(l_mt, dtype=float) - l_t
    return np.sqrt(x * x + np.maximum(arrays.width**2, (_WIDTH_FLOOR * arrays.l_opt) ** 2))


def elastic_tendon_partials(l_mt, v_mt, a, ft, dft, arrays: MuscleArrays, fiber_damping=None
                            ) -> ElasticTendonPartials:
    """Residual R of the implicit fiber equilibrium and its partials (module docstring), element-wise over
    muscles: musculotendon length/speed [m, m/s], activation a, normalized tendon force F̃ᵀ and its rate [1/s].
    ``fiber_damping`` β: None takes the muscles' own (``MuscleArrays.fiber_damping``, as the simulation's elastic
    step does)."""
    l_mt, v_mt, a, ft, dft = (np.asarray(x, dtype=float) for x in (l_mt, v_mt, a, ft, dft))
    if fiber_damping is None:
        fiber_damping = arrays.fiber_damping
    beta = np.asarray(fiber_damping, dtype=float)
    kt = curves.tendon_stiffness_parameter(arrays.tendon_strain)
    nt = curves.tendon_force_length_inverse(ft, arrays.tendon_strain)            # l̃_T
    p = curves.tendon_force_length_inverse_derivative(ft, arrays.tendon_strain)  # (f_T⁻¹)'
    l_ts = arrays.l_ts
    w2 = np.maximum(arrays.width**2, (_WIDTH_FLOOR * arrays.l_opt) ** 2)
    x = l_mt - l_ts * nt
    xdot = v_mt - l_ts * p * dft
    l_m = np.sqrt(x * x + w2)
    cos_a = x / l_m
    dcos = w2 / l_m**3                            # ∂cos α/∂x
    vscale = arrays.v_max * arrays.l_opt
    nl = l_m / arrays.l_opt
    nv = xdot * cos_a / vscale
    fl, dfl = curves.active_force_length(nl), curves.active_force_length_derivative(nl)
    fpe, dfpe = _passive(nl, arrays)
    fv, dfv = curves.force_velocity(nv), curves.force_velocity_derivative(nv)
    fiber = a * fl * fv + fpe + beta * nv
    residual = ft - fiber * cos_a
    dfiber_dnv = a * fl * dfv + beta
    dR_dx = -(((a * dfl * fv + dfpe) * cos_a / arrays.l_opt + dfiber_dnv * xdot * dcos / vscale) * cos_a
              + fiber * dcos)
    dR_dxdot = -dfiber_dnv * cos_a * cos_a / vscale
    # ∂x/∂F̃ᵀ = −l_TS p,  ∂ẋ/∂F̃ᵀ = −l_TS (f_T⁻¹)'' dF̃ᵀ = l_TS k_T p² dF̃ᵀ,  ∂ẋ/∂dF̃ᵀ = −l_TS p
    d_force = 1.0 - dR_dx * l_ts * p + dR_dxdot * l_ts * kt * p * p * dft
    return ElasticTendonPartials(residual=residual, d_length=dR_dx, d_speed=dR_dxdot,
                                 d_activation=-fl * fv * cos_a, d_force=d_force, d_force_rate=-dR_dxdot * l_ts * p,
                                 fiber_length=l_m, norm_fiber_length=nl, norm_fiber_velocity=nv,
                                 cos_pennation=cos_a, norm_tendon_length=nt)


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
