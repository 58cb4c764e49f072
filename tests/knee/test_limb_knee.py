"""The DM contact knee inside GC5's left limb (drake_limb.knee.limb_knee): description, registration, mirrored
meshes, and a hanging-limb flexion 0 → 60° with the 11 secondary DOFs free."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_limb.contact.meshes import read_obj, read_vtk_tets, require_closed, tet_volumes
from drake_limb.knee.limb_knee import SEATED_POSE_DM, load_contact_knee_limb, mirrored_mesh_path
from drake_limb.knee.limb_knee_rig import MakeHangingLimbKneeRig, first_frame, simulate
from drake_limb.knee.plant import AddKneePlant
from drake_limb.ligaments.system import LigamentSystem
from drake_limb.plant.limb_plant import AddLimbPlant
from tests.knee.limb_checks import assert_registration_pose

GC5 = Path(__file__).resolve().parents[3] / "shared" / "data" / "grand_challenge_PS_fifth_modenese"
MOT = GC5 / "IK" / "PS_ngait_og_ss1_kinematics.mot"
SECONDARY = ("knee_add_l", "knee_rot_l", "knee_tx_l", "knee_ty_l", "knee_tz_l", "pf_flex_l", "pf_rot_l",
             "pf_tilt_l", "pf_tx_l", "pf_ty_l", "pf_tz_l")
# DM's knee-only rig (MakeKneeRig, 0 → 60° at 300°/s after 0.3 s, held 0.2 s, 300 N tibial + 100 N quadriceps),
# final state, drake 1.51: the limb must reproduce DM's own secondary kinematics.
DM_AT_60 = {"knee_tx_l": 0.00734, "knee_ty_l": 0.012393, "knee_tz_l": -0.008729, "pf_flex_l": 0.620534}


@pytest.fixture(scope="module")
def limb(knee_model):
    if not (GC5 / "GC5.osim").is_file():
        pytest.skip(f"GC5.osim not found in {GC5}")
    return load_contact_knee_limb(knee_model=knee_model)


def _prescribed(model):
    return {**model.prescribed, "hip_flexion_l": (2e4, 2e2), "ankle_angle_l": (2e3, 2e1)}


def test_description(limb):
    model, ck = limb
    d = ck.description
    names = [c.name for c in d.coordinates]
    assert "knee_angle_l" in names and "knee_angle_l_beta" not in names and not d.couplers
    assert set(SECONDARY) <= set(names) and ck.secondary_coordinates == SECONDARY
    assert {j.name for j in d.joints} >= {"knee_l", "pf_l"} and "walker_knee_l" not in {j.name for j in d.joints}
    assert len(ck.ligaments) == 148 and {b for lig in ck.ligaments for b in lig.bodies} == {"femur", "tibia",
                                                                                             "patella"}
    assert ck.joint_damping["knee_angle_l"] == 0.0 and ck.joint_damping["knee_tx_l"] > 0
    # Left knee: medial is +z (OpenSim z points to the subject's right).
    from drake_limb.knee.plant import implant_pose
    centre = {}
    for g in ck.geometries:
        v = read_obj(g.mesh).vertices if g.mesh.suffix == ".obj" else read_vtk_tets(g.mesh)[0]
        X = implant_pose(g.translation, g.orientation)
        centre[g.name] = (X.rotation().matrix() @ v.mean(axis=0) + X.translation())
    assert centre["femoral_condyle_medial"][2] > centre["femoral_condyle_lateral"][2] + 0.02
    assert centre["tibial_insert_medial"][2] > centre["tibial_insert_lateral"][2] + 0.02


def test_mirrored_meshes_closed_and_oriented(knee_model, limb):
    _, ck = limb
    for g in knee_model.geometries:
        mirrored = mirrored_mesh_path(g.mesh, ck.registration.mesh_dir)
        if g.mesh.suffix == ".obj":
            a, b = read_obj(g.mesh), require_closed(read_obj(mirrored), source=mirrored)
            assert b.is_closed and b.volume == pytest.approx(a.volume, rel=1e-6)
        else:
            (va, ta), (vb, tb) = read_vtk_tets(g.mesh), read_vtk_tets(mirrored)
            vol = tet_volumes(vb, tb)
            assert np.all(vol > 0)
            assert vol.sum() == pytest.approx(tet_volumes(va, ta).sum(), rel=1e-6)
            np.testing.assert_allclose(vb[:, 2], -va[:, 2], atol=1e-12)


def test_registration(knee_model, limb):
    model, ck = limb
    ids = {}
    builder = DiagramBuilder()
    lp = AddLimbPlant(builder, ck.description, time_step=1e-3, prescribed=_prescribed(model),
                      before_finalize=ck.before_finalize(ids))
    plant = lp.plant
    diagram = builder.Build()
    ctx = plant.GetMyContextFromRoot(diagram.CreateDefaultContext())
    # The registration pose (defaults) puts the tibia and the patella where GC5's hinge knee at 0° puts them.
    assert_registration_pose(plant, ctx, ck)
    # Ligament lengths at the registration pose = DM's own at the same DM coordinates (mirror + rigid maps).
    lengths = LigamentSystem(plant, ck.ligaments).evaluate(plant.GetPositions(ctx), np.zeros(plant.num_velocities()))
    kp = AddKneePlant(DiagramBuilder(), knee_model)
    kc = kp.plant.CreateDefaultContext()
    for c, v in SEATED_POSE_DM.items():
        kp.plant.GetJointByName(c).set_angle(kc, v) if c in ("knee_flex_r", "knee_add_r", "knee_rot_r", "pf_flex_r",
                                                              "pf_rot_r", "pf_tilt_r") \
            else kp.plant.GetJointByName(c).set_translation(kc, v)
    own = LigamentSystem(kp.plant, knee_model.ligaments).evaluate(kp.plant.GetPositions(kc),
                                                                    np.zeros(kp.plant.num_velocities()))
    np.testing.assert_allclose(lengths["length"], own["length"], rtol=1e-9)
    # The seated pose: both tibiofemoral compartments touch (hydroelastic surfaces exist).
    from pydrake.geometry import HydroelasticContactRepresentation
    query = plant.get_geometry_query_input_port().Eval(ctx)
    surfaces = query.ComputeContactSurfaces(HydroelasticContactRepresentation.kPolygon)
    touching = {frozenset((query.inspector().GetName(s.id_M()).split("::")[-1],
                           query.inspector().GetName(s.id_N()).split("::")[-1])) for s in surfaces}
    assert frozenset(("femoral_condyle_medial", "tibial_insert_medial")) in touching
    assert frozenset(("femoral_condyle_lateral", "tibial_insert_lateral")) in touching


@pytest.fixture(scope="module")
def hanging_run(limb):
    if not MOT.is_file():
        pytest.skip(f"trial not found: {MOT}")
    model, ck = limb
    frame = first_frame(MOT, [c.name for c in ck.description.coordinates])
    rig = MakeHangingLimbKneeRig(ck, _prescribed(model), frame, time_step=1e-3, raise_m=0.3, end_deg=60.0,
                                 flexion_rate_deg_s=300.0, settle_s=0.2, hold_s=0.2, tibial_load_N=300.0,
                                 quadriceps_load_N=100.0)
    sim, _ = simulate(rig)
    return rig, sim


def test_hanging_flexion_with_tibial_load(hanging_run):
    rig, sim = hanging_run
    ctx = sim.get_context()
    log = rig.loggers["state"].FindLog(ctx)
    t, x = log.sample_times(), log.data().T
    assert np.all(np.isfinite(x))
    q = x[:, :rig.plant.num_positions()]
    flex = q[:, rig.q_index("knee_angle_l")]
    assert abs(np.rad2deg(flex[-1]) - 60.0) < 1.0
    tf = np.linalg.norm(rig.loggers["medial_force"].FindLog(ctx).data(), axis=0) + \
        np.linalg.norm(rig.loggers["lateral_force"].FindLog(ctx).data(), axis=0)
    assert np.all(tf[t > 0.05] > 50.0)                       # the implant carries the compressive load
    reg = rig.knee.registration_pose
    for c in ("knee_ty_l", "knee_tz_l", "pf_tz_l"):
        assert np.max(np.abs(q[:, rig.q_index(c)] - reg[c])) < 0.010, c
    # The anterior tibial translation over 0–60° is DM's implant's own (11.4 mm in DM's knee-only rig): ≤ 15 mm.
    assert np.max(np.abs(q[:, rig.q_index("knee_tx_l")] - reg["knee_tx_l"])) < 0.015
    for c, v in DM_AT_60.items():
        assert abs(q[-1, rig.q_index(c)] - v) < (0.002 if c != "pf_flex_l" else 0.03), c
    # The held coordinates stay put (PD actuators).
    x0 = rig.initial_q
    for c in ("pelvis_ty", "hip_flexion_l", "ankle_angle_l"):
        assert abs(q[-1, rig.q_index(c)] - x0[rig.q_index(c)]) < 1e-2, c   # PD-held (hip: 0.45° under load)
    lig = rig.loggers["ligament_force"].FindLog(ctx).data()
    assert np.all(np.isfinite(lig)) and lig.min() >= 0.0

