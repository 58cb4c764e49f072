"""Direct collocation (drake_limb.optimization): analytic optima through the same transcription, hand-assembled
gradients against finite differences, infeasible problems reported without partial files."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia, UnitInertia

from drake_limb.errors import InputError
from drake_limb.model.description import Muscle, PathPoint
from drake_limb.muscles import curves
from drake_limb.muscles.contraction import MuscleArrays
from drake_limb.muscles.paths import MusclePaths
from drake_limb.optimization.knot_dynamics import KnotDynamics
from drake_limb.optimization.transcription import CollocationWeights, TrapezoidalTracking
from tests.optimization.arm import G, L_COM, M_ARM, arm_plant


def _slider(mass: float):
    """A point mass on a prismatic joint along x, no gravity: a double integrator m ẍ = r."""
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("block", SpatialInertia(mass, np.zeros(3), UnitInertia(1e-3, 1e-3, 1e-3)))
    plant.AddJoint(PrismaticJoint("x", plant.world_frame(), body.body_frame(), [1.0, 0.0, 0.0]))
    plant.mutable_gravity_field().set_gravity_vector(np.zeros(3))
    plant.Finalize()
    return plant


@pytest.mark.parametrize("solver", ["snopt", "ipopt"])
def test_rest_to_rest_double_integrator_matches_analytic_optimum(solver):
    # m ẍ = r, x(0) = 0, x(T) = d, ẋ(0) = ẋ(T) = 0, min ∫ r² dt.  Euler-Lagrange: r is linear in t; the boundary
    # conditions give x = d (3s² − 2s³), s = t/T, so r = m ẍ = 6 m d (T − 2t)/T³ and ∫ r² = 12 m² d²/T³.
    m, d, T, N = 2.0, 0.3, 1.0, 41
    plant = _slider(m)
    dyn = KnotDynamics(plant, ["x"])
    t = np.linspace(0.0, T, N)
    z = np.zeros((N, 1))
    problem = TrapezoidalTracking(dyn, t, z, z, z, z, weights=CollocationWeights(activation=0, tracking=0,
                                                                                   reserve=1.0),
                                  reserve_bound=1e3, boundary={"initial": {"q": [0.0], "v": [0.0]},
                                                               "final": {"q": [d], "v": [0.0]}},
                                  torque_scale=1.0)
    sol = problem.solve(solver, tolerance=1e-8)
    assert sol.success, sol.status
    expected_cost = 12 * m**2 * d**2 / T**3
    assert sol.objective == pytest.approx(expected_cost, rel=0.01)
    r_exact = 6 * m * d * (T - 2 * t) / T**3
    err = np.abs(sol.reserve[:, 0] - r_exact) / np.max(np.abs(r_exact))
    # Interior knots within 1 %; the two end knots carry the trapezoid's h/2 weight and deviate by O(h) (2.3 % here).
    assert np.max(err[1:-1]) < 0.01 and np.max(err[[0, -1]]) < 0.03
    s = t / T
    assert np.max(np.abs(sol.q[:, 0] - d * (3 * s**2 - 2 * s**3))) < 0.01 * d
    assert sol.max_violation["dynamics"]["value"] < 1e-6


# ----------------------------------------------------------------------------------------------------------------
# One-muscle static hold: arm of mass m (centre of mass at L) hinged at the origin about z, gravity −y; one muscle
# from (0, h, 0) on the world to (d, 0, 0) on the arm. At θ = 0: l_MT = sqrt(d² + h²), moment arm
# r = h d cos θ / l_MT, gravity moment m g L cos θ, so the hold needs F_T = m g L / r and the cheapest activation is
# a* = (F_T/cos α − F_max f_PE(l̃))/(F_max f_L(l̃) f_V(0)), l̃ = (l_MT − l_TS)/l_opt (rigid tendon, α0 = 0).
# ----------------------------------------------------------------------------------------------------------------
H_ORIGIN, D_INSERT = 0.3, 0.2
MUSCLE = Muscle(name="lifter", max_isometric_force=200.0, optimal_fiber_length=0.11, tendon_slack_length=0.25,
                pennation_angle_at_optimal=0.0,
                path=(PathPoint("world", (0.0, H_ORIGIN, 0.0)), PathPoint("arm", (D_INSERT, 0.0, 0.0))))


def _arm():
    plant = arm_plant()
    arrays = MuscleArrays.from_muscles([MUSCLE])
    return plant, KnotDynamics(plant, ["theta"], paths=MusclePaths(plant, (MUSCLE,)), arrays=arrays)


def _hold_activation() -> float:
    l_mt = np.hypot(D_INSERT, H_ORIGIN)
    r = H_ORIGIN * D_INSERT / l_mt
    nl = (l_mt - MUSCLE.tendon_slack_length) / MUSCLE.optimal_fiber_length
    F = MUSCLE.max_isometric_force
    return (M_ARM * G * L_COM / r - F * curves.passive_force_length(nl)) / (
        F * curves.active_force_length(nl) * curves.force_velocity(0.0))


def _hold_problem(activation_bounds=(0.02, 1.0), N=11):
    plant, dyn = _arm()
    t = np.linspace(0.0, 0.2, N)
    z = np.zeros((N, 1))
    return TrapezoidalTracking(dyn, t, z, z, z, z, weights=CollocationWeights(activation=1.0, tracking=0.0),
                               reserve_bound=None, q_bounds=([0.0], [0.0]), boundary={"initial": {"v": [0.0]}},
                               activation_bounds=activation_bounds, muscles=["lifter"], torque_scale=1.0)


def test_one_muscle_static_hold_activation_balances_gravity():
    a_star = _hold_activation()
    assert 0.1 < a_star < 0.5
    sol = _hold_problem().solve("snopt", tolerance=1e-8)
    assert sol.success, sol.status
    np.testing.assert_allclose(sol.activation[:, 0], a_star, rtol=1e-4)
    np.testing.assert_allclose(sol.excitation[:, 0], a_star, rtol=1e-3)   # ȧ = 0 ⇒ u = a
    assert sol.objective == pytest.approx(0.2 * a_star**2, rel=1e-4)
    np.testing.assert_allclose(sol.muscle_moment[:, 0], M_ARM * G * L_COM, rtol=1e-6)


def test_infeasible_activation_bound_is_reported_not_raised():
    a_star = _hold_activation()
    sol = _hold_problem(activation_bounds=(0.02, 0.5 * a_star)).solve("snopt", tolerance=1e-8)
    assert not sol.success
    assert "Infeasible" in sol.status or "infeasib" in sol.status
    worst = sol.violations[0]
    assert worst["constraint"] == "dynamics" and worst["label"] == "theta" and worst["unit"] == "N m"
    # the muscle at its bound falls short by about half the gravity moment
    assert worst["violation"] > 0.3 * M_ARM * G * L_COM
    assert sol.report()["largest_violations"][0]["constraint"] == "dynamics"


def test_reference_outside_the_range_is_refused_before_solving():
    plant, dyn = _arm()
    t = np.linspace(0.0, 0.2, 5)
    z = np.zeros((5, 1))
    ref = np.radians([[0.0], [10.0], [25.0], [40.0], [10.0]])
    with pytest.raises(InputError, match=r"reference theta = 25\.00 deg at t = 0\.100 s \(2 of 5 knots\).*"
                                         r"\[-20\.00, 20\.00\] deg"):
        TrapezoidalTracking(dyn, t, z, z, z, ref, q_bounds=([np.radians(-20.0)], [np.radians(20.0)]),
                            muscles=["lifter"])


# ----------------------------------------------------------------------------------------------------------------
# Hand-assembled gradients against finite differences.
# ----------------------------------------------------------------------------------------------------------------
def _fd(f, x, h=1e-6):
    return np.stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))], axis=1)


def test_muscle_and_activation_partials_match_finite_differences():
    from drake_limb.muscles.activation import activation_derivative_smooth
    from drake_limb.muscles.contraction import rigid_tendon_force, rigid_tendon_state
    from drake_limb.optimization.partials import activation_dynamics_partials, rigid_tendon_force_partials

    m2 = Muscle(name="pennate", max_isometric_force=1000.0, optimal_fiber_length=0.1, tendon_slack_length=0.2,
                pennation_angle_at_optimal=0.3, path=MUSCLE.path)
    m3 = Muscle(name="millard_like", max_isometric_force=800.0, optimal_fiber_length=0.1, tendon_slack_length=0.2,
                pennation_angle_at_optimal=0.2, path=MUSCLE.path, passive_fiber_zero_length=1.0, fiber_damping=0.1)
    arrays = MuscleArrays.from_muscles([MUSCLE, m2, m3])  # m3: the simulation's passive zero length and damping
    l, v, a = np.array([0.36, 0.31, 0.33]), np.array([0.2, -0.3, 0.25]), np.array([0.3, 0.7, 0.4])
    p = rigid_tendon_force_partials(l, v, a, arrays)
    F = lambda l_, v_, a_: rigid_tendon_force(a_, rigid_tendon_state(l_, v_, arrays), arrays).tendon_force  # noqa
    np.testing.assert_allclose(p.force, F(l, v, a), rtol=1e-12)
    h = 1e-7
    for got, bump in ((p.d_length, (h, 0, 0)), (p.d_speed, (0, h, 0)), (p.d_activation, (0, 0, h))):
        fd = (F(l + bump[0], v + bump[1], a + bump[2]) - F(l - bump[0], v - bump[1], a - bump[2])) / (2 * h)
        np.testing.assert_allclose(got, fd, rtol=1e-5)
    u, act = np.array([0.8, 0.1, 0.5]), np.array([0.3, 0.4, 0.5])
    f, fu, fa = activation_dynamics_partials(u, act, 0.01, 0.04)
    np.testing.assert_allclose(f, activation_derivative_smooth(u, act, 0.01, 0.04), rtol=1e-12)
    np.testing.assert_allclose(fu, (activation_derivative_smooth(u + h, act) - activation_derivative_smooth(u - h, act))
                               / (2 * h), rtol=1e-5)
    np.testing.assert_allclose(fa, (activation_derivative_smooth(u, act + h) - activation_derivative_smooth(u, act - h))
                               / (2 * h), rtol=1e-5)


@pytest.fixture(scope="module")
def gait_problem(root):
    from drake_limb.optimization.tracking import build_gait_problem, load_optimization_scenario

    scenario, spec = load_optimization_scenario(root / "diagrams/optimize_gait_subject01.yaml",
                                                {"optimization.knots": 5, "optimization.window": [0.80, 0.84]})
    return build_gait_problem(scenario, spec)


def test_gait_knot_jacobian_matches_finite_differences(gait_problem):
    from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff

    p = gait_problem.problem
    rng = np.random.default_rng(0)
    i = 2
    dyn = p.dyn
    x = np.concatenate([p.q_full[i, dyn.qi], p.v_full[i, dyn.vi], p.vdot_full[i, dyn.vi],
                        rng.uniform(0.05, 0.6, p.n), rng.uniform(-5, 5, p.k)])
    _, J = p.knot_residual(i, x)
    fd = _fd(lambda y: p.knot_residual(i, y, jacobian=False)[0].value, x)
    scale = np.abs(fd).max()
    assert np.abs(J - fd).max() < 1e-4 * scale, np.abs(J - fd).max() / scale
    # ... and Drake receives exactly J (scaled) through the AutoDiffXd outputs of the constraint.
    binding = next(b for g, k, b, *_ in p._bindings if g == "dynamics" and k == i)
    out = binding.evaluator().Eval(InitializeAutoDiff(x))
    np.testing.assert_allclose(ExtractGradient(out), J / p.torque_scale, rtol=1e-12, atol=1e-12)
    # activation defects
    xa = np.concatenate([rng.uniform(0.05, 0.9, p.n) for _ in range(4)])
    _, Ja = p.activation_defect(1, xa)
    np.testing.assert_allclose(Ja, _fd(lambda y: p.activation_defect(1, y)[0], xa), atol=1e-6)


# ----------------------------------------------------------------------------------------------------------------
# End to end (drake-limb optimize): an infeasible gait problem is reported, written whole, and a failure while
# writing leaves nothing behind.
# ----------------------------------------------------------------------------------------------------------------
def _scenario_file(root, tmp_path, **optimization):
    import yaml

    src = root / "diagrams/optimize_gait_subject01.yaml"
    spec = yaml.safe_load(src.read_text())
    for key in ("model",):
        spec[key] = str((src.parent / spec[key]).resolve())
    for key in ("coordinates", "grf"):
        spec["trial"][key] = str((src.parent / spec["trial"][key]).resolve())
    spec["validation"]["muscle_forces"] = str((src.parent / spec["validation"]["muscle_forces"]).resolve())
    spec["output"]["plots"] = True
    spec["optimization"].update(optimization)
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_infeasible_gait_problem_reports_status_and_violation_and_writes_whole(root, tmp_path, capsys):
    import json

    from drake_limb.cli import main

    scenario = _scenario_file(root, tmp_path, window=[0.80, 0.83], knots=4, activation_bounds=[0.02, 0.03],
                              reserve_limit=None, max_iterations=30, prescribe_tracked=True)
    out = tmp_path / "out"
    assert main(["optimize", str(scenario), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "did not converge" in err
    summary = json.loads((out / "summary.json").read_text())
    o = summary["optimization"]
    assert o["success"] is False and o["status"]
    assert o["largest_violations"][0]["constraint"] == "dynamics"
    assert o["largest_violations"][0]["violation"] > 1.0  # N m the muscles at a ≤ 0.03 cannot supply
    for stem in ("activations", "muscle_forces", "coordinates", "excitations"):
        assert (out / f"{stem}.sto").is_file() and (out / f"{stem}.csv").is_file()
    for png in ("tracking.png", "activations.png", "muscle_forces.png", "comparison_strategy_a.png"):
        assert (out / png).is_file()
    assert set(summary["comparison_with_strategy_a"]["muscles"]) == set(summary["peak_muscle_force_N"])
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_failure_while_writing_leaves_no_partial_results(root, tmp_path, monkeypatch):
    import drake_limb.simulation.plots as plots
    from drake_limb.optimization.run import optimize

    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(plots, "plot_run", broken)
    scenario = _scenario_file(root, tmp_path, window=[0.80, 0.82], knots=3, max_iterations=5)
    with pytest.raises(RuntimeError, match="disk full"):
        optimize(scenario, tmp_path / "out", quiet=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scenario.yaml"]
