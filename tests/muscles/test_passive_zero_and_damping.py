"""The two Millard2012EquilibriumMuscle options of the muscle layer (default off): a passive force-length curve that
is 0 below a zero-force length (Thelen 2003 eq. 3 for zero length 1) and fiber damping β (F_M gains F_max β ṽ_M)."""

import math

import numpy as np
import pytest

from drake_limb.errors import InputError
from drake_limb.model.description import Muscle, PathPoint
from drake_limb.muscles import curves
from drake_limb.muscles.contraction import MuscleArrays, rigid_tendon_force, rigid_tendon_state
from drake_limb.muscles.elastic_tendon import elastic_tendon_step, initial_fiber_length

PATH = (PathPoint("a", (0, 0, 0)), PathPoint("b", (0, 0, 1)))


def _arrays(zero_length=0.2, damping=0.0, strain=0.7):
    muscles = [Muscle("vasti", 5000.0, 0.10, 0.16, 0.05, PATH, passive_fiber_strain_at_one_norm_force=strain,
                      passive_fiber_zero_length=zero_length, fiber_damping=damping),
               Muscle("hamstrings", 2700.0, 0.12, 0.37, 0.0, PATH, passive_fiber_strain_at_one_norm_force=strain,
                      passive_fiber_zero_length=zero_length, fiber_damping=damping)]
    return MuscleArrays.from_muscles(muscles)


def test_zero_length_one_is_thelens_curve_and_slack_below_it():
    e0 = 0.7
    assert curves.passive_force_length(1.0, e0, 1.0) == 0.0
    assert curves.passive_force_length(1.0 + e0, e0, 1.0) == pytest.approx(1.0, rel=1e-14)
    for x in (0.5, 0.9, 0.999):
        assert curves.passive_force_length(x, e0, 1.0) == 0.0
        assert curves.passive_force_length_derivative(x, e0, 1.0) == 0.0
    for x in (1.05, 1.3, 1.6):  # Thelen 2003 eq. 3: (exp(kPE (l̃ - 1)/e0) - 1) / (exp(kPE) - 1), kPE = 4
        thelen = (math.exp(4.0 * (x - 1.0) / e0) - 1.0) / (math.exp(4.0) - 1.0)
        assert curves.passive_force_length(x, e0, 1.0) == pytest.approx(thelen, rel=1e-13)
        h = 1e-6
        fd = (curves.passive_force_length(x + h, e0, 1.0) - curves.passive_force_length(x - h, e0, 1.0)) / (2 * h)
        assert curves.passive_force_length_derivative(x, e0, 1.0) == pytest.approx(fd, rel=1e-7)


def test_default_zero_length_keeps_de_grootes_curve_and_bad_values_raise():
    x = np.linspace(0.1, 1.7, 9)  # below 0.2 too: the default keeps the (negative) formula there
    np.testing.assert_array_equal(curves.passive_force_length(x, 0.6, 0.2), curves.passive_force_length(x, 0.6))
    with pytest.raises(InputError, match="passive_fiber_zero_length"):
        curves.passive_force_length(1.0, 0.6, 1.7)
    with pytest.raises(InputError, match="passive_fiber_zero_length"):
        Muscle("m", 100.0, 0.1, 0.2, 0.0, PATH, passive_fiber_zero_length=0.1)
    with pytest.raises(InputError, match="fiber_damping"):
        Muscle("m", 100.0, 0.1, 0.2, 0.0, PATH, fiber_damping=-0.1)


def test_fused_curves_follow_the_zero_length():
    nl = np.linspace(0.6, 1.6, 11)
    fused = curves.FusedCurves(np.full(11, 0.7), np.full(11, 0.049), np.full(11, 1.0))
    _, _, fpe, dfpe, *_ = fused(nl, np.zeros(11), np.ones(11))
    np.testing.assert_allclose(fpe, curves.passive_force_length(nl, 0.7, 1.0), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(dfpe, curves.passive_force_length_derivative(nl, 0.7, 1.0), rtol=1e-12, atol=1e-15)


def test_elastic_step_balances_the_damped_fiber_force():
    arrays = _arrays(zero_length=1.0, damping=0.1)
    a, dt = np.array([0.1, 0.05]), 1e-3
    l_mt = arrays.l_ts * 1.01 + arrays.l_opt * 1.05
    l_prev = initial_fiber_length(a, l_mt, arrays)
    st = elastic_tendon_step(a, l_mt + 0.003, l_prev, dt, arrays)  # lengthening: damping resists
    nl = st.fiber_length / arrays.l_opt
    nv = (st.fiber_length - l_prev) / (dt * arrays.v_max * arrays.l_opt)
    fiber = arrays.F_max * (a * curves.active_force_length(nl) * curves.force_velocity(nv)
                            + curves.passive_force_length(nl, 0.7, 1.0) + 0.1 * nv)
    np.testing.assert_allclose(st.tendon_force, fiber * st.cos_pennation, rtol=1e-6, atol=0.2)
    undamped = elastic_tendon_step(a, l_mt + 0.003, l_prev, dt, _arrays(zero_length=1.0))
    assert np.all(nv > 0) and np.all(st.tendon_force > undamped.tendon_force)


def test_rigid_tendon_damping_is_passive_force():
    arrays, plain = _arrays(zero_length=1.0, damping=0.1), _arrays(zero_length=1.0)
    l_mt, v_mt = arrays.l_ts + 1.1 * arrays.l_opt, np.array([0.3, -0.2])
    st = rigid_tendon_state(l_mt, v_mt, arrays)
    damped, undamped = rigid_tendon_force(0.2, st, arrays), rigid_tendon_force(0.2, st, plain)
    np.testing.assert_allclose(damped.passive - undamped.passive,
                               arrays.F_max * 0.1 * st.norm_fiber_velocity * st.cos_pennation, rtol=1e-12)
    np.testing.assert_allclose(damped.active_per_activation, undamped.active_per_activation)


def test_autodiff_step_with_the_options_matches_finite_differences():
    from pydrake.autodiffutils import InitializeAutoDiff

    arrays = _arrays(zero_length=1.0, damping=0.1)
    a, dt = np.array([0.1, 0.05]), 1e-3
    l_mt = arrays.l_ts * 1.01 + arrays.l_opt * 1.05 + 0.003
    l_prev = initial_fiber_length(a, l_mt - 0.003, arrays)
    st = elastic_tendon_step(a, InitializeAutoDiff(l_mt).flatten(), l_prev, dt, arrays)
    h = 1e-7
    fd = (elastic_tendon_step(a, l_mt + h, l_prev, dt, arrays).tendon_force
          - elastic_tendon_step(a, l_mt - h, l_prev, dt, arrays).tendon_force) / (2 * h)
    np.testing.assert_allclose([f.derivatives()[i] for i, f in enumerate(st.tendon_force)], fd, rtol=1e-3)
    x = InitializeAutoDiff(np.array([0.9, 1.2])).flatten()
    f = curves.passive_force_length(x, 0.7, 1.0)
    assert f[0].value() == 0.0 and np.all(f[0].derivatives() == 0.0)  # slack: an AutoDiffXd zero
