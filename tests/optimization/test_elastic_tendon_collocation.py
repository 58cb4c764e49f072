"""Elastic tendon in the collocation (De Groote 2016 implicit formulation, ``KnotDynamics(tendon="elastic")``):
hand-assembled partials against central finite differences, a static hold whose tendon force and fiber length are
known (statics, and the forward simulation's own equilibrium in ``drake_limb.muscles.elastic_tendon``), and the
rigid tendon recovered by a stiff one."""

from __future__ import annotations

import numpy as np
from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff

from drake_limb.model.description import Muscle, PathPoint
from drake_limb.muscles import curves
from drake_limb.muscles.contraction import MuscleArrays, elastic_tendon_equilibrium
from drake_limb.muscles.elastic_tendon import elastic_tendon_step, initial_fiber_length
from drake_limb.muscles.paths import MusclePaths
from drake_limb.optimization.knot_dynamics import KnotDynamics
from drake_limb.optimization.partials import elastic_tendon_partials
from drake_limb.optimization.transcription import CollocationWeights, TrapezoidalTracking
from tests.optimization.arm import G, L_COM, M_ARM, arm_plant


def _fd(f, x, h=1e-6):
    return np.stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))], axis=1)


# ----------------------------------------------------------------------------------------------------------------
# An arm of mass m (centre of mass at L) hinged at the origin about z, gravity −y, lifted by muscles from
# (0, h, 0) on the world to (d, 0, 0) on the arm: at θ = 0, l_MT = sqrt(d² + h²) and the moment arm r = h d / l_MT.
# ----------------------------------------------------------------------------------------------------------------


def _muscle(name, h, d, F, l_opt, l_ts, alpha0, strain=curves.DEFAULT_TENDON_STRAIN):
    return Muscle(name=name, max_isometric_force=F, optimal_fiber_length=l_opt, tendon_slack_length=l_ts,
                  pennation_angle_at_optimal=alpha0, tendon_strain_at_one_norm_force=strain,
                  path=(PathPoint("world", (0.0, h, 0.0)), PathPoint("arm", (d, 0.0, 0.0))))


def _lifter(strain=curves.DEFAULT_TENDON_STRAIN):
    return _muscle("lifter", 0.3, 0.2, 200.0, 0.11, 0.25, 0.15, strain)


def _helper(strain=curves.DEFAULT_TENDON_STRAIN):
    return _muscle("helper", 0.2, 0.15, 300.0, 0.09, 0.16, 0.3, strain)


def _arm(muscles, tendon):
    plant = arm_plant()
    arrays = MuscleArrays.from_muscles(muscles)
    return KnotDynamics(plant, ["theta"], paths=MusclePaths(plant, tuple(muscles)), arrays=arrays, tendon=tendon)


# ----------------------------------------------------------------------------------------------------------------
# (a) Partials.
# ----------------------------------------------------------------------------------------------------------------
def test_fiber_equilibrium_partials_match_central_differences():
    arrays = MuscleArrays.from_muscles([_lifter(), _helper(), _muscle("stiff", 0.1, 0.1, 900.0, 0.05, 0.3, 0.0,
                                                                      0.02)])
    rng = np.random.default_rng(3)
    x = np.concatenate([np.array([0.37, 0.26, 0.36]), rng.uniform(-0.3, 0.3, 3), rng.uniform(0.05, 0.9, 3),
                        rng.uniform(0.1, 1.2, 3), rng.uniform(-8.0, 8.0, 3)])
    beta = np.full(3, 0.01)
    split = lambda y: [y[3 * c:3 * c + 3] for c in range(5)]  # noqa: E731
    p = elastic_tendon_partials(*split(x), arrays, beta)
    fd = _fd(lambda y: elastic_tendon_partials(*split(y), arrays, beta).residual, x)
    for c, name in enumerate(("d_length", "d_speed", "d_activation", "d_force", "d_force_rate")):
        block = fd[:, 3 * c:3 * c + 3]
        np.testing.assert_allclose(np.diag(block), getattr(p, name), rtol=1e-6, atol=1e-9, err_msg=name)
        assert np.abs(block - np.diag(np.diag(block))).max() == 0.0   # element-wise over muscles
    # At zero fiber velocity the residual is the forward simulation's static equilibrium (contraction.py).
    a, l_mt = x[6:9], x[0:3]
    eq = elastic_tendon_equilibrium(a, l_mt, arrays)
    r = elastic_tendon_partials(l_mt, np.zeros(3), a, eq.norm_tendon_force, np.zeros(3), arrays)
    assert np.abs(r.residual).max() < 1e-12
    np.testing.assert_allclose(r.fiber_length, eq.fiber_length, rtol=1e-12)


def test_knot_constraints_jacobians_match_central_differences_and_reach_drake():
    dyn = _arm([_lifter(), _helper()], "elastic")
    N = 5
    t = np.linspace(0.0, 0.2, N)
    q = 0.1 * np.sin(5 * t)[:, None]
    p = TrapezoidalTracking(dyn, t, q, 0.5 * np.cos(5 * t)[:, None], np.zeros((N, 1)), q, reserve_bound=10.0,
                            muscles=["lifter", "helper"], torque_scale=1.0)
    assert p.elastic and p.FT.shape == (N, 2) and p.S.shape == (N, 2)
    rng = np.random.default_rng(0)
    i, k, n = 2, 1, 2
    # fiber equilibrium w.r.t. [q, v, a, F̃ᵀ, dF̃ᵀ]
    x = np.concatenate([[0.07], [0.4], rng.uniform(0.05, 0.6, n), rng.uniform(0.05, 0.8, n), rng.uniform(-5, 5, n)])
    _, J, _ = p.fiber_equilibrium(i, x)
    fd = _fd(lambda y: p.fiber_equilibrium(i, y, jacobian=False)[0], x)
    assert np.abs(J - fd).max() < 1e-6 * np.abs(fd).max(), np.abs(J - fd).max()
    pattern = set(dyn.equilibrium_pattern())
    assert all((r, c) in pattern for r, c in zip(*np.nonzero(np.abs(fd) > 1e-10)))
    # Drake receives J with the rate column scaled (variable s = dF̃ᵀ/10) through the AutoDiffXd outputs.
    binding = next(b for g, kk, b, *_ in p._bindings if g == "fiber_equilibrium" and kk == i)
    xs = x.copy()
    xs[2 * k + 2 * n:] /= p.FORCE_RATE_SCALE
    out = binding.evaluator().Eval(InitializeAutoDiff(xs))
    Js = J.copy()
    Js[:, 2 * k + 2 * n:] *= p.FORCE_RATE_SCALE
    np.testing.assert_allclose(ExtractGradient(out), Js, rtol=1e-12, atol=1e-12)
    # dynamics residual w.r.t. [q, v, v̇, F̃ᵀ, r]: the muscle force is F_max F̃ᵀ
    y = np.concatenate([[0.07], [0.4], [1.5], rng.uniform(0.05, 0.8, n), [0.3]])
    res, Jd = p.knot_residual(i, y)
    fdd = _fd(lambda z: p.knot_residual(i, z, jacobian=False)[0].value, y)
    assert np.abs(Jd - fdd).max() < 1e-6 * np.abs(fdd).max()
    np.testing.assert_allclose(res.muscle_force, dyn.arrays.F_max * y[3:3 + n], rtol=1e-15)


# ----------------------------------------------------------------------------------------------------------------
# (b) Static hold: the tendon must carry F_T = m g L / r; the optimum's activation is the cheapest that balances
# the fiber at the tendon length of that force, and its fiber length is the forward simulation's equilibrium.
# ----------------------------------------------------------------------------------------------------------------
def test_static_hold_tendon_force_and_fiber_length_match_statics_and_forward_simulation():
    muscle = _lifter()
    dyn = _arm([muscle], "elastic")
    N = 11
    t = np.linspace(0.0, 0.2, N)
    z = np.zeros((N, 1))
    problem = TrapezoidalTracking(dyn, t, z, z, z, z, weights=CollocationWeights(activation=1.0, tracking=0.0),
                                  reserve_bound=None, q_bounds=([0.0], [0.0]), boundary={"initial": {"v": [0.0]}},
                                  muscles=["lifter"], torque_scale=1.0)
    sol = problem.solve("snopt", tolerance=1e-8)
    assert sol.success, sol.status
    assert sol.tendon == "elastic"
    h, d, F = 0.3, 0.2, muscle.max_isometric_force
    l_mt = np.hypot(d, h)
    ft_star = M_ARM * G * L_COM / (h * d / l_mt) / F          # statics
    np.testing.assert_allclose(sol.norm_tendon_force[:, 0], ft_star, rtol=1e-6)
    np.testing.assert_allclose(sol.muscle_force[:, 0], F * ft_star, rtol=1e-6)
    assert np.abs(sol.norm_tendon_force_rate).max() < 1e-3 and np.abs(sol.norm_fiber_velocity).max() < 1e-5
    # The cheapest activation from the curves (independent of the transcription): l_T = l_TS f_T⁻¹(F̃ᵀ*),
    # x = l_MT − l_T, l_M = sqrt(x² + w²), a* = (F̃ᵀ*/cos α − f_PE(l̃_M)) / (f_L(l̃_M) f_V(0)).
    arrays = dyn.arrays
    x = l_mt - muscle.tendon_slack_length * curves.tendon_force_length_inverse(ft_star)
    l_m = np.hypot(x, arrays.width[0])
    nl = l_m / muscle.optimal_fiber_length
    a_star = (ft_star * l_m / x - curves.passive_force_length(nl)) / (
        curves.active_force_length(nl) * curves.force_velocity(0.0))
    assert 0.1 < a_star < 0.5
    np.testing.assert_allclose(sol.activation[:, 0], a_star, rtol=1e-5)
    np.testing.assert_allclose(sol.fiber_length[:, 0], l_m, rtol=1e-7)
    # Forward simulation at the optimum's activation: its static equilibrium (the initial fiber length of
    # elastic_tendon.py) and one implicit simulation step from there give the same fiber length and tendon force.
    a = np.array([sol.activation[N // 2, 0]])
    l0 = initial_fiber_length(a, np.array([l_mt]), arrays)
    np.testing.assert_allclose(sol.fiber_length[:, 0], l0[0], rtol=1e-6)
    step = elastic_tendon_step(a, np.array([l_mt]), l0, 1e-3, arrays, iterations=50, tolerance=1e-12)
    np.testing.assert_allclose(step.fiber_length, l0, rtol=1e-10)
    np.testing.assert_allclose(step.tendon_force / F, sol.norm_tendon_force[N // 2], rtol=1e-6)
    np.testing.assert_allclose(sol.norm_fiber_length[:, 0], l_m / muscle.optimal_fiber_length, rtol=1e-7)


# ----------------------------------------------------------------------------------------------------------------
# (c) Two synergists lifting the arm through a prescribed swing θ = 0.1 sin(2π t) (muscle redundancy problem:
# their force split comes from min ∫Σa²). A stiff elastic tendon gives the rigid tendon's forces; the default
# tendon (strain 0.049 at F_max) visibly does not, so the test can tell them apart.
# ----------------------------------------------------------------------------------------------------------------
def _swing(strain, tendon):
    dyn = _arm([_lifter(strain), _helper(strain)], tendon)
    N, T, A0 = 21, 1.0, 0.1
    t = np.linspace(0.0, T, N)
    w = 2 * np.pi / T
    q, v, vd = (A0 * np.sin(w * t))[:, None], (A0 * w * np.cos(w * t))[:, None], (-A0 * w * w * np.sin(w * t))[:, None]
    p = TrapezoidalTracking(dyn, t, q, v, vd, q, weights=CollocationWeights(activation=1.0, tracking=0.0),
                            reserve_bound=None, muscles=["lifter", "helper"], torque_scale=1.0)
    p.fix_kinematics(q, v, vd)
    sol = p.solve("snopt", tolerance=1e-8)
    assert sol.success, sol.status
    return sol


def test_stiff_elastic_tendon_gives_the_rigid_tendon_forces():
    rigid = _swing(curves.DEFAULT_TENDON_STRAIN, "rigid")
    stiff = _swing(0.002, "elastic")
    compliant = _swing(curves.DEFAULT_TENDON_STRAIN, "elastic")
    peak = rigid.muscle_force.max(axis=0)
    d_stiff = np.abs(stiff.muscle_force - rigid.muscle_force).max(axis=0) / peak
    d_compliant = np.abs(compliant.muscle_force - rigid.muscle_force).max(axis=0) / peak
    assert d_stiff.max() < 2e-3, d_stiff
    assert d_compliant.min() > 5 * d_stiff.max(), (d_compliant, d_stiff)
    np.testing.assert_allclose(stiff.activation, rigid.activation, rtol=0.01)
    np.testing.assert_allclose(stiff.norm_fiber_length, rigid.norm_fiber_length, rtol=2e-3)
    # the joint moment is the same in all three (prescribed motion, no reserves)
    np.testing.assert_allclose(stiff.muscle_moment, rigid.muscle_moment, rtol=1e-6, atol=1e-9)
    assert stiff.objective_terms["tendon_force_rate"] < 1e-3 * stiff.objective


def test_gait_elastic_problem_from_the_scenario_field_and_its_jacobians(root):
    """The gait scenario's muscles.tendon (elastic) selects the elastic collocation; its knot Jacobians on the
    19-muscle gait2392 leg match central differences (path-dependent columns by forward differences inside)."""
    from drake_limb.optimization.tracking import build_gait_problem, collocation_tendon, load_optimization_scenario

    scenario, spec = load_optimization_scenario(root / "diagrams/optimize_gait_subject01_elastic.yaml",
                                                {"optimization.knots": 4, "optimization.window": [0.80, 0.83]})
    assert scenario.get("muscles.tendon") == "elastic" and spec.tendon is None
    p = build_gait_problem(scenario, spec).problem
    assert p.elastic and p.dyn.tendon == "elastic"
    # optimization.tendon overrides it (the default gait file keeps the rigid collocation that way)
    _, rigid = load_optimization_scenario(root / "diagrams/optimize_gait_subject01.yaml")
    assert rigid.tendon == "rigid" and collocation_tendon(scenario, rigid) == "rigid"
    rng = np.random.default_rng(1)
    i, dyn, k, n = 1, p.dyn, p.k, p.n
    x = np.concatenate([p.q_full[i, dyn.qi], p.v_full[i, dyn.vi], rng.uniform(0.05, 0.6, n), rng.uniform(0.05, 1.0, n),
                        rng.uniform(-3, 3, n)])
    _, J, _ = p.fiber_equilibrium(i, x)
    fd = _fd(lambda y: p.fiber_equilibrium(i, y, jacobian=False)[0], x)
    assert np.abs(J - fd).max() < 1e-5 * np.abs(fd).max(), np.abs(J - fd).max()
    pattern = set(dyn.equilibrium_pattern())
    assert all((r, c) in pattern for r, c in zip(*np.nonzero(np.abs(fd) > 1e-9)))
    y = np.concatenate([p.q_full[i, dyn.qi], p.v_full[i, dyn.vi], p.vdot_full[i, dyn.vi], rng.uniform(0.05, 1.0, n),
                        rng.uniform(-5, 5, k)])
    _, Jd = p.knot_residual(i, y)
    fdd = _fd(lambda z: p.knot_residual(i, z, jacobian=False)[0].value, y)
    assert np.abs(Jd - fdd).max() < 1e-4 * np.abs(fdd).max()
    # the default guess: the static fiber-tendon equilibrium, inside the bounds
    ft = p._values(p.FT, p.prog.initial_guess())
    assert np.all((ft >= 0) & (ft <= 5)) and np.all(np.isfinite(ft))
