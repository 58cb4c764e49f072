"""Strategy B's length trim (controllers/emg_trim.py): the implicit form on a real 1-kg plant, the activation bound,
and the scenario fields ``controller.trim.{integration, bound}``."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia, UnitInertia

from drake_limb.controllers.emg_trim import LengthTrimController
from drake_limb.errors import InputError
from drake_limb.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
H, MASS = 1e-3, 1.0
PS_DATA = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese"
needs_ps = pytest.mark.skipif(not PS_DATA.exists(), reason="shared Grand Challenge data not beside the repo")
K, C = 1.2e7, 1.2e4  # the hinge gains 1e9 / 1e6 times a quadriceps' 0.012 m² PCSA: c h / m = 12, √(k/m) h = 3.5


def _slider():
    """One 1-kg body on a prismatic joint: the patella's role (a light body at a muscle's end)."""
    plant = MultibodyPlant(H)
    body = plant.AddRigidBody("patella", SpatialInertia(MASS, np.zeros(3), UnitInertia(1e-4, 1e-4, 1e-4)))
    plant.AddJoint(PrismaticJoint("slide", plant.world_frame(), body.body_frame(), [1.0, 0.0, 0.0]))
    plant.Finalize()
    return plant


def _trim(integration="explicit", bound="none", plant=None, n=1, nv=1):
    return LengthTrimController(n=n, nv=nv, pcsa=np.ones(n), stiffness=K, damping=C, integration=integration,
                                bound=bound, time_step=H, plant=plant)


def _fix(trim, ctx, q, v, force=1e5):
    # musculotendon l = 0.3 − q (r = −∂l/∂q = +1), reference l = 0.3, l̇ = 0: the trim restores q → 0
    trim.GetInputPort("musculotendon_length").FixValue(ctx, [0.3 - q])
    trim.GetInputPort("musculotendon_speed").FixValue(ctx, [-v])
    trim.GetInputPort("tendon_force").FixValue(ctx, [force])
    trim.GetInputPort("moment_arms").FixValue(ctx, [1.0])
    trim.GetInputPort("reference_length").FixValue(ctx, [0.3, 0.0])
    if trim.HasInputPort("plant_state"):
        trim.GetInputPort("plant_state").FixValue(ctx, [q, v])


def _run(trim, steps=200, q0=1e-3):
    """Drake's discrete step for the slider (v⁺ = v + h τ/m, q⁺ = q + h v⁺) with the trim's τ at the step start."""
    ctx, q, v, peak = trim.CreateDefaultContext(), q0, 0.0, 0.0
    for _ in range(steps):
        _fix(trim, ctx, q, v)
        tau = trim.GetOutputPort("generalized_force").Eval(ctx)[0]
        v += H * tau / MASS
        q += H * v
        peak = max(peak, abs(q))
    return q, peak


def test_implicit_trim_is_the_backward_euler_spring_damper_of_the_plant_mass():
    plant = _slider()
    trim = _trim("implicit", plant=plant)
    ctx = trim.CreateDefaultContext()
    q, v = 2e-3, 0.05
    _fix(trim, ctx, q, v)
    e, edot = -q, -v
    expected = (K * (e + H * edot) + C * edot) / (1.0 + H * (H * K + C) / MASS)  # A = r² / m
    np.testing.assert_allclose(trim.GetOutputPort("trim_force").Eval(ctx), [expected], rtol=1e-12)
    np.testing.assert_allclose(trim.GetOutputPort("generalized_force").Eval(ctx), [expected], rtol=1e-12)


def test_explicit_trim_diverges_on_the_light_body_and_the_implicit_one_settles():
    q_exp, _ = _run(_trim("explicit"), steps=60)
    assert abs(q_exp) > 1.0  # c h / m = 12: the explicit damper overshoots by ×11 per step
    q_imp, peak = _run(_trim("implicit", plant=_slider()))
    assert peak <= 1e-3 + 1e-12 and abs(q_imp) < 1e-6


def test_implicit_trim_holds_a_clamped_muscle_and_solves_for_the_rest():
    # antagonists on the slider: l1 = 0.3 − q, l2 = 0.3 + q; at q > 0 the trim unloads muscle 1 (clamped at 0 N,
    # it cannot push) and loads muscle 2, whose implicit force then sees muscle 1's change held, not its wish
    plant = _slider()
    trim = _trim("implicit", plant=plant, n=2)
    ctx = trim.CreateDefaultContext()
    q, f = 1e-3, 10.0
    trim.GetInputPort("musculotendon_length").FixValue(ctx, [0.3 - q, 0.3 + q])
    trim.GetInputPort("musculotendon_speed").FixValue(ctx, [0.0, 0.0])
    trim.GetInputPort("tendon_force").FixValue(ctx, [f, f])
    trim.GetInputPort("moment_arms").FixValue(ctx, [1.0, -1.0])
    trim.GetInputPort("reference_length").FixValue(ctx, [0.3, 0.3, 0.0, 0.0])
    trim.GetInputPort("plant_state").FixValue(ctx, [q, 0.0])
    d = H * (H * K + C) / MASS  # h D A_ij = ±d
    expected2 = (K * q - d * f) / (1.0 + d)  # (1 + d) ΔF2 = K q − (−d)(−f)
    np.testing.assert_allclose(trim.GetOutputPort("trim_force").Eval(ctx), [-f, expected2], rtol=1e-12)
    np.testing.assert_allclose(trim.GetOutputPort("total_force").Eval(ctx), [0.0, f + expected2], rtol=1e-12)


def test_activation_bound_keeps_the_force_between_passive_and_fully_active():
    trim = _trim(bound="activation", n=3, nv=1)
    ctx = trim.CreateDefaultContext()
    trim.GetInputPort("musculotendon_length").FixValue(ctx, [0.31, 0.29, 0.30001])
    trim.GetInputPort("musculotendon_speed").FixValue(ctx, [0.0, 0.0, 0.0])
    trim.GetInputPort("reference_length").FixValue(ctx, [0.3, 0.3, 0.3, 0.0, 0.0, 0.0])
    trim.GetInputPort("moment_arms").FixValue(ctx, [0.05, -0.02, 0.01])
    active, passive, a = np.array([1000.0, 800.0, 500.0]), np.array([50.0, 20.0, 0.0]), 0.3
    trim.GetInputPort("active_force_per_activation").FixValue(ctx, active)
    trim.GetInputPort("passive_force").FixValue(ctx, passive)
    trim.GetInputPort("tendon_force").FixValue(ctx, a * active + passive)
    total = trim.GetOutputPort("total_force").Eval(ctx)
    # +1.2e5 N asked: capped at a = 1; −1.2e5 N: floored at a = 0 (passive stays); +120 N fits: 150 + 120
    np.testing.assert_allclose(total, [1050.0, 20.0, 270.0])
    # a negative active force (fast shortening past the force–velocity curve) gives no push either
    trim.GetInputPort("active_force_per_activation").FixValue(ctx, [-30.0, 800.0, 500.0])
    trim.GetInputPort("tendon_force").FixValue(ctx, [50.0 - 9.0, 260.0, 150.0])
    assert trim.GetOutputPort("total_force").Eval(ctx)[0] == pytest.approx(50.0)
    trim.GetInputPort("active_force_per_activation").FixValue(ctx, active)
    trim.GetInputPort("tendon_force").FixValue(ctx, a * active + passive)
    # the unbounded law gives the 1.2e5 N the co-contraction came from
    free = _trim(n=3, nv=1)
    fctx = free.CreateDefaultContext()
    for port in ("musculotendon_length", "musculotendon_speed", "reference_length", "moment_arms", "tendon_force"):
        free.GetInputPort(port).FixValue(fctx, trim.GetInputPort(port).Eval(ctx))
    assert free.GetOutputPort("total_force").Eval(fctx)[0] > 1e5


def test_implicit_needs_a_plant_and_the_float_scalar():
    with pytest.raises(ValueError, match="mass matrix"):
        _trim("implicit")
    with pytest.raises(ValueError, match="AutoDiffXd"):
        _trim("implicit", plant=_slider()).ToAutoDiffXd()


@needs_ps  # (the B scenarios read PS's EMG file)
@pytest.mark.parametrize("field, value, match", [
    ("controller.trim.integration", "semi", "integration"),
    ("controller.trim.bound", "force", "bound"),
])
def test_scenario_rejects_bad_trim_fields(field, value, match):
    with pytest.raises(InputError, match=match):
        load_scenario(ROOT / "diagrams/gait_ps_ss1_b.yaml", {field: value})


@needs_ps
def test_scenario_trim_defaults_keep_the_explicit_unbounded_law():
    from drake_limb.scenario import DEFAULTS

    trim = DEFAULTS["controller"]["trim"]  # a scenario that names no new field gets the old law
    assert (trim["integration"], trim["bound"]) == ("explicit", "none")
    # the committed strategy-B scenarios choose the activation bound (issue #5), the variant the implicit trim
    for name, field, value in (("gait_ps_ss1_b.yaml", "bound", "activation"),
                               ("gait_ps_ss1_contact_b.yaml", "bound", "activation"),
                               ("gait_ps_ss1_contact_b_implicit.yaml", "integration", "implicit")):
        assert load_scenario(ROOT / "diagrams" / name).get(f"controller.trim.{field}") == value


@needs_ps
@pytest.mark.filterwarnings("ignore:.*triangle inequality")
def test_implicit_bounded_trim_tracks_the_early_cycle_on_the_hinge_knee():
    from drake_limb.simulation.simulate import simulate

    log = simulate(load_scenario(ROOT / "diagrams/gait_ps_ss1_b.yaml", {
        "trial.end": 0.3, "controller.trim.integration": "implicit", "controller.trim.bound": "activation"}))
    rmse = log.tracking_rmse_deg()
    assert all(v < 1.5 for v in rmse.values()), rmse
    assert np.all(log.tendon_force >= 0.0)
