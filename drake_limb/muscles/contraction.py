"""Hill-type contraction, vectorized over muscles: rigid tendon, constant-width pennation.

Conventions of OpenSim ``DeGrooteFregly2016Muscle`` (``calcMuscleLengthInfoHelper``,
``calcFiberVelocityInfoHelper``, ``calcMuscleDynamicsInfoHelper``; no fiber damping):

- constant fiber width (thickness) w = l_opt sin α0;
- rigid tendon: l_T = l_TS, fiber length along the tendon l_MT - l_TS, fiber length
  l_M = sqrt((l_MT - l_TS)^2 + w^2), cos α = (l_MT - l_TS)/l_M;
- fiber velocity v_M = v_MT cos α (rigid tendon: fiber velocity along the tendon is v_MT), normalized
  ṽ_M = v_M/(v_max l_opt), v_max in optimal fiber lengths per second;
- Hill-type force F_M = F_max (a f_L f_V + f_PE + β ṽ_M), tendon force F_T = F_M cos α; β is the fiber damping
  (default 0, as DeGrooteFregly2016Muscle; OpenSim's Millard2012EquilibriumMuscle defaults to 0.1, Millard et al.
  2013 eq. with damping); f_PE is 0 below ``passive_zero_length`` when that is above 0.2 (curves.py).

``rigid_tendon_state`` and ``rigid_tendon_force`` are scalar-generic (float or AutoDiffXd lengths/velocities and
activations; the per-muscle parameters are float arrays). ``elastic_tendon_equilibrium`` is float-only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from drake_limb.errors import InputError
from drake_limb.model.description import Muscle
from drake_limb.muscles import curves
from drake_limb.muscles.curves import _arg, _sqrt

# The fiber-width square is floored at (1e-8 l_opt)^2 so that l_M > 0 even for α0 = 0 at l_MT = l_TS; this changes
# l_M by at most 5e-17 relative (below double precision) at l_M = l_opt.
_WIDTH_FLOOR = 1e-8


@dataclass(frozen=True, eq=False)
class MuscleArrays:
    """Per-muscle parameters as float arrays of shape (n_muscles,). SI units; v_max in l_opt/s."""

    names: tuple[str, ...]
    F_max: np.ndarray
    l_opt: np.ndarray
    l_ts: np.ndarray
    alpha0: np.ndarray
    v_max: np.ndarray
    tendon_strain: np.ndarray
    passive_strain: np.ndarray
    tau_act: np.ndarray
    tau_deact: np.ndarray
    width: np.ndarray  # l_opt sin α0
    passive_zero_length: np.ndarray | float = curves.MIN_NORM_FIBER_LENGTH  # l̃_M where f_PE = 0
    fiber_damping: np.ndarray | float = 0.0  # β, in F_max per unit ṽ_M

    @classmethod
    def from_muscles(cls, muscles: Sequence[Muscle]) -> "MuscleArrays":
        if len(muscles) == 0:
            raise InputError("MuscleArrays needs at least one muscle")

        def col(attr):
            arr = np.array([float(getattr(m, attr)) for m in muscles])
            arr.setflags(write=False)
            return arr

        l_opt, alpha0 = col("optimal_fiber_length"), col("pennation_angle_at_optimal")
        width = l_opt * np.sin(alpha0)
        width.setflags(write=False)
        return cls(
            names=tuple(m.name for m in muscles),
            F_max=col("max_isometric_force"), l_opt=l_opt, l_ts=col("tendon_slack_length"), alpha0=alpha0,
            v_max=col("max_contraction_velocity"), tendon_strain=col("tendon_strain_at_one_norm_force"),
            passive_strain=col("passive_fiber_strain_at_one_norm_force"),
            tau_act=col("activation_time_constant"), tau_deact=col("deactivation_time_constant"), width=width,
            passive_zero_length=col("passive_fiber_zero_length"), fiber_damping=col("fiber_damping"),
        )

    def __len__(self) -> int:
        return len(self.names)


class RigidTendonState(NamedTuple):
    fiber_length: object  # l_M [m]
    norm_fiber_length: object  # l̃_M = l_M / l_opt
    cos_pennation: object  # cos α
    fiber_velocity: object  # v_M [m/s], positive = lengthening
    norm_fiber_velocity: object  # ṽ_M = v_M / (v_max l_opt)
    f_L: object  # active force-length multiplier
    f_V: object  # force-velocity multiplier
    f_PE: object  # passive force-length multiplier


class RigidTendonForce(NamedTuple):
    tendon_force: object  # F_T = F_max (a f_L f_V + f_PE) cos α [N]
    active_per_activation: object  # F_max f_L f_V cos α [N per unit activation]
    passive: object  # F_max f_PE cos α [N]


def rigid_tendon_state(l_mt, v_mt, arrays: MuscleArrays) -> RigidTendonState:
    """Fiber kinematics and curve values for musculotendon lengths ``l_mt`` [m] and velocities ``v_mt`` [m/s]."""
    l_mt, v_mt = _arg(l_mt), _arg(v_mt)
    w2 = np.maximum(arrays.width**2, (_WIDTH_FLOOR * arrays.l_opt) ** 2)
    along = l_mt - arrays.l_ts  # rigid tendon: fiber length along the tendon = l_MT - l_TS
    # Constant-width pennation (OpenSim calcMuscleLengthInfoHelper): l_M = sqrt((l_MT - l_TS)^2 + w^2)
    l_m = _sqrt(along * along + w2)
    norm_l = l_m / arrays.l_opt
    cos_a = along / l_m  # cos α = (l_MT - l_TS)/l_M
    v_m = v_mt * cos_a  # v_M = v_MT cos α (rigid tendon)
    norm_v = v_m / (arrays.v_max * arrays.l_opt)  # ṽ_M = v_M / (v_max l_opt)
    return RigidTendonState(
        fiber_length=l_m, norm_fiber_length=norm_l, cos_pennation=cos_a, fiber_velocity=v_m,
        norm_fiber_velocity=norm_v, f_L=curves.active_force_length(norm_l), f_V=curves.force_velocity(norm_v),
        f_PE=curves.passive_force_length(norm_l, arrays.passive_strain, arrays.passive_zero_length),
    )


def rigid_tendon_force(a, state: RigidTendonState, arrays: MuscleArrays) -> RigidTendonForce:
    """Tendon force at activation ``a`` (per muscle), with its active-per-activation and passive parts.

    F_M = F_max (a f_L f_V + f_PE + β ṽ_M) (Hill-type; De Groote et al. 2016, fiber damping β as OpenSim's
    Millard2012EquilibriumMuscle), F_T = F_M cos α, so
    F_T = a · [F_max f_L f_V cos α] + [F_max (f_PE + β ṽ_M) cos α].
    """
    active = arrays.F_max * state.f_L * state.f_V * state.cos_pennation
    passive = arrays.F_max * (state.f_PE + arrays.fiber_damping * state.norm_fiber_velocity) * state.cos_pennation
    return RigidTendonForce(tendon_force=_arg(a) * active + passive, active_per_activation=active, passive=passive)


class ElasticTendonEquilibrium(NamedTuple):
    norm_tendon_force: np.ndarray  # f̃_T
    tendon_force: np.ndarray  # F_max f̃_T [N]
    tendon_length: np.ndarray  # l_T [m]
    fiber_length: np.ndarray  # l_M [m]
    norm_fiber_length: np.ndarray
    cos_pennation: np.ndarray
    converged: np.ndarray  # False where the residual has the same sign at f̃_T = 0 and 5 (values are NaN there)


def elastic_tendon_equilibrium(a, l_mt, arrays: MuscleArrays, max_norm_tendon_force=5.0,
                               iterations=80) -> ElasticTendonEquilibrium:
    """Static fiber-tendon equilibrium (zero fiber velocity) with a compliant tendon; floats only.

    Unknown: normalized tendon force f̃_T ∈ [0, max_norm_tendon_force] (OpenSim's state and bounds, [0, 5]).
    For a given f̃_T: l_T = l_TS f_T^{-1}(f̃_T), fiber length along the tendon x = l_MT - l_T,
    l_M = sqrt(x^2 + w^2), cos α = x/l_M; equilibrium residual (OpenSim calcEquilibriumResidual with
    d f̃_T/dt = 0):  r(f̃_T) = f̃_T - (a f_L(l̃_M) f_V(0) + f_PE(l̃_M)) cos α = 0.
    Solved by vectorized bisection (``iterations`` halvings of the bracket: 5·2^-80 ≈ 4e-24).
    """
    a = np.broadcast_to(np.asarray(a, dtype=float), arrays.l_opt.shape)
    l_mt = np.broadcast_to(np.asarray(l_mt, dtype=float), arrays.l_opt.shape)
    w2 = np.maximum(arrays.width**2, (_WIDTH_FLOOR * arrays.l_opt) ** 2)
    fv0 = curves.force_velocity(0.0)

    def geometry(ft):
        l_t = arrays.l_ts * curves.tendon_force_length_inverse(ft, arrays.tendon_strain)
        x = l_mt - l_t
        l_m = np.sqrt(x * x + w2)
        return l_t, l_m, x / l_m

    def residual(ft):
        _, l_m, cos_a = geometry(ft)
        norm_l = l_m / arrays.l_opt
        fiber = a * curves.active_force_length(norm_l) * fv0 + curves.passive_force_length(
            norm_l, arrays.passive_strain, arrays.passive_zero_length)
        return ft - fiber * cos_a

    lo = np.zeros_like(l_mt)
    hi = np.full_like(l_mt, float(max_norm_tendon_force))
    r_lo, r_hi = residual(lo), residual(hi)
    converged = np.sign(r_lo) * np.sign(r_hi) <= 0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        r_mid = residual(mid)
        keep_lo = np.sign(r_mid) == np.sign(r_lo)  # root in [mid, hi]
        lo, r_lo = np.where(keep_lo, mid, lo), np.where(keep_lo, r_mid, r_lo)
        hi = np.where(keep_lo, hi, mid)
    ft = np.where(converged, 0.5 * (lo + hi), np.nan)
    l_t, l_m, cos_a = geometry(ft)
    return ElasticTendonEquilibrium(
        norm_tendon_force=ft, tendon_force=arrays.F_max * ft, tendon_length=l_t, fiber_length=l_m,
        norm_fiber_length=l_m / arrays.l_opt, cos_pennation=cos_a, converged=converged,
    )
