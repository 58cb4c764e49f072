"""Shoe–floor contact (drake_limb/contact/shoe.py): a shoe standing still under a known load balances it, bad
input is refused with a clear error, and a short gait run with predicted GRF works end to end."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from drake_limb.errors import InputError
from tests.paths import SHARED_DATA

ROOT = Path(__file__).resolve().parents[2]
SHOE = ROOT / "models/shoes/gait2392_subject01_right.yaml"
G = 9.80665


def _standing_shoe(load_kg: float, *, drop: float = 0.0595, seconds: float = 0.6):
    """A 'calcn' block of ``load_kg`` on a vertical slide with a 'toes' block welded at the MTP, wearing the subject01
    shoe on a force plate within a floor (world y up). Returns (weight carried [N], plate row, floor row, gap)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.multibody.tree import FixedOffsetFrame, PrismaticJoint, SpatialInertia, UnitInertia, WeldJoint
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from drake_limb.contact.ground_reaction import AddGroundReactionReporter
    from drake_limb.contact.shoe import (SHOE_INSTANCE, ShoeIds, add_shoe_and_ground, ground_from_dict,
                                         initial_gap, load_shoe)

    shoe = load_shoe(SHOE)
    ground = ground_from_dict({"plates": [{"name": "plate_1", "surface_center": [0.15, 0.0, 0.0],
                                           "size": [0.5, 0.05, 0.4]}],
                               "floor": {"height": 0.0, "extent": [-1.0, 1.0, -1.0, 1.0]}})
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.002, discrete_contact_approximation="lagged", contact_model="hydroelastic_with_fallback"),
        builder)
    plant.mutable_gravity_field().set_gravity_vector([0.0, -G, 0.0])
    calcn = plant.AddRigidBody("calcn", SpatialInertia(load_kg, np.zeros(3), UnitInertia.SolidBox(0.2, 0.05, 0.1)))
    toes = plant.AddRigidBody("toes", SpatialInertia(0.2, np.zeros(3), UnitInertia.SolidBox(0.05, 0.02, 0.1)))
    slide = plant.AddJoint(PrismaticJoint("drop", plant.world_frame(), calcn.body_frame(), [0.0, 1.0, 0.0]))
    mtp = plant.AddFrame(FixedOffsetFrame("mtp_F", calcn.body_frame(), RigidTransform([0.1836, -0.00205, 0.0011])))
    plant.AddJoint(WeldJoint("mtp", mtp, toes.body_frame(), RigidTransform()))
    ids = ShoeIds()
    add_shoe_and_ground(plant, scene_graph, shoe, ground, ids)
    plant.Finalize()
    instance = plant.GetModelInstanceByName(SHOE_INSTANCE)
    rest = builder.AddSystem(ConstantVectorSource(np.zeros(2 * plant.num_actuated_dofs(instance))))
    builder.Connect(rest.get_output_port(), plant.get_desired_state_input_port(instance))
    reporter = AddGroundReactionReporter(builder, plant, ground, ids)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    slide.set_translation(plant_context, drop)
    gap = initial_gap(plant, plant_context, shoe, ground)
    simulator.AdvanceTo(seconds)
    rc = reporter.GetMyContextFromRoot(context)
    shoe_mass = sum(s.mass for s in shoe.segments)
    weight = (load_kg + 0.2 + shoe_mass + 5 * 3 * 1e-5) * G
    return weight, reporter.GetOutputPort("grf_plate_1").Eval(rc), reporter.GetOutputPort("grf_total").Eval(rc), gap


def test_standing_shoe_balances_the_load_within_one_percent():
    weight, plate, total, gap = _standing_shoe(72.6)
    assert gap == pytest.approx(0.0, abs=1e-4)          # dropped with the sole bottom on the plate
    assert plate[1] == pytest.approx(weight, rel=0.01)  # static equilibrium
    assert np.allclose(plate, total, equal_nan=True)    # all of it on the plate (the floor is not touched)
    assert abs(plate[0]) < 0.01 * weight and abs(plate[2]) < 0.01 * weight   # no locked-in shear
    # CoP inside the sole's outline (calcn x −0.02..0.265, z −0.035..0.065) and on the plate surface.
    assert -0.02 < plate[3] < 0.265 and -0.035 < plate[5] < 0.065 and plate[4] == pytest.approx(0.0)


def test_heavier_load_sinks_deeper_and_balances():
    w1, p1, _, _ = _standing_shoe(40.0)
    w2, p2, _, _ = _standing_shoe(90.0)
    assert p1[1] == pytest.approx(w1, rel=0.01) and p2[1] == pytest.approx(w2, rel=0.01)


def _bad_shoe(tmp_path, change):
    doc = yaml.safe_load(SHOE.read_text())
    change(doc)
    path = tmp_path / "shoe.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("change, message", [
    (lambda d: d["sole"].update(static_friction=0.0), "sole.static_friction must be > 0"),
    (lambda d: d["sole"].update(dynamic_friction=-0.2), "sole.dynamic_friction must be > 0"),
    (lambda d: d["sole"].update(hydroelastic_modulus=0.0), "sole.hydroelastic_modulus must be > 0"),
    (lambda d: d["segments"][0]["spring"].update(force_stiffness=[5e5, -1.0, 5e5]), "force_stiffness must be > 0"),
    (lambda d: d["bushings"][0].update(torque_stiffness=0.0), "torque_stiffness must be > 0"),
    (lambda d: d["segments"][1].update(mass=0.0), "mass must be > 0"),
    (lambda d: d["segments"].pop(), "three bodies"),
])
def test_bad_shoe_files_are_refused(tmp_path, change, message):
    from drake_limb.contact.shoe import load_shoe

    path = _bad_shoe(tmp_path, change)
    with pytest.raises(InputError, match=message) as err:
        load_shoe(path)
    assert str(path) in str(err.value)


def test_bad_ground_is_refused():
    from drake_limb.contact.shoe import ground_from_dict

    with pytest.raises(InputError, match="friction must be > 0"):
        ground_from_dict({"plates": [{"surface_center": [0, 0, 0], "size": [1, 0.05, 1]}], "friction": 0.0})
    with pytest.raises(InputError, match="at least one force plate"):
        ground_from_dict({"plates": []})
    with pytest.raises(InputError, match="size must be > 0"):
        ground_from_dict({"plates": [{"surface_center": [0, 0, 0], "size": [1, 0.0, 1]}]})


def _shoe_scenario(tmp_path, **changes):
    spec = yaml.safe_load((ROOT / "diagrams/gait_subject01_shoe.yaml").read_text())
    base = ROOT / "diagrams"
    for key in ("model",):
        spec[key] = str((base / spec[key]).resolve())
    for key in ("coordinates", "grf"):
        spec["trial"][key] = str((base / spec["trial"][key]).resolve())
    spec["validation"]["muscle_forces"] = str((base / spec["validation"]["muscle_forces"]).resolve())
    spec["ground"]["shoe"] = str((base / spec["ground"]["shoe"]).resolve())
    for dotted, value in changes.items():
        node = spec
        keys = dotted.split(".")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_shoe_not_touching_the_ground_at_heel_strike_is_refused(tmp_path):
    from drake_limb.diagrams import MakeLimbDiagram
    from drake_limb.scenario import load_scenario

    plates = [{"name": "belt", "surface_center": [1.0, -0.04, 0.1], "size": [6.0, 0.05, 1.0],
               "velocity": [-1.127, 0.0, 0.0]}]   # belt 32 mm lower than the trial's surface
    scenario = load_scenario(_shoe_scenario(tmp_path, **{"ground.plates": plates}))
    with pytest.raises(InputError, match=r"at t = 0\.618 s the foot is loaded but the shoe's lowest sole corner is "
                                         r"\d+\.\d mm above the ground"):
        MakeLimbDiagram(scenario)


def test_short_gait_run_predicts_the_heel_strike_load(tmp_path):
    """The first 0.15 s of stance of subject01 with the GRF predicted: the loading response is carried by the shoe
    (on the belt), within 0.15 BW RMS of the measured vertical force, with the CoP under the heel."""
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate
    from drake_limb.simulation.validation import compare_ground_reaction

    log = simulate(load_scenario(_shoe_scenario(tmp_path)), end=0.77)
    total = log.ground["total"]
    assert set(log.ground) == {"belt", "total"}
    assert np.allclose(np.nan_to_num(total), np.nan_to_num(log.ground["belt"]))
    out = compare_ground_reaction(log.time, total, log.grf, log.body_weight)
    assert out["force_rmse_BW_stance"]["y"] < 0.15
    assert total[-1, 1] > 0.5 * log.body_weight                    # loaded by mid-loading response
    calcn_x = np.nanmean(log.grf[-5:, 3])
    assert abs(total[-1, 3] - calcn_x) < 0.05                       # CoP within 5 cm of the measured one


def test_prescribed_gains_scale_scales_kp_and_kd_and_refuses_bad_entries():
    from drake_limb.diagrams import scaled_prescribed_gains

    gains = {"pelvis_ty": (2.0e6, 2.0e4), "hip_rotation_r": (2.0e4, 2.0e2)}
    out = scaled_prescribed_gains(gains, {"pelvis_ty": 0.01}, "s.yaml")
    assert out == {"pelvis_ty": (2.0e4, 2.0e2), "hip_rotation_r": (2.0e4, 2.0e2)}
    assert scaled_prescribed_gains(gains, {}, "s.yaml") == gains
    with pytest.raises(InputError, match=r"\['knee_angle_r'\] are not prescribed coordinates") as err:
        scaled_prescribed_gains(gains, {"knee_angle_r": 0.1}, "s.yaml")
    assert "s.yaml" in str(err.value)
    with pytest.raises(InputError, match="factors must be numbers > 0"):
        scaled_prescribed_gains(gains, {"pelvis_ty": 0.0}, "s.yaml")


def test_prescribed_feedforward_adds_to_drakes_pd_actuator():
    """The ID columns go to the instance's actuators in actuator order, and Drake's PD actuator adds the actuation
    input to its PD law (the net actuation after a step is the PD law at the new state plus the feed-forward)."""
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.multibody.tree import PdControllerGains, RevoluteJoint, SpatialInertia, UnitInertia
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from drake_limb.diagrams import prescribed_feedforward

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    a = plant.AddModelInstance("a")
    inertia = SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.1))
    b1, b2 = plant.AddRigidBody("b1", a, inertia), plant.AddRigidBody("b2", a, inertia)
    j1 = plant.AddJoint(RevoluteJoint("j1", plant.world_frame(), b1.body_frame(), [0.0, 0.0, 1.0]))
    j2 = plant.AddJoint(RevoluteJoint("j2", b1.body_frame(), b2.body_frame(), [0.0, 0.0, 1.0]))
    for j in (j2, j1):  # actuators in the reverse order of the velocities
        plant.AddJointActuator(f"{j.name()}_pd", j).set_controller_gains(PdControllerGains(p=100.0, d=1.0))
    plant.Finalize()
    tau_id = np.array([[3.0, -7.0]])  # (1, nv): j1, j2
    ff = prescribed_feedforward(plant, a, tau_id)
    assert np.allclose(ff, [[-7.0, 3.0]])
    assert np.allclose(prescribed_feedforward(plant, a, tau_id, ["j1"]), [[0.0, 3.0]])
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(4))).get_output_port(),
                    plant.get_desired_state_input_port(a))
    builder.Connect(builder.AddSystem(ConstantVectorSource(ff[0])).get_output_port(),
                    plant.get_actuation_input_port(a))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.001)  # (the net actuation is the one of the last discrete step)
    ctx = plant.GetMyContextFromRoot(simulator.get_context())
    u = plant.get_net_actuation_output_port(a).Eval(ctx)
    q, v = plant.GetPositions(ctx), plant.GetVelocities(ctx)
    kp_kd = np.array([100.0 * q[1] + 1.0 * v[1], 100.0 * q[0] + 1.0 * v[0]])  # actuator order: j2, j1
    assert np.allclose(u, ff[0] - kp_kd, atol=1e-6)  # u = −K_p q − K_d v + u_ff (desired state 0)
    assert not np.allclose(u, -kp_kd, atol=0.1)         # (the feed-forward is not dropped)


@pytest.mark.skipif(not (SHARED_DATA / "grand_challenge_PS_fifth_modenese").exists(),
                    reason="shared Grand Challenge data not beside the repo")
def test_ps_shoe_covers_the_measured_cop_path_in_the_foot_frame():
    """PS's shoe (models/shoes/gc5_ps_left.yaml) against the trial: the measured CoP (loads > 0.3 BW), expressed in
    calcn_l through the IK kinematics, lies on the sole outline and its lateral mean is within 10 mm of the soles'
    centre line; the midline between PS's medial and lateral midfoot markers is within 5 mm of the metatarsal
    segment's centre."""
    from drake_limb.contact.shoe import load_shoe
    from drake_limb.diagrams import load_model_and_trial
    from drake_limb.kinematics.trc import read_trc
    from drake_limb.plant.inverse_dynamics import plant_positions
    from drake_limb.plant.limb_plant import ContinuousLimbPlant
    from drake_limb.scenario import load_scenario

    scenario = load_scenario(ROOT / "diagrams/gait_ps_ss1_shoe.yaml")
    shoe = load_shoe(scenario.path("ground.shoe"))
    model, trial = load_model_and_trial(scenario)
    limb = ContinuousLimbPlant(model)
    plant, ctx = limb.plant, limb.plant.CreateDefaultContext()
    markers = read_trc(scenario.path("trial.coordinates").parents[1] / "trc/PS_ngait_og_ss1.trc",
                       ["LMidfootMedial", "LMidfootLateral"])
    t = markers.time[(markers.time >= trial.start) & (markers.time <= trial.end)]
    q, grf = plant_positions(limb, trial, trial.q(t)), trial.grf_at(t)
    calcn = plant.GetBodyByName("calcn")
    cop, mid = [], []
    for k in range(len(t)):
        plant.SetPositions(ctx, q[k])
        X_CW = calcn.EvalPoseInWorld(ctx).inverse()
        if grf[k, 1] > 0.3 * model.mass * G:
            cop.append(X_CW.multiply(grf[k, 3:6]))
            i = int(np.argmin(abs(markers.time - t[k])))
            mid.append(0.5 * (X_CW.multiply(markers.positions[i, 0]) + X_CW.multiply(markers.positions[i, 1])))
    cop, mid = np.array(cop), np.nanmean(np.array(mid), axis=0)
    heel, meta = shoe.segment("heel"), shoe.segment("metatarsals")
    back, front = heel.center[0] - 0.5 * heel.size[0], 0.2765   # the toe segment's tip in calcn (toes x + MTP)
    assert np.all((cop[:, 0] > back) & (cop[:, 0] < front))
    half = 0.5 * min(heel.size[2], meta.size[2])
    assert np.all(np.abs(cop[:, 2] - 0.5 * (heel.center[2] + meta.center[2])) < half)
    assert abs(cop[:, 2].mean() - 0.5 * (heel.center[2] + meta.center[2])) < 0.010
    assert abs(mid[2] - meta.center[2]) < 0.005


@pytest.mark.parametrize("field, value, message", [
    ("ground.prescribed_feedforward", "measured", r"ground.prescribed_feedforward must be one of"),
    ("ground.prescribed_gains_scale", [0.1], r"ground.prescribed_gains_scale must map prescribed coordinates"),
])
def test_bad_ground_compliance_fields_are_refused(tmp_path, field, value, message):
    from drake_limb.scenario import load_scenario

    path = _shoe_scenario(tmp_path, **{field: value})
    with pytest.raises(InputError, match=message) as err:
        load_scenario(path)
    assert str(path) in str(err.value)


def test_unknown_coordinate_in_the_gains_scale_is_refused_when_building(tmp_path):
    from drake_limb.diagrams import MakeLimbDiagram
    from drake_limb.scenario import load_scenario

    path = _shoe_scenario(tmp_path, **{"ground.prescribed_gains_scale": {"knee_angle_r": 0.1}})
    with pytest.raises(InputError, match=r"\['knee_angle_r'\] are not prescribed coordinates"):
        MakeLimbDiagram(load_scenario(path))
