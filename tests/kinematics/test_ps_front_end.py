"""Grand Challenge PS front end: the PS marker set (GC5.osim's <MarkerSet>, the authors' IK weights) on the left-leg
GC5 model, marker IK of trial ss1 against the authors' IK and against OpenSim 4.6 with the same markers."""

from pathlib import Path

import numpy as np
import pytest

from drake_limb.kinematics.markers import MARKER_DIR, PS_IK_WEIGHTS, load_marker_set
from drake_limb.kinematics.trc import read_trc

ROOT = Path(__file__).resolve().parents[2]
PS_DIR = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese"
TRIAL = PS_DIR / "trc/PS_ngait_og_ss1.trc"
LIMB = ROOT / "models/gc5_ps_left/limb.yaml"
PS_SET = MARKER_DIR / "gc5_ps_left.yaml"
LOCK = ["subtalar_angle_l=0", "mtp_angle_l=0"]        # constant 0 in the authors' IK .mot
pytestmark = pytest.mark.skipif(not TRIAL.is_file(), reason="shared Grand Challenge PS data not beside the repo")

# RMSE vs the authors' IK/PS_ngait_og_ss1_kinematics.mot measured on the 132 frames (deg; translations mm) and the
# bound asserted. The authors' IK was whole-body (torso and right-leg markers also place the pelvis); with the
# pelvis + left-leg markers only, OpenSim 4.6 itself is as far from their file (see test_matches_opensim_same_setup).
MEASURED = {"pelvis_tilt": 1.97, "pelvis_list": 0.76, "pelvis_rotation": 1.38, "pelvis_tx": 4.7, "pelvis_ty": 2.1,
            "pelvis_tz": 2.0, "hip_flexion_l": 2.76, "hip_adduction_l": 1.10, "hip_rotation_l": 0.92,
            "knee_angle_l": 1.15, "ankle_angle_l": 0.42}
BOUND = {c: 1.25 * v + (0.5 if c.endswith(("tx", "ty", "tz")) else 0.1) for c, v in MEASURED.items()}


def _rmse(ours, ref, c):
    scale = 1000.0 if c.endswith(("tx", "ty", "tz")) else 1.0
    d = ours.column(c) - np.interp(ours.time, ref.time, ref.column(c))
    return scale * float(np.sqrt(np.mean(d ** 2)))


def test_ps_marker_set_is_the_generated_one(tmp_path):
    from drake_limb.kinematics.markers import generate_ps_marker_set

    fresh = generate_ps_marker_set(tmp_path / "ps.yaml")
    shipped = load_marker_set(PS_SET)
    assert shipped.names == fresh.names and len(shipped.names) == 23
    for a, b in zip(shipped.markers, fresh.markers):
        assert (a.body, a.weight) == (b.body, b.weight)
        np.testing.assert_allclose(a.location, b.location, atol=1e-8)
    assert {m.body for m in shipped.markers} == {"pelvis", "femur", "tibia", "calcn", "toes"}
    weighted = {m.name: m.weight for m in shipped.markers if m.weight > 0}
    assert weighted == PS_IK_WEIGHTS
    assert set(weighted) <= set(read_trc(TRIAL).markers)          # names spelled as in the trial
    assert shipped["LHeel"].location == pytest.approx((-0.0250701, 0.0105819, 0.00636846))


@pytest.fixture(scope="module")
def ps_ik(tmp_path_factory):
    from drake_limb.io.storage import read_storage
    from drake_limb.kinematics.cli import run_ik

    out = tmp_path_factory.mktemp("ps_ik")
    summary = run_ik(TRIAL, LIMB, out, markers=PS_SET, lock=LOCK, quiet=True)
    return summary, read_storage(out / "ik.mot")


def test_ps_ik_matches_the_authors_ik(ps_ik):
    from drake_limb.io.storage import read_storage

    summary, mot = ps_ik
    assert summary["frames"] == 132 and summary["frames_with_missing_markers"] == 0
    assert summary["markers_not_in_trial"] == ["LKneeLateral", "LKneeMedial", "LAnkleLateral", "LAnkleMedial"]
    assert summary["marker_rms_mean_m"] < 0.010 and summary["marker_error_max_m"] < 0.045   # 8.5 / 38.8 mm
    ref = read_storage(PS_DIR / "IK/PS_ngait_og_ss1_kinematics.mot")
    rmse = {c: _rmse(mot, ref, c) for c in MEASURED}
    assert all(rmse[c] < BOUND[c] for c in MEASURED), rmse
    np.testing.assert_allclose(mot.column("subtalar_angle_l"), 0.0, atol=1e-12)


def test_matches_opensim_same_setup(ps_ik, tmp_path):
    """OpenSim 4.6's InverseKinematicsTool on GC5.osim with the same weighted markers and locks gives our solution
    to < 0.2 deg / 0.2 mm (measured <= 0.10 deg, 0.09 mm)."""
    osim = pytest.importorskip("opensim")
    from drake_limb.io.storage import read_storage

    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()
    model = osim.Model(str(PS_DIR / "GC5.osim"))
    model.initSystem()
    for name in ("subtalar_angle_l", "mtp_angle_l", "subtalar_angle_r", "mtp_angle_r"):
        coord = model.getCoordinateSet().get(name)
        coord.setDefaultValue(0.0)
        coord.setDefaultLocked(True)
    tasks = osim.IKTaskSet()
    for name, w in PS_IK_WEIGHTS.items():
        t = osim.IKMarkerTask()
        t.setName(name)
        t.setWeight(w)
        t.setApply(True)
        tasks.cloneAndAppend(t)
    tool = osim.InverseKinematicsTool()
    tool.setModel(model)
    tool.set_IKTaskSet(tasks)
    tool.setMarkerDataFileName(str(TRIAL))
    tool.setStartTime(0.0)
    tool.setEndTime(1.0917)
    tool.set_accuracy(1e-5)
    tool.setOutputMotionFileName(str(tmp_path / "opensim_ik.mot"))
    tool.setResultsDir(str(tmp_path))
    assert tool.run()
    theirs = read_storage(tmp_path / "opensim_ik.mot")
    _, ours = ps_ik
    assert len(theirs.time) == 132
    for c in MEASURED:
        assert _rmse(ours, theirs, c) < 0.2, c
