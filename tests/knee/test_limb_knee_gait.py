"""The contact knee's gait hooks (drake_limb.knee.limb_knee_gait): the patella track φ(θ), the controller's
moment arms through it, the mass-scaled patella and the settled start of the free coordinates."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_limb.errors import InputError
from drake_limb.knee.limb_knee import joint_pose, load_contact_knee_limb, patella_body
from drake_limb.knee.limb_knee_gait import effective_moment_arms, settled_secondary
from drake_limb.model.description import Body
from drake_limb.model.limb_model import load_limb_model
from drake_limb.muscles.paths import MusclePaths
from drake_limb.plant.limb_plant import AddLimbPlant
from tests.knee.limb_checks import quadriceps_arms_along_track

ROOT = Path(__file__).resolve().parents[2]
GC5 = ROOT.parent / "shared" / "data" / "grand_challenge_PS_fifth_modenese"
QUADS = ("recfem_l", "vasmed_l", "vasint_l", "vaslat_l")


@pytest.fixture(scope="module")
def limb(knee_model):
    if not (GC5 / "GC5.osim").is_file():
        pytest.skip(f"GC5.osim not found in {GC5}")
    return load_contact_knee_limb(knee_model=knee_model)


@pytest.fixture(scope="module")
def plant_paths(limb):
    model, ck = limb
    lp = AddLimbPlant(DiagramBuilder(), ck.description, time_step=1e-3, prescribed=model.prescribed,
                      before_finalize=ck.before_finalize({}))
    return lp, MusclePaths(lp.plant, ck.description.muscles, lp.coupled_offsets)


def test_track_is_the_limbs_patella_in_pf_coordinates(limb):
    model, ck = limb
    track = ck.patella_track
    reg = ck.registration_pose
    np.testing.assert_allclose(track(0.0), [reg[c] for c in track.coordinates], atol=1e-9)
    gc5 = load_limb_model(ROOT / "models" / "gc5_ps_left" / "limb.yaml").description
    pf_gc5, pf_dm = gc5.joint("patellofemoral_l"), ck.description.joint("pf_l")
    for deg in (20.0, 45.0, 60.0, 90.0):
        th = np.radians(deg)
        X = joint_pose(pf_dm, dict(zip(track.coordinates, track(th))))
        Y = joint_pose(pf_gc5, {"knee_angle_l": th}, gc5.couplers)
        assert np.allclose(X.GetAsMatrix4(), Y.GetAsMatrix4(), atol=1e-6), deg
    # physiological direction: the patella flexes with the knee and moves distally along the groove
    assert track(np.radians(60))[0] > np.radians(40) and track(np.radians(60))[4] < track(0.0)[4] - 0.02


def test_effective_moment_arms_formula():
    class Track:
        def slope(self, theta):
            return np.array([0.5, 0.0, -0.01]) * (1 + theta)

    R = np.arange(12.0).reshape(3, 4)
    out = effective_moment_arms(R, 1.0, 0, [1, 2, 3], Track())
    np.testing.assert_allclose(out[:, 1:], R[:, 1:])
    np.testing.assert_allclose(out[:, 0], R[:, 0] + R[:, 1:] @ (2 * np.array([0.5, 0.0, -0.01])))


def test_quadriceps_effective_arm_is_minus_dL_dtheta_along_the_track(limb, plant_paths):
    """The quadriceps end on the patella: their plant moment arm about the knee is 0, the controller's is the
    virtual-work arm −dL/dθ with the patella on its track (central difference), an extensor arm of 3-6 cm."""
    model, ck = limb
    lp, paths = plant_paths
    degrees = (10.0, 30.0, 60.0)
    for deg, eff in zip(degrees, quadriceps_arms_along_track(ck, lp, paths, QUADS, "knee_angle_l", degrees)):
        assert np.all(eff < -0.03) and np.all(eff > -0.07), (deg, eff)


def test_patella_body_mass_scaling():
    b = Body("patella", 0.086, (0.0, 0.01, 0.0), (1e-5, 6e-5, 7e-5, 0.0, 0.0, 0.0))
    assert patella_body(b, None) is b
    s = patella_body(b, {"mass": 1.0, "radius_of_gyration": 0.03})
    assert s.mass == 1.0 and s.com == b.com and s.inertia == pytest.approx((9e-4, 9e-4, 9e-4, 0, 0, 0))
    for bad in ({"mass": -1.0, "radius_of_gyration": 0.03}, {"mass": 1.0}, {"mass": 1.0, "gyration": 0.03}):
        with pytest.raises(InputError):
            patella_body(b, bad)


def test_limb_yaml_patella_setup(limb):
    _, ck = limb
    assert ck.registration.quadriceps == "patella"
    assert ck.description.body("patella").mass == pytest.approx(1.0)
    ends = {m.name: m.path[-1].body for m in ck.description.muscles if m.name in QUADS}
    assert set(ends.values()) == {"patella"}


def test_settled_secondary_at_the_first_frame(limb):
    """At 15° (the ss1 trial's first frame) the registration pose (0°) stretches the patellar tendon; the settled
    start is at rest with the patella in the groove near its track and the tendon taut but not kN-loaded."""
    model, ck = limb
    frame = {"knee_angle_l": np.radians(15.0)}
    prescribed = {**model.prescribed, "hip_flexion_l": (2e4, 2e2), "ankle_angle_l": (2e3, 2e1)}
    s = settled_secondary(ck, prescribed, frame)
    track = dict(zip(ck.patella_track.coordinates, ck.patella_track(np.radians(15.0))))
    assert abs(s["pf_ty_l"] - track["pf_ty_l"]) < 0.006 and abs(s["pf_tx_l"] - track["pf_tx_l"]) < 0.006
    assert abs(s["knee_ty_l"] - ck.registration_pose["knee_ty_l"]) < 0.005


def test_on_patella_track_moves_only_the_patella_from_its_first_row(limb, plant_paths):
    from drake_limb.knee.limb_knee_gait import on_patella_track

    model, ck = limb
    lp, _ = plant_paths
    q0 = lp.plant.GetDefaultPositions().copy()
    q = np.tile(q0, (3, 1))
    v = np.zeros((3, lp.plant.num_velocities()))
    fq, fv = lp.q_index("knee_angle_l"), lp.v_index("knee_angle_l")
    q[:, fq] = np.radians([0.0, 30.0, 55.0])
    v[:, fv] = 2.0
    out_q, out_v = on_patella_track(ck, lp, q, v)
    track = ck.patella_track
    pf = [lp.q_index(c) for c in track.coordinates]
    pv = [lp.v_index(c) for c in track.coordinates]
    np.testing.assert_allclose(out_q[0], q[0], rtol=0, atol=1e-12)  # the first row is the plant's start
    np.testing.assert_allclose(out_q[2, pf], q0[pf] + track(np.radians(55.0)) - track(0.0))
    np.testing.assert_allclose(out_v[1, pv], 2.0 * track.slope(np.radians([30.0]))[0])
    rest = np.setdiff1d(np.arange(q.shape[1]), pf)
    np.testing.assert_array_equal(out_q[:, rest], q[:, rest])
    assert not np.allclose(out_q[2, pf], q[2, pf])  # the track at 55 deg is not the 0 deg pose
    assert on_patella_track(None, lp, q, v) == (q, v)


def test_tibial_axis_decomposition_of_known_forces(limb):
    """Gravity's share is the tibia-side subtree's weight along the tibial axis; a known force on the foot gives
    F · y_T; the patella's weight and a muscle ending on the patella give nothing (not on the tibia side)."""
    from pydrake.multibody.tree import JacobianWrtVariable

    from drake_limb.simulation.knee_loads import tibial_axis_decomposition

    model, ck = limb
    lp = AddLimbPlant(None, ck.description, time_step=0.0, prescribed=model.prescribed)
    plant = lp.plant
    ctx = plant.CreateDefaultContext()
    q = plant.GetDefaultPositions().copy()
    q[lp.q_index("knee_angle_l")] = np.radians(40.0)
    q[lp.q_index("hip_flexion_l")] = np.radians(25.0)
    plant.SetPositions(ctx, q)
    nv = plant.num_velocities()
    W = plant.world_frame()
    calcn = plant.GetBodyByName("calcn")
    F = np.array([30.0, 500.0, -20.0])
    J = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, calcn.body_frame(), [0.05, -0.02, 0.0],
                                                W, W)
    patella = plant.GetBodyByName("patella")
    Jp = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, patella.body_frame(), np.zeros(3), W, W)
    out = tibial_axis_decomposition(plant, q, np.zeros(nv), np.zeros(nv),
                                    {"foot": J.T @ F, "on_patella": Jp.T @ np.array([0.0, 800.0, 0.0])})
    y = plant.GetBodyByName("tibia").EvalPoseInWorld(ctx).rotation().matrix()[:, 1]
    assert out["foot"] == pytest.approx(F @ y, rel=1e-9)
    assert out["on_patella"] == pytest.approx(0.0, abs=1e-9)
    m = sum(plant.GetBodyByName(b).default_mass() for b in ("tibia", "talus", "calcn", "toes"))
    g = plant.gravity_field().gravity_vector()
    # (rel 1e-4: the knee chain's intermediate frames carry a tiny mass, ~1e-5 of the shank and foot)
    assert out["gravity"] == pytest.approx(m * g @ y, rel=1e-4)
    assert out["inertia"] == pytest.approx(0.0, abs=1e-6)  # at rest, v̇ = 0
