"""Foot kinematics of models read by ``io/osim.py`` against OpenSim 4.6 at non-zero subtalar and mtp angles.

Regression for the 3-10 mm calcaneus-marker "discrepancy" on Rajagopal2016.osim: that model ships subtalar_angle_r
and mtp_angle_r with ``<locked>true</locked>``, and OpenSim's ``Coordinate::setValue`` leaves a locked coordinate
unchanged (a warning hidden at log level "error"), so the OpenSim side had stayed at 0 while ours moved. Unlocked,
ours equals OpenSim's (PinJoint axes, body-fixed XYZ offset-frame orientations) at every subtalar and mtp angle:
< 1 nm with the knee at its coupled reference (see POSES for other knee angles).
"""

from pathlib import Path

import numpy as np
import pytest

osim = pytest.importorskip("opensim")

ROOT = Path(__file__).resolve().parents[2]
RAJAGOPAL = ROOT.parent / "shared/data/rajagopal2016_walk_emg/models/Rajagopal2016.osim"
GAIT2392 = ROOT / "models/gait2392_subject01/subject01_simbody.osim"
FOOT = ("talus", "calcn", "toes")
# (subtalar, mtp, ankle, knee flexion) [deg], tolerance [m]. At the knee's coupled reference (20 deg) the knee is exact
# and the foot is compared alone (measured < 1 nm); away from it the tabulated coupled-knee correction adds its own
# error (measured 2.4 um Rajagopal, 7-40 um gait2392 at 35-60 deg), the same at any subtalar/mtp angle.
POSES = [((0, 0, 0, 20), 1e-6), ((10, 0, 0, 20), 1e-6), ((-20, 0, 10, 20), 1e-6), ((0, 25, 0, 20), 1e-6),
         ((15, -30, -15, 20), 1e-6), ((-15, 0, 10, 35), 1e-4), ((0, -20, -15, 50), 1e-4), ((18, -25, 12, 60), 1e-4)]


def _setup(path, knee_sign):
    from drake_limb.io.osim import read_osim
    from drake_limb.kinematics.ik import make_osim_ik
    from drake_limb.kinematics.markers import RIGHT_LIMB, read_osim_markers

    if not Path(path).is_file():
        pytest.skip(f"{path} not available")
    osim.Logger.setLevelString("error")
    model = osim.Model(str(path))
    state = model.initSystem()
    desc = read_osim(path, body_map=RIGHT_LIMB, muscles=[])
    markers = read_osim_markers(path, RIGHT_LIMB)
    ik = make_osim_ik(desc, markers, coupled_reference=np.deg2rad(knee_sign * 20.0))
    return model, state, desc, markers, ik


@pytest.mark.parametrize("path, knee_sign", [(RAJAGOPAL, 1.0), (GAIT2392, -1.0)], ids=["rajagopal2016", "gait2392"])
def test_foot_bodies_and_markers_match_opensim(path, knee_sign):
    from drake_limb.kinematics.markers import RIGHT_LIMB
    from drake_limb.model.description import PathPoint
    from drake_limb.muscles.paths import BodyPoints

    model, state, desc, markers, ik = _setup(path, knee_sign)
    coords = model.getCoordinateSet()
    sub = coords.get("subtalar_angle_r")
    if sub.getLocked(state):          # the cause of the old discrepancy: setValue is a no-op while locked
        sub.setValue(state, np.deg2rad(10.0))
        assert sub.getValue(state) == 0.0
    for i in range(coords.getSize()):
        coords.get(i).setLocked(state, False)
    plant, ctx = ik.plant, ik.context
    ours_name = {v: k for k, v in RIGHT_LIMB.items()}
    # Each foot body's frame (origin and three axis points, through the coupled-knee correction of BodyPoints:
    # the Drake tibia alone is not the true pose where the walker knee's coupled rotations are non-zero).
    frame_pts = [np.zeros(3), *(0.1 * np.eye(3))]
    frames = BodyPoints(plant, [PathPoint(b, tuple(y)) for b in FOOT for y in frame_pts], ik.lp.coupled_offsets,
                        context=ctx)
    knee = next(c for c in ik.coordinates if c.startswith("knee"))
    on_leg = [k for k, m in enumerate(markers.markers) if m.body in ("tibia", *FOOT)]
    assert sum(markers.markers[k].body in ("calcn", "toes") for k in on_leg) >= 3
    for (subtalar, mtp, ankle, flex), tol in POSES:
        values = {"subtalar_angle_r": subtalar, "mtp_angle_r": mtp, "ankle_angle_r": ankle, "hip_flexion_r": 15,
                  "hip_adduction_r": -5, knee: knee_sign * flex, "pelvis_tilt": 5}
        for name, v in values.items():
            coords.get(name).setValue(state, np.deg2rad(v), False)
        model.realizePosition(state)
        q = np.zeros(plant.num_positions())
        for c in desc.independent_coordinates:
            q[ik.lp.q_index(c.name)] = coords.get(c.name).getValue(state)
        assert np.rad2deg(q[ik.lp.q_index("subtalar_angle_r")]) == pytest.approx(subtalar)
        p = ik.marker_positions(q)
        for k in on_leg:
            theirs = model.getMarkerSet().get(markers.markers[k].name).getLocationInGround(state).to_numpy()
            np.testing.assert_allclose(p[k], theirs, atol=tol, err_msg=f"{markers.markers[k].name} at {values}")
        o = frames.evaluate(q, with_jacobian=False)[0].reshape(len(FOOT), len(frame_pts), 3)
        for j, b in enumerate(FOOT):
            X = model.getBodySet().get(ours_name[b]).getTransformInGround(state)
            R = np.array([[X.R().get(r, c) for c in range(3)] for r in range(3)])
            theirs = X.p().to_numpy() + np.array(frame_pts) @ R.T
            np.testing.assert_allclose(o[j], theirs, atol=tol, err_msg=f"{b} frame at {values}")
