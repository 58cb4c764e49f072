"""The two contact-knee sets registered into gait2392's right leg (OpenSim subject01, the default trial):
models/gait2392_subject01_contact (DM implant) and models/gait2392_subject01_contact_native (Lenhart 2015).

gait2392 has no patella: the knee set's patella is added and the four quadriceps insert on it; the controller's
patella track is the knee set's own quasi-static sweep (models/*/patella_track.csv)."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_limb.io.osim import read_osim
from drake_limb.io.yaml_file import read_yaml_mapping
from drake_limb.knee.limb_knee import joint_pose, load_contact_knee_limb
from drake_limb.knee.model import load_knee_model
from drake_limb.model.limb_model import load_limb_model
from drake_limb.muscles.paths import MusclePaths
from drake_limb.plant.limb_plant import AddLimbPlant
from tests.knee.limb_checks import quadriceps_arms_along_track

ROOT = Path(__file__).resolve().parents[2]
HINGE = ROOT / "models" / "gait2392_subject01" / "limb.yaml"
LIMBS = {"dm": ROOT / "models" / "gait2392_subject01_contact" / "limb.yaml",
         "native": ROOT / "models" / "gait2392_subject01_contact_native" / "limb.yaml"}
SCENARIOS = {"dm": ROOT / "diagrams" / "gait_subject01_contact.yaml",
             "native": ROOT / "diagrams" / "gait_subject01_contact_native.yaml"}
LENHART = ROOT.parent / "shared" / "data" / "opensim_jam_lenhart2015_knee" / "lenhart2015.osim"
QUADS = ("rect_fem_r", "vas_med_r", "vas_int_r", "vas_lat_r")


@pytest.fixture(scope="module", params=["dm", "native"])
def limb(request, dm_osim):
    if request.param == "native" and not LENHART.is_file():
        pytest.skip(f"lenhart2015.osim not found at {LENHART}")
    track = LIMBS[request.param].parent / "patella_track.csv"
    assert track.is_file(), f"{track} is part of the model (limb_knee_gait.cached_patella_sweep writes it)"
    model, ck = load_contact_knee_limb(LIMBS[request.param])
    return request.param, model, ck


def ck_source(ck):
    """The knee set's knee.yaml named by the limb file the fixture loaded."""
    name = "native" if ck.description.extra["contact_knee"] != "knee_dm_implant" else "dm"
    path = LIMBS[name]
    return path.parent / read_yaml_mapping(path, "model file")["knee"]["implant"]


@pytest.fixture(scope="module")
def hinge():
    return load_limb_model(HINGE)


def _plant(description, prescribed):
    lp = AddLimbPlant(DiagramBuilder(), description, time_step=1e-3, prescribed=prescribed)
    return lp, MusclePaths(lp.plant, description.muscles, lp.coupled_offsets)


def test_the_patella_body_and_the_12_dof_knee(limb):
    name, model, ck = limb
    d = ck.description
    assert [b.name for b in d.bodies] == ["pelvis", "femur", "tibia", "patella", "talus", "calcn", "toes"]
    patella = d.body("patella")
    assert patella.mass == pytest.approx(1.0) and patella.inertia == pytest.approx((9e-4, 9e-4, 9e-4, 0, 0, 0))
    pf = d.joint("pf_r")
    assert (pf.parent, pf.child) == ("femur", "patella") and d.joint("knee_r").child == "tibia"
    coords = [c.name for c in d.coordinates if c.joint in ("knee_r", "pf_r")]
    assert len(coords) == 12 and "knee_angle_r" in coords
    assert set(ck.secondary_coordinates) == set(coords) - {"knee_angle_r"}
    # gait2392's sign kept: + knee_angle_r = extension, so flexion is a negative range
    lo, hi = d.coordinate("knee_angle_r").range
    assert lo < np.radians(-120) and 0 < hi < np.radians(20)
    assert not d.couplers and ck.extra["flexion_sign"] == -1 and ck.extra["side"] == "right"
    assert len(ck.ligaments) == {"dm": 148, "native": 75}[name]


def test_quadriceps_insert_on_the_patella_with_the_fibre_length_kept(limb, hinge):
    """Each quadriceps ends at the knee set's quadriceps point on the patella (no tibial point left); its tendon
    slack length is shortened so that L_MT − l_TS at the registration pose (the contact plant's defaults) equals
    the hinge limb's at knee angle 0 (MusclePaths on both plants: OpenSim's lengths for the hinge)."""
    _, model, ck = limb
    contact = {m.name: m for m in ck.description.muscles}
    original = {m.name: m for m in hinge.description.muscles}
    own = ck.registration.quadriceps_muscles  # limb muscle -> the knee set's own muscle
    assert set(own) == set(QUADS)
    osim = read_osim(load_knee_model(ck_source(ck)).extra["osim"], muscles=list(own.values()))
    own_paths = {m.name: m.path for m in osim.muscles}
    for q in QUADS:
        insertion = [p for p in own_paths[own[q]] if p.body == "patella_r"][-1].location
        assert contact[q].path[-1].body == "patella"
        # right knee on the right leg, patella frame = the knee set's: the knee set's own insertion, unchanged
        assert contact[q].path[-1].location == pytest.approx(insertion, abs=1e-12)
        assert "tibia" not in {p.body for p in contact[q].path}
        assert contact[q].tendon_slack_length < original[q].tendon_slack_length
    assert all(contact[m] == original[m] for m in original if m not in QUADS)
    lp_c, paths_c = _plant(ck.description, model.prescribed)
    lp_h, paths_h = _plant(hinge.description, hinge.prescribed)
    q_h = lp_h.plant.GetDefaultPositions().copy()
    q_h[lp_h.q_index("knee_angle_r")] = 0.0
    L_c = paths_c.evaluate(lp_c.plant.GetDefaultPositions()).length
    L_h = paths_h.evaluate(q_h).length
    names = [m.name for m in ck.description.muscles]
    for q in QUADS:
        i = names.index(q)
        assert L_c[i] - contact[q].tendon_slack_length == pytest.approx(
            L_h[i] - original[q].tendon_slack_length, abs=1e-6), q  # 1 µm: spline evaluations differ


def test_registration_pose_and_flexion_sign_against_gait2392(limb, hinge):
    """The plant's tibia at the registration pose is gait2392's tibia at 0° (its knee_r with the translation
    splines); flexed to −30° the tibia turns as gait2392's does (same sign) within the knee set's own
    secondary kinematics (< 3°)."""
    _, model, ck = limb
    lp, _ = _plant(ck.description, model.prescribed)
    plant = lp.plant
    ctx = plant.CreateDefaultContext()
    femur, tibia = plant.GetBodyByName("femur"), plant.GetBodyByName("tibia")
    knee = hinge.description.joint("knee_r")

    def X_FT():
        return femur.EvalPoseInWorld(ctx).inverse().multiply(tibia.EvalPoseInWorld(ctx))
    np.testing.assert_allclose(X_FT().GetAsMatrix4(), joint_pose(knee, {"knee_angle_r": 0.0}).GetAsMatrix4(),
                               atol=1e-12)
    q = plant.GetDefaultPositions().copy()
    q[lp.q_index("knee_angle_r")] = np.radians(-30.0)
    plant.SetPositions(ctx, q)
    R = X_FT().rotation().matrix().T @ joint_pose(knee, {"knee_angle_r": np.radians(-30.0)}).rotation().matrix()
    assert np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))) < 3.0


def test_patella_track_is_the_knee_sets_sweep(limb):
    """The track starts at the seated registration pose, the patella flexes and moves distally with knee flexion,
    and the controller's quadriceps moment arm through it is −dL/dθ (central differences), an extensor arm
    (gait2392: + = extension) of 2–7 cm."""
    name, model, ck = limb
    track = ck.patella_track
    reg = np.array([ck.registration_pose[c] for c in track.coordinates])
    np.testing.assert_allclose(track(0.0)[3:], reg[3:], atol=0.002)          # translations [m]
    np.testing.assert_allclose(track(0.0)[:3], reg[:3], atol=0.05)           # rotations [rad]
    flexed = track(np.radians(-60.0))
    assert flexed[0] > track(0.0)[0] + 0.3 and flexed[4] < track(0.0)[4] - 0.02
    lp, paths = _plant(ck.description, model.prescribed)
    degrees = (-10.0, -30.0, -60.0)
    for deg, eff in zip(degrees, quadriceps_arms_along_track(ck, lp, paths, QUADS, "knee_angle_r", degrees)):
        assert np.all(eff > 0.02) and np.all(eff < 0.07), (name, deg, eff)


def test_a_short_gait_run_is_stable(limb):
    """20 ms of the default trial from the settled start: finite, both compartments loaded, the patella stays
    within 10 mm of its start, the knee within 1.5° of the trial."""
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate

    name, _, _ = limb
    scenario = load_scenario(SCENARIOS[name])
    log = simulate(scenario, end=scenario.get("trial.start") + 0.02)
    assert np.all(np.isfinite(log.q)) and log.time[-1] >= scenario.get("trial.start") + 0.015  # 5 ms log grid
    for c in ("medial_force", "lateral_force"):
        assert np.all(np.linalg.norm(log.knee[c], axis=1)[1:] > 50.0), c
    for c in ("pf_tx_r", "pf_ty_r", "pf_tz_r"):
        assert np.ptp(log.column(c)) < 0.01, c
    k = log.coordinates.index("knee_angle_r")
    assert np.max(np.abs(log.q[:, k] - log.q_reference[:, k])) < np.radians(1.5)
