"""Normalized Hill-type muscle curves of OpenSim's ``DeGrooteFregly2016Muscle``.

Every curve follows De Groote, Kinney, Rao & Fregly (2016), "Evaluation of direct collocation optimal control
problem formulations for solving the muscle redundancy problem", Ann Biomed Eng 44(10):2922-2936, supplementary
material, with the corrections OpenSim documents in ``OpenSim/Actuators/DeGrooteFregly2016Muscle.h``
(opensim-core 4.x; called "OpenSim" below):

- active force-length: constants from simtk.org/projects/optcntrlmuscle, b11 modified so that f_L(1) = 1; the
  Gaussian-like denominator is squared (the supplement's typo);
- force-velocity: d1 and d4 re-solved so that f_V(-1) = 0 and f_V(0) = 1; the inverse has the "- d3" the
  supplement omits;
- passive force-length: offset so that f_PE(0.2) = 0 (0.2 = OpenSim's minimum normalized fiber length) instead
  of f_PE(1) = 0;
- tendon: c2 = 1.0 and c3 = 0.2 (not 0.995 / 0.250), kT from the tendon strain at one normalized force
  (default 0.049, not kT = 35).

Scalar-generic: each function takes a Python float, a numpy float array, a ``pydrake.autodiffutils.AutoDiffXd``
scalar, or a numpy object array of them. Only arithmetic and the helpers ``_exp``/``_log``/``_sqrt``/``_sinh``/
``_cosh``/``_tanh`` (numpy for floats, element-wise ``pydrake.math`` otherwise) are used; no branch on values.
Curve parameters (strains, width scale) are plain floats or float arrays (one per muscle, broadcasting).
"""

from __future__ import annotations

import numpy as np

from drake_limb.errors import InputError

# --------------------------------------------------------------------------------------------------------------
# Scalar-generic elementary functions.
# --------------------------------------------------------------------------------------------------------------


def _is_float_like(x) -> bool:
    if isinstance(x, np.ndarray):
        return x.dtype != object
    return isinstance(x, (float, int, np.floating, np.integer))


def _elementwise(np_fn, drake_name: str):
    def fn(x):
        if isinstance(x, (list, tuple)):
            x = np.asarray(x)
        if _is_float_like(x):
            return np_fn(x)
        import pydrake.math as dm

        dr_fn = getattr(dm, drake_name)
        if isinstance(x, np.ndarray):
            return np.vectorize(dr_fn, otypes=[object])(x)
        return dr_fn(x)

    fn.__name__ = f"_{drake_name}"
    return fn


_exp = _elementwise(np.exp, "exp")
_log = _elementwise(np.log, "log")
_sqrt = _elementwise(np.sqrt, "sqrt")
_sinh = _elementwise(np.sinh, "sinh")
_cosh = _elementwise(np.cosh, "cosh")
_tanh = _elementwise(np.tanh, "tanh")


def _arg(x):
    """Lists become arrays; everything else passes through unchanged (AutoDiffXd scalars included)."""
    return np.asarray(x) if isinstance(x, (list, tuple)) else x


def _positive(value, what: str) -> np.ndarray | float:
    v = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise InputError(f"{what} must be positive and finite, got {value!r}")
    return v if v.ndim else float(v)


# --------------------------------------------------------------------------------------------------------------
# Constants (OpenSim DeGrooteFregly2016Muscle.h, "Curve parameters").
# --------------------------------------------------------------------------------------------------------------

# Active force-length: (b1, b2, b3, b4) of the three Gaussian-like terms.
ACTIVE_FL_PARAMS = (
    (0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
    (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
    (0.1, 1.0, 0.353553390593274, 0.0),  # b33 = 0.5 * sqrt(0.5)
)
# Passive force-length exponential shape factor, and the normalized fiber length where f_PE = 0.
KPE = 4.0
MIN_NORM_FIBER_LENGTH = 0.2
MAX_NORM_FIBER_LENGTH = 1.8
# Tendon force-length.
C1, C2, C3 = 0.200, 1.0, 0.200
# Force-velocity.
D1, D2, D3, D4 = -0.3211346127989808, -8.149, -0.374, 0.8825327733249912

DEFAULT_PASSIVE_STRAIN = 0.6
DEFAULT_TENDON_STRAIN = 0.049


# --------------------------------------------------------------------------------------------------------------
# Active force-length.
# --------------------------------------------------------------------------------------------------------------


def active_force_length(norm_fiber_length, width_scale=1.0):
    """Active force-length multiplier f_L(l̃_M): sum of three Gaussian-like curves, f_L(1) = 1."""
    s = _positive(width_scale, "active_force_width_scale")
    # OpenSim calcActiveForceLengthMultiplier: x = (l̃_M - 1)/scale + 1 (peak stays at 1, width scaled).
    x = (_arg(norm_fiber_length) - 1.0) / s + 1.0
    total = 0.0
    for b1, b2, b3, b4 in ACTIVE_FL_PARAMS:
        # De Groote 2016 suppl. (squared denominator, per OpenSim calcGaussianLikeCurve):
        #   g(x) = b1 exp(-0.5 (x - b2)^2 / (b3 + b4 x)^2)
        d = b3 + b4 * x
        total = total + b1 * _exp(-0.5 * (x - b2) * (x - b2) / (d * d))
    return total


def active_force_length_derivative(norm_fiber_length, width_scale=1.0):
    """d f_L / d l̃_M."""
    s = _positive(width_scale, "active_force_width_scale")
    x = (_arg(norm_fiber_length) - 1.0) / s + 1.0
    total = 0.0
    for b1, b2, b3, b4 in ACTIVE_FL_PARAMS:
        # dg/dx = g(x) (b2 - x)(b3 + b2 b4) / (b3 + b4 x)^3   (OpenSim calcGaussianLikeCurveDerivative);
        # chain rule dx/dl̃_M = 1/scale.
        d = b3 + b4 * x
        g = b1 * _exp(-0.5 * (x - b2) * (x - b2) / (d * d))
        total = total + g * (b2 - x) * (b3 + b2 * b4) / (d * d * d)
    return total / s


# --------------------------------------------------------------------------------------------------------------
# Passive force-length.
# --------------------------------------------------------------------------------------------------------------


def _passive_constants(strain_at_one, zero_length=MIN_NORM_FIBER_LENGTH):
    e0 = _positive(strain_at_one, "passive_fiber_strain_at_one_norm_force")
    l0 = np.asarray(zero_length, dtype=float)
    if not np.all(np.isfinite(l0)) or np.any(l0 < MIN_NORM_FIBER_LENGTH) or np.any(l0 >= 1.0 + e0):
        raise InputError(f"passive_fiber_zero_length must be in [{MIN_NORM_FIBER_LENGTH}, 1 + strain at one), "
                         f"got {zero_length!r}")
    # OpenSim calcPassiveForceMultiplier: offset = exp(kPE (l̃_min - 1)/e0), denom = exp(kPE) - offset
    # (l̃_min = zero_length, 0.2 there).
    offset = np.exp(KPE * (l0 - 1.0) / e0)
    return e0, offset, np.exp(KPE) - offset, l0 if l0.ndim else float(l0)


def _slack_below(value, norm_fiber_length, zero_length):
    """0 where l̃_M < zero_length > 0.2 (a fiber slack below its zero-force length); ``value`` elsewhere. With the
    default zero_length = 0.2 nothing changes (the formula is kept below 0.2, as OpenSim does)."""
    if np.all(np.asarray(zero_length) <= MIN_NORM_FIBER_LENGTH):
        return value
    slack = (_arg(norm_fiber_length) < zero_length) & (np.asarray(zero_length) > MIN_NORM_FIBER_LENGTH)
    return np.where(slack, 0.0 * value + 0.0, value)  # 0 · value: an AutoDiffXd zero where value is one


def passive_force_length(norm_fiber_length, strain_at_one=DEFAULT_PASSIVE_STRAIN,
                         zero_length=MIN_NORM_FIBER_LENGTH):
    """Passive force-length multiplier f_PE(l̃_M): 0 at l̃_M = zero_length, 1 at l̃_M = 1 + strain_at_one.

    zero_length = 0.2 (default, OpenSim DeGrooteFregly2016Muscle): negative below 0.2 (OpenSim keeps the formula
    there too); f_PE(1) = 0.0182 for the default strain. zero_length = 1 is Thelen (2003) eq. 3's curve, 0 below
    l̃_M = 1 like Millard (2013)'s default passive curve (strain at zero force 0); zero_length in [0.2, 1 + ε0).
    """
    e0, offset, denom, l0 = _passive_constants(strain_at_one, zero_length)
    # f_PE = (exp(kPE (l̃_M - 1)/e0) - offset) / (exp(kPE) - offset)   (OpenSim; offset = 1 for zero_length = 1,
    # Thelen 2003 eq. 3 and De Groote 2016 suppl.), and 0 below zero_length > 0.2.
    return _slack_below((_exp(KPE * (_arg(norm_fiber_length) - 1.0) / e0) - offset) / denom, norm_fiber_length, l0)


def passive_force_length_derivative(norm_fiber_length, strain_at_one=DEFAULT_PASSIVE_STRAIN,
                                    zero_length=MIN_NORM_FIBER_LENGTH):
    """d f_PE / d l̃_M."""
    e0, _, denom, l0 = _passive_constants(strain_at_one, zero_length)
    # d f_PE/d l̃_M = kPE exp(kPE (l̃_M - 1)/e0) / (e0 (exp(kPE) - offset))   (OpenSim); 0 where slack.
    return _slack_below(KPE * _exp(KPE * (_arg(norm_fiber_length) - 1.0) / e0) / (e0 * denom), norm_fiber_length, l0)


# --------------------------------------------------------------------------------------------------------------
# Force-velocity (ṽ_M = v_M / (v_max l_opt), positive = lengthening; domain [-1, 1], range [0, 1.794]).
# --------------------------------------------------------------------------------------------------------------


def force_velocity(norm_fiber_velocity):
    """Force-velocity multiplier f_V(ṽ_M): f_V(-1) = 0, f_V(0) = 1, f_V(1) = 1.7943 (eccentric plateau)."""
    t = D2 * _arg(norm_fiber_velocity) + D3
    # De Groote 2016 suppl. / OpenSim calcForceVelocityMultiplier:
    #   f_V = d1 log(t + sqrt(t^2 + 1)) + d4,  t = d2 ṽ_M + d3
    return D1 * _log(t + _sqrt(t * t + 1.0)) + D4


def force_velocity_derivative(norm_fiber_velocity):
    """d f_V / d ṽ_M."""
    t = D2 * _arg(norm_fiber_velocity) + D3
    # d/dṽ [d1 asinh(d2 ṽ + d3)] = d1 d2 / sqrt((d2 ṽ + d3)^2 + 1)
    return D1 * D2 / _sqrt(t * t + 1.0)


def force_velocity_inverse(f_v):
    """ṽ_M such that f_V(ṽ_M) = f_v."""
    # OpenSim calcForceVelocityInverseCurve (supplement corrected with "- d3"):
    #   ṽ_M = (sinh((f_V - d4)/d1) - d3) / d2
    return (_sinh((_arg(f_v) - D4) / D1) - D3) / D2


def force_velocity_inverse_derivative(f_v):
    """d ṽ_M / d f_V of the inverse curve."""
    # d/df [(sinh((f - d4)/d1) - d3)/d2] = cosh((f - d4)/d1) / (d1 d2)
    return _cosh((_arg(f_v) - D4) / D1) / (D1 * D2)


# --------------------------------------------------------------------------------------------------------------
# Tendon force-length (l̃_T = l_T / l_TS).
# --------------------------------------------------------------------------------------------------------------


def tendon_stiffness_parameter(strain_at_one=DEFAULT_TENDON_STRAIN):
    """kT = ln((1 + c3)/c1) / (1 + ε_T0 - c2)  (OpenSim extendFinalizeFromProperties); 36.57 for ε_T0 = 0.049."""
    e = _positive(strain_at_one, "tendon_strain_at_one_norm_force")
    return np.log((1.0 + C3) / C1) / (1.0 + e - C2)


def tendon_force_length(norm_tendon_length, strain_at_one=DEFAULT_TENDON_STRAIN):
    """Normalized tendon force f_T(l̃_T): 0 at l̃_T = 1 (c1 = c3), 1 at l̃_T = 1 + strain_at_one, → -0.2 below."""
    kt = tendon_stiffness_parameter(strain_at_one)
    # De Groote 2016 suppl. / OpenSim calcTendonForceMultiplier: f_T = c1 exp(kT (l̃_T - c2)) - c3
    return C1 * _exp(kt * (_arg(norm_tendon_length) - C2)) - C3


def tendon_force_length_derivative(norm_tendon_length, strain_at_one=DEFAULT_TENDON_STRAIN):
    """d f_T / d l̃_T."""
    kt = tendon_stiffness_parameter(strain_at_one)
    # d f_T/d l̃_T = c1 kT exp(kT (l̃_T - c2))   (OpenSim calcTendonForceMultiplierDerivative)
    return C1 * kt * _exp(kt * (_arg(norm_tendon_length) - C2))


def tendon_force_length_inverse(norm_force, strain_at_one=DEFAULT_TENDON_STRAIN):
    """l̃_T such that f_T(l̃_T) = norm_force (defined for norm_force > -c3)."""
    kt = tendon_stiffness_parameter(strain_at_one)
    # OpenSim calcTendonForceLengthInverseCurve: l̃_T = log((f_T + c3)/c1)/kT + c2
    return _log((_arg(norm_force) + C3) / C1) / kt + C2


def tendon_force_length_inverse_derivative(norm_force, strain_at_one=DEFAULT_TENDON_STRAIN):
    """d l̃_T / d f_T of the inverse curve."""
    kt = tendon_stiffness_parameter(strain_at_one)
    # d/df [log((f + c3)/c1)/kT + c2] = 1 / (kT (f + c3))
    return 1.0 / (kt * (_arg(norm_force) + C3))


# --------------------------------------------------------------------------------------------------------------
# Fused float-only evaluation for hot loops (same constants and formulas as above; tested equal to them).
# --------------------------------------------------------------------------------------------------------------


class FusedCurves:
    """Values and derivatives of f_L, f_PE, f_V, f_T in one pass for float arrays, with per-muscle constants
    precomputed (passive and tendon strains). Used by the implicit elastic-tendon step, where the generic
    scalar-generic functions' per-call overhead would dominate."""

    def __init__(self, passive_strain, tendon_strain, passive_zero_length=MIN_NORM_FIBER_LENGTH):
        e0 = np.asarray(passive_strain, dtype=float)
        self._pe_k = KPE / e0
        _, self._pe_offset, self._pe_denom, self._pe_zero = _passive_constants(e0, passive_zero_length)
        self._kt = np.log((1.0 + C3) / C1) / (1.0 + np.asarray(tendon_strain, dtype=float) - C2)

    def __call__(self, nl, nv, nt):
        """(f_L, f_L', f_PE, f_PE', f_V, f_V', f_T, f_T') at normalized fiber length/velocity, tendon length."""
        fl = np.zeros_like(nl)
        dfl = np.zeros_like(nl)
        for b1, b2, b3, b4 in ACTIVE_FL_PARAMS:
            d = b3 + b4 * nl
            g = b1 * np.exp(-0.5 * (nl - b2) ** 2 / (d * d))
            fl += g
            dfl += g * (b2 - nl) * (b3 + b2 * b4) / (d * d * d)
        e = np.exp(self._pe_k * (nl - 1.0))
        fpe, dfpe = (e - self._pe_offset) / self._pe_denom, self._pe_k * e / self._pe_denom
        fpe, dfpe = _slack_below(fpe, nl, self._pe_zero), _slack_below(dfpe, nl, self._pe_zero)
        t = D2 * nv + D3
        root = np.sqrt(t * t + 1.0)
        fv, dfv = D1 * np.log(t + root) + D4, D1 * D2 / root
        et = C1 * np.exp(self._kt * (nt - C2))
        return fl, dfl, fpe, dfpe, fv, dfv, et - C3, self._kt * et
