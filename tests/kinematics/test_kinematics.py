"""Motion-capture front end: .trc reading, marker sets, marker IK against OpenSim, static-trial scaling."""


import numpy as np
import pytest

from drake_limb.errors import InputError
from drake_limb.kinematics.markers import (MARKER_DIR, RIGHT_LIMB, MarkerSet, load_marker_set, read_osim_markers)
from drake_limb.kinematics.trc import read_trc, write_trc
from tests.paths import SHARED_DATA

DATA = SHARED_DATA / "opensim_subject01_walk"
WALK, STATIC = DATA / "experimental/subject01_walk.trc", DATA / "experimental/subject01_static.trc"
OSIM_IK = DATA / "gait2392/subject01_walk1_ik.mot"
GENERIC = DATA / "gait2392/gait2392_thelen2003muscle.osim"
pytestmark = pytest.mark.skipif(not WALK.is_file(), reason="subject01 data not available")
# OpenSim's reference IK holds these constant (subtalar 5.0434 deg, mtp 0): they were locked there.
LOCKED = {"subtalar_angle_r": np.deg2rad(5.0433832), "mtp_angle_r": 0.0}


def test_read_real_trc_files():
    walk, static = read_trc(WALK), read_trc(STATIC)
    assert (len(walk), len(walk.markers), walk.rate, walk.units) == (151, 41, 60.0, "mm")
    assert (len(static), len(static.markers), static.rate) == (300, 49, 60.0)
    assert walk.time[0] == 0.0 and walk.time[-1] == pytest.approx(2.5)
    # mm -> m: the ASIS is about 1 m above the floor.
    assert 0.9 < walk.marker("R.ASIS")[0, 1] < 1.2
    assert sum(walk.gaps.values()) == 0
    assert "R.Knee.Lat" in static.markers and "R.Knee.Lat" not in walk.markers


def test_gaps_become_nan_and_are_counted(tmp_path):
    d = read_trc(WALK, markers=["R.ASIS", "R.Heel", "R.Toe.Tip"]).window(0.0, 0.2)
    pos = d.positions.copy()
    pos[2:5, 1] = np.nan          # R.Heel missing in 3 frames
    pos[7, 2] = np.nan            # R.Toe.Tip in 1
    import dataclasses

    path = tmp_path / "gaps.trc"
    write_trc(path, dataclasses.replace(d, positions=pos))
    back = read_trc(path)
    assert back.gaps == {"R.ASIS": 0, "R.Heel": 3, "R.Toe.Tip": 1}
    assert np.isnan(back.marker("R.Heel")[2:5]).all()
    np.testing.assert_allclose(back.marker("R.ASIS"), d.marker("R.ASIS"), atol=1e-9)


def _edit_header(tmp_path, old, new, name="bad.trc"):
    text = WALK.read_text().replace(old, new, 1)
    p = tmp_path / name
    p.write_text(text)
    return p


def test_trc_errors(tmp_path):
    with pytest.raises(InputError, match="Units='inch'"):
        read_trc(_edit_header(tmp_path, "\tmm\t", "\tinch\t"))
    meters = read_trc(_edit_header(tmp_path, "\tmm\t", "\tm\t", "m.trc"))
    assert meters.marker("R.ASIS")[0, 1] == pytest.approx(1000 * read_trc(WALK).marker("R.ASIS")[0, 1])
    with pytest.raises(InputError, match=r"did you mean 'R\.ASIS'"):
        read_trc(WALK, markers=["R.ASIS", "R.ASlS"])
    lines = WALK.read_text().splitlines()
    lines[10] = "\t".join(lines[10].split("\t")[:40])
    (tmp_path / "short.trc").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="truncated"):
        read_trc(tmp_path / "short.trc")
    (tmp_path / "cut.trc").write_text("\n".join(WALK.read_text().splitlines()[:60]) + "\n")
    with pytest.raises(InputError, match="NumFrames=151"):
        read_trc(tmp_path / "cut.trc")
    with pytest.raises(InputError, match="not found"):
        read_trc(tmp_path / "nope.trc")


def test_marker_set_matches_osim(root):
    yaml_set = load_marker_set(MARKER_DIR / "subject01_gait2392.yaml")
    osim = read_osim_markers(root / "models/gait2392_subject01/subject01_simbody.osim", RIGHT_LIMB)
    assert {m.body for m in yaml_set.markers} <= {"pelvis", "femur", "tibia", "calcn", "toes"}
    assert not any(n.startswith("L.") and n != "L.ASIS" for n in yaml_set.names)
    for m in yaml_set.markers:
        np.testing.assert_allclose(m.location, osim[m.name].location, atol=1e-8)
    with pytest.raises(InputError, match="no <MarkerSet>"):
        read_osim_markers(GENERIC, RIGHT_LIMB)


@pytest.fixture(scope="module")
def ik_slice(limb_model):
    from drake_limb.kinematics.ik import make_ik

    trial = read_trc(WALK)
    ms = load_marker_set(MARKER_DIR / "subject01_gait2392.yaml")
    ms = MarkerSet(tuple(m for m in ms.markers if m.name in trial.markers), ms.source)
    ik = make_ik(limb_model, ms, locked=LOCKED)
    # Both time bases are seconds of the same recording: the .trc runs 0-2.5 s, OpenSim's .mot 0.5-4.0 s (only
    # 0.5-2.5 s overlap; a lag scan of the whole trial puts the best match at 0 s offset). First 20 common frames.
    data = trial.window(0.5 - 1e-6, 0.5 + 19 / 60 + 1e-3)
    assert len(data) == 20
    return ik, ik.solve(data)


def test_ik_matches_opensim_on_20_frames(ik_slice):
    from drake_limb.io.storage import read_storage

    _, res = ik_slice
    ref = read_storage(OSIM_IK)
    for coord, tol in (("hip_flexion_r", 2.0), ("knee_angle_r", 2.0), ("ankle_angle_r", 2.5)):
        rmse = np.sqrt(np.mean((np.rad2deg(res.column(coord)) - np.interp(res.time, ref.time, ref.column(coord)))
                               ** 2))
        assert rmse < tol, (coord, rmse)
    # The shipped file's pose gives 12.5 mm RMS on these markers: it was not solved with these 15 markers and
    # uniform weights (OpenSim 4.6's own IK with them gives our solution to 0.01 deg; benchmarks/bench_ik.py).
    assert res.residual_rms.mean() < 0.011 and res.residual_rms.max() < 0.013
    assert (res.markers_used == 15).all()


def test_ik_missing_markers_and_mot_output(ik_slice, tmp_path, limb_model):
    import dataclasses

    from drake_limb.io.storage import read_storage
    from drake_limb.model.trial import load_trial

    ik, full = ik_slice
    data = read_trc(WALK, markers=ik.names).window(0.5 - 1e-6, 0.5 + 4 / 60 + 1e-3)
    pos = data.positions.copy()
    pos[1, ik.names.index("R.Thigh.Front")] = np.nan
    res = ik.solve(dataclasses.replace(data, positions=pos))
    assert list(res.markers_used) == [15, 14, 15, 15, 15] and res.missing["R.Thigh.Front"] == 1
    for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r"):  # sagittal angles barely move without it
        assert np.rad2deg(abs(res.column(c)[1] - full.column(c)[1])) < 1.0, c
    res.write_mot(tmp_path / "ik.mot")
    mot = read_storage(tmp_path / "ik.mot")
    assert mot.in_degrees and "knee_angle_r" in mot.columns
    np.testing.assert_allclose(mot.column("knee_angle_r"), np.rad2deg(res.column("knee_angle_r")), atol=1e-5)
    full.write_mot(tmp_path / "full.mot")
    trial = load_trial(limb_model.description, tmp_path / "full.mot", DATA / "experimental/subject01_walk_grf.mot",
                       filter_hz=None)
    assert trial.start == pytest.approx(0.5)
    from drake_limb.kinematics.ik import make_ik

    with_knees = make_ik(limb_model, load_marker_set(MARKER_DIR / "subject01_gait2392.yaml"))
    with pytest.raises(InputError, match="R.Knee.Lat"):  # static-only markers asked of the walking trial
        with_knees.solve(data)


def test_scaling_generic_to_subject01(tmp_path, root):
    from drake_limb.kinematics.scaling import scale_from_static, segment_lengths
    from drake_limb.model.limb_model import load_limb_model

    res = scale_from_static(GENERIC, load_marker_set(MARKER_DIR / "gait2392_generic.yaml"), read_trc(STATIC),
                            72.6, tmp_path, limb_template=root / "models/gait2392_subject01/limb.yaml",
                            name="subject01_scaled")
    ours = load_limb_model(res.limb_yaml)
    opensim = load_limb_model(root / "models/gait2392_subject01/limb.yaml")
    a, b = segment_lengths(ours.description), segment_lengths(opensim.description)
    for seg in ("pelvis", "femur", "tibia", "calcn"):
        assert a[seg] == pytest.approx(b[seg], rel=0.03), seg
    # Masses: the model's distribution at the subject's mass (OpenSim's scaled model has the same masses).
    for x, y in zip(ours.description.bodies, opensim.description.bodies):
        assert x.mass == pytest.approx(y.mass, rel=1e-6)
    # l_opt and l_TS scale with the musculotendon length at the default pose (vasti lengthen with the femur).
    generic = load_limb_model(root / "models/gait2392_subject01/limb.yaml")  # same l_opt as the generic model
    vm = ours.description.muscles[[m.name for m in ours.description.muscles].index("vas_med_r")]
    vm0 = generic.description.muscles[[m.name for m in generic.description.muscles].index("vas_med_r")]
    assert vm.optimal_fiber_length / vm0.optimal_fiber_length == pytest.approx(res.fiber_ratios["vas_med_r"])
    assert 1.05 < res.fiber_ratios["vas_med_r"] < 1.2
