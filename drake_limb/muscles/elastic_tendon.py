"""Elastic-tendon contraction, one backward-Euler step per simulation step (vectorized over muscles; floats, or
AutoDiffXd object arrays with implicit-function-theorem derivatives of the solution, ``_autodiff_step``).

Unknown: the fiber length along the tendon x = l_M cos α (constant width w: l_M = sqrt(x² + w²), cos α = x/l_M),
so the tendon length is l_T = l_MT − x. With the fiber velocity taken as the backward difference of the fiber
length over the step, v_M = (l_M − l_M,prev)/Δt, ṽ_M = v_M/(v_max l_opt), the fiber–tendon force balance
(De Groote et al. 2016; OpenSim DeGrooteFregly2016Muscle; the fiber damping β of Millard2012EquilibriumMuscle,
default 0)

    g(x) = F_max f_T(l_T/l_TS) − F_max (a f_L(l̃_M) f_V(ṽ_M) + f_PE(l̃_M) + β ṽ_M) cos α = 0

is solved by safeguarded Newton iterations (bracketed bisection fallback). g decreases with x (tendon force falls,
fiber force rises), so the root is unique in the bracket. The implicit step is what makes the stiff
fiber–tendon dynamics stable at Δt = 1 ms; an explicit step of f_V⁻¹ would not be.

For controllers the tendon force is linearized in activation at the solution: by the implicit function theorem
dx/da = −(∂g/∂a)/(∂g/∂x) with ∂g/∂a = −F_max f_L f_V cos α, so dF_T/da = −F_max f_T'(l̃_T)/l_TS · dx/da;
``active_per_activation`` = dF_T/da and ``passive`` = F_T − a dF_T/da.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_limb.muscles import curves
from drake_limb.muscles.autodiff import is_autodiff as _is_object
from drake_limb.muscles.autodiff import values as _values
from drake_limb.muscles.contraction import MuscleArrays, elastic_tendon_equilibrium


class ElasticTendonStep(NamedTuple):
    fiber_length: np.ndarray        # l_M [m] at the end of the step
    norm_fiber_length: np.ndarray
    norm_fiber_velocity: np.ndarray
    cos_pennation: np.ndarray
    norm_tendon_length: np.ndarray
    tendon_force: np.ndarray        # F_T [N]
    active_per_activation: np.ndarray  # dF_T/da [N]
    passive: np.ndarray             # F_T − a dF_T/da [N]
    residual: np.ndarray            # |g| [N] at the solution


def initial_fiber_length(a, l_mt, arrays: MuscleArrays) -> np.ndarray:
    """Fiber length of static equilibrium (zero fiber velocity) at activation ``a``."""
    eq = elastic_tendon_equilibrium(a, l_mt, arrays)
    rigid = np.sqrt(np.maximum(l_mt - arrays.l_ts, 1e-3 * arrays.l_opt) ** 2 + arrays.width ** 2)
    return np.where(eq.converged, eq.fiber_length, rigid)


def elastic_tendon_step(a, l_mt, l_m_prev, dt: float, arrays: MuscleArrays, iterations: int = 8,
                        tolerance: float = 1e-4, fused: curves.FusedCurves | None = None,
                        l_mt_speed=None) -> ElasticTendonStep:
    """One implicit step of every muscle's fiber length; see the module docstring.

    Newton starts from the previous fiber length (the solution moves little in one step) and stops when every
    |g| < ``tolerance`` · F_max (at most ``iterations``). ``fused``: precomputed curve constants (pass one to
    avoid rebuilding them every step). ``l_mt_speed`` [m/s]: musculotendon lengthening speed; when given, Newton
    starts from the fiber taking all of it over the step (a stiff tendon's first guess).
    """
    fused = fused or curves.FusedCurves(arrays.passive_strain, arrays.tendon_strain, arrays.passive_zero_length)
    if _is_object(l_mt) or _is_object(a) or _is_object(l_m_prev) or _is_object(l_mt_speed):
        return _autodiff_step(a, l_mt, l_m_prev, dt, arrays, iterations, tolerance, fused, l_mt_speed)
    F, l_opt, l_ts, w = arrays.F_max, arrays.l_opt, arrays.l_ts, arrays.width
    w2 = np.maximum(w * w, (1e-8 * l_opt) ** 2)
    a = np.broadcast_to(np.asarray(a, dtype=float), l_opt.shape)
    scale_v = 1.0 / (dt * arrays.v_max * l_opt)

    lo = 0.05 * l_opt
    hi = np.maximum(l_mt - 0.9 * l_ts, lo + 1e-6)
    x = np.sqrt(np.maximum(l_m_prev ** 2 - w2, 0.0))
    if l_mt_speed is not None:
        x = x + l_mt_speed * dt
    x = np.clip(x, lo, hi)
    for _ in range(iterations):
        g, g_x, parts = _balance(x, a, l_mt, l_m_prev, scale_v, w2, arrays, fused)
        if np.all(np.abs(g) < tolerance * F):
            break
        lo = np.where(g > 0, x, lo)   # g decreases with x: the root is above x where g > 0
        hi = np.where(g > 0, hi, x)
        newton = x - g / np.where(g_x < 0, g_x, -1e-12)
        x = np.where((newton >= lo) & (newton <= hi), newton, 0.5 * (lo + hi))
    else:
        g, g_x, parts = _balance(x, a, l_mt, l_m_prev, scale_v, w2, arrays, fused)
    return _result(a, g, g_x, parts, arrays)


def _balance(x, a, l_mt, l_m_prev, scale_v, w2, arrays: MuscleArrays, fused: curves.FusedCurves):
    """Force balance g(x) (module docstring), ∂g/∂x and the pieces; floats or AutoDiffXd object arrays."""
    F, l_opt, l_ts = arrays.F_max, arrays.l_opt, arrays.l_ts
    l_m = np.sqrt(x * x + w2)
    cos_a = x / l_m
    nl = l_m / l_opt
    nv = (l_m - l_m_prev) * scale_v
    nt = (l_mt - x) / l_ts
    fl, dfl, fpe, dfpe, fv, dfv, ft, dft = fused(nl, nv, nt)
    # A slack tendon carries no force: De Groote's f_T goes to −0.2 below slack (a push of 0.2 F_max);
    # clamped at 0 here (stated departure), which lets a slack fiber shorten instead of pushing.
    dft = np.where(ft > 0, dft, 0.0)
    ft = np.maximum(ft, 0.0)
    beta = arrays.fiber_damping
    fiber = a * fl * fv + fpe + beta * nv  # + β ṽ_M: fiber damping (Millard2012EquilibriumMuscle)
    g = F * (ft - fiber * cos_a)
    dfiber_dlm = (a * dfl * fv + dfpe) / l_opt + (a * fl * dfv + beta) * scale_v
    # dl_M/dx = cos α, dcos α/dx = w²/l_M³
    g_x = F * (-dft / l_ts - dfiber_dlm * cos_a * cos_a - fiber * w2 / l_m ** 3)
    return g, g_x, (l_m, cos_a, nl, nv, nt, ft, fl, fv, dft)


def _result(a, g, g_x, parts, arrays: MuscleArrays) -> ElasticTendonStep:
    F, l_ts = arrays.F_max, arrays.l_ts
    l_m, cos_a, nl, nv, nt, ft, fl, fv, dft = parts
    tendon_force = F * ft
    dx_da = (F * fl * fv * cos_a) / np.where(g_x < 0, g_x, -1e-12)  # < 0: activation shortens the fiber
    active = -F * dft / l_ts * dx_da
    return ElasticTendonStep(fiber_length=l_m, norm_fiber_length=nl, norm_fiber_velocity=nv, cos_pennation=cos_a,
                             norm_tendon_length=nt, tendon_force=tendon_force, active_per_activation=active,
                             passive=tendon_force - a * active, residual=np.abs(g))


def _autodiff_step(a, l_mt, l_m_prev, dt, arrays, iterations, tolerance, fused, l_mt_speed) -> ElasticTendonStep:
    """``elastic_tendon_step`` with AutoDiffXd inputs: the Newton solve runs on the float values, then the
    solution x* gets the derivatives of the implicit function theorem, dx = −(∂g/∂p dp)/(∂g/∂x), through one
    AutoDiff evaluation of g at x*: x = x* − (g(x*; p) − value(g))/value(∂g/∂x) (value exactly x*, so the
    outputs' values equal the float step's). Every output is then evaluated at that x."""
    n = arrays.l_opt.shape
    a = np.broadcast_to(a if _is_object(a) else np.asarray(a, dtype=float), n)
    l_mt, l_m_prev = np.broadcast_to(l_mt, n), np.broadcast_to(l_m_prev, n)
    w2 = np.maximum(arrays.width ** 2, (1e-8 * arrays.l_opt) ** 2)
    values = elastic_tendon_step(_values(a), _values(l_mt), _values(l_m_prev), dt, arrays, iterations, tolerance,
                                 fused, None if l_mt_speed is None else _values(l_mt_speed))
    x0 = np.sqrt(np.maximum(values.fiber_length ** 2 - w2, 0.0))  # fiber length along the tendon at x*
    scale_v = 1.0 / (dt * arrays.v_max * arrays.l_opt)
    g, g_x, _ = _balance(x0, a, l_mt, l_m_prev, scale_v, w2, arrays, fused)
    slope = _values(g_x)
    x = x0 - (g - _values(g)) / np.where(slope < 0, slope, -1e-12)
    g, g_x, parts = _balance(x, a, l_mt, l_m_prev, scale_v, w2, arrays, fused)
    return _result(a, g, g_x, parts, arrays)
