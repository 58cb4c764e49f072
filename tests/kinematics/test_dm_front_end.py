"""Grand Challenge DM front end: zero-coded gaps, the DM marker set, the hinge-knee DM model, IK and the scenario;
and the both-legs IK on subject01 against OpenSim's shipped IK."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from drake_limb.errors import InputError
from drake_limb.kinematics.markers import MARKER_DIR, MarkerSet, load_marker_set, read_osim_markers
from drake_limb.kinematics.trc import read_trc, write_trc
from tests.paths import SHARED_DATA

ROOT = Path(__file__).resolve().parents[2]
DM_DIR = ROOT.parent / "shared/data/grand_challenge_DM_sixth_jam"
MA = DM_DIR / "experimental_data/motion_analysis"
SMOOTH = MA / "DM_smooth1_new.trc"
HINGE = ROOT / "models/dm_right_hinge/limb.yaml"
S01 = SHARED_DATA / "opensim_subject01_walk"
needs_dm = pytest.mark.skipif(not SMOOTH.is_file(), reason="shared Grand Challenge DM data not beside the repo")


def test_zero_coded_gaps_are_counted(tmp_path):
    walk = S01 / "experimental/subject01_walk.trc"
    if not walk.is_file():
        pytest.skip("subject01 data not available")
    d = read_trc(walk, markers=["R.ASIS", "R.Heel"]).window(0.0, 0.1)
    pos = d.positions.copy()
    pos[1:4, 1] = 0.0                      # R.Heel exported as 0 0 0 in three frames
    write_trc(tmp_path / "z.trc", dataclasses.replace(d, positions=pos))
    back = read_trc(tmp_path / "z.trc")
    assert back.gaps == {"R.ASIS": 0, "R.Heel": 3} and np.isnan(back.marker("R.Heel")[1:4]).all()
    kept = read_trc(tmp_path / "z.trc", zeros_as_gaps=False)
    assert kept.gaps == {"R.ASIS": 0, "R.Heel": 0} and (kept.marker("R.Heel")[1:4] == 0).all()
    # A unit flag the reader does not know is an error naming the field; cm is converted.
    text = (tmp_path / "z.trc").read_text().replace("\tmm\t", "\tcm\t", 1)
    (tmp_path / "cm.trc").write_text(text)
    assert read_trc(tmp_path / "cm.trc").marker("R.ASIS")[0, 1] == pytest.approx(10 * d.marker("R.ASIS")[0, 1])


@needs_dm
def test_dm_trial_gaps_and_units():
    d = read_trc(SMOOTH)
    assert (d.units, d.rate, len(d), len(d.markers)) == ("mm", 120.0, 370, 68)
    # The static-only knee/ankle markers are written as 0 0 0 in every frame of the walking trial.
    for name in ("R_Knee_Lateral", "R_Knee_Medial", "R_Ankle_Lateral", "RankleMedial"):
        assert d.gaps[name] == 370, name
    assert d.gaps["L_Hindfoot"] == 19 and d.gaps["R_Heel"] == 0
    assert 0.85 < np.nanmean(d.marker("R_Asis")[:, 1]) < 1.1      # mm -> m; Y up


@needs_dm
def test_dm_marker_set_is_the_generated_one(tmp_path):
    from drake_limb.kinematics.markers import DM_EXCLUDED, generate_dm_marker_set

    fresh = generate_dm_marker_set(tmp_path / "dm.yaml")
    shipped = load_marker_set(MARKER_DIR / "dm_right.yaml")
    assert shipped.names == fresh.names and len(shipped.names) == 21
    for a, b in zip(shipped.markers, fresh.markers):
        assert (a.body, a.weight) == (b.body, b.weight)
        np.testing.assert_allclose(a.location, b.location, atol=1e-8)
    raw = read_osim_markers(DM_DIR / "DM_markers.xml")        # a stand-alone <MarkerSet> file
    assert raw["R.Heel"].location == shipped["R_Heel"].location and raw["R.Heel"].body == "calcn_r"
    assert not set(n.replace(".", "_") for n in DM_EXCLUDED) & set(shipped.names)
    assert set(shipped.names) <= set(read_trc(SMOOTH).markers)  # names spelled as in the trials


def _poses(description, q_values, bodies):
    from drake_limb.plant.limb_plant import AddLimbPlant

    lp = AddLimbPlant(None, description, time_step=0.0, prescribed=None, position_limits=False)
    ctx = lp.plant.CreateDefaultContext()
    q = lp.plant.GetPositions(ctx)
    for c in description.independent_coordinates:
        q[lp.q_index(c.name)] = q_values.get(c.name, c.default)
    lp.plant.SetPositions(ctx, q)
    return {b: lp.plant.EvalBodyPoseInWorld(ctx, lp.plant.GetBodyByName(b)) for b in bodies}


@needs_dm
def test_dm_hinge_keeps_dm_kinematics():
    """The hinge model's tibia equals DM.osim's 6-DOF knee with the secondary DOFs at their defaults, at any
    flexion; its patella equals DM.osim's in the default pose (where it was welded)."""
    from drake_limb.io.osim import read_osim
    from drake_limb.model.limb_model import load_limb_model

    hinge = load_limb_model(HINGE).description
    names = {"pelvis": "pelvis", "femur_r": "femur", "tibia_r": "tibia", "patella_r": "patella"}
    full = read_osim(ROOT / "models/knee_dm_implant/DM.osim", body_map=names, muscles=[])
    assert "knee_add_r" in {c.name for c in full.independent_coordinates}
    assert {c.name for c in hinge.independent_coordinates} >= {"knee_flex_r"}
    assert not {"knee_add_r", "knee_tx_r", "pf_flex_r"} & {c.name for c in hinge.independent_coordinates}
    defaults = {c.name: c.default for c in full.independent_coordinates}
    for flex in (defaults["knee_flex_r"], np.deg2rad(40.0)):
        a = _poses(hinge, {"knee_flex_r": flex}, ["tibia"])
        b = _poses(full, dict(defaults, knee_flex_r=flex), ["tibia"])
        np.testing.assert_allclose(a["tibia"].GetAsMatrix4(), b["tibia"].GetAsMatrix4(), atol=1e-9)
    a = _poses(hinge, {}, ["patella"])
    b = _poses(full, defaults, ["patella"])
    np.testing.assert_allclose(a["patella"].GetAsMatrix4(), b["patella"].GetAsMatrix4(), atol=1e-6)


@needs_dm
def test_dm_ik_cli_reports_gaps_and_fits(tmp_path):
    from drake_limb.kinematics.cli import run_ik

    short = read_trc(SMOOTH).window(2.5, 2.5 + 29 / 120 + 1e-6)
    assert len(short) == 30
    write_trc(tmp_path / "dm30.trc", short)
    s = run_ik(tmp_path / "dm30.trc", HINGE, tmp_path / "out", markers=MARKER_DIR / "dm_right.yaml",
               lock=["mtp_angle_r=0"], quiet=True)
    assert s["markers_never_seen"] == ["R_Knee_Lateral", "R_Ankle_Lateral", "RankleMedial"]
    assert s["marker_rms_mean_m"] < 0.011 and s["marker_error_max_m"] < 0.03
    assert json.loads((tmp_path / "out/ik_summary.json").read_text())["frames"] == 30
    from drake_limb.io.storage import read_storage

    mot = read_storage(tmp_path / "out/ik.mot")
    knee = mot.column("knee_flex_r")                # right heel strike at 2.54 s: knee nearly straight
    assert 0.0 < knee.min() < 15.0 and knee.max() < 40.0
    np.testing.assert_allclose(mot.column("mtp_angle_r"), 0.0, atol=1e-12)
    # The shipped IK the scenario reads agrees with this run on the common frames.
    shipped = read_storage(ROOT / "models/dm_right_hinge/ik/DM_smooth1_ik.mot")
    np.testing.assert_allclose(np.interp(mot.time, shipped.time, shipped.column("knee_flex_r")), knee, atol=0.05)
    with pytest.raises(InputError, match="R_Heal"):     # a marker-set name the trial lacks
        from drake_limb.kinematics.ik import make_ik
        from drake_limb.kinematics.markers import Marker
        from drake_limb.model.limb_model import load_limb_model

        ms = load_marker_set(MARKER_DIR / "dm_right.yaml")
        bad = MarkerSet(ms.markers + (Marker("R_Heal", "calcn", (0.0, 0.0, 0.0)),), "test")
        make_ik(load_limb_model(HINGE), bad).solve(short)


@needs_dm
@pytest.mark.parametrize("trial", ["smooth1", "bouncy5"])
def test_dm_scenarios_load(root, trial):
    from drake_limb.diagrams import load_model_and_trial
    from drake_limb.scenario import load_scenario

    model, tr = load_model_and_trial(load_scenario(root / f"diagrams/gait_dm_{trial}.yaml"))
    assert model.tracked_coordinates == ["hip_flex_r", "knee_flex_r", "ankle_flex_r"]
    # One right gait cycle from heel strike on plate 1: vertical GRF on, then off (swing).
    t = np.linspace(tr.start, tr.end, 200)
    fy = tr.grf_at(t)[:, 1]
    assert fy.max() > 600.0 and fy[-1] < 5.0 and tr.end - tr.start > 1.0


def test_both_legs_ik_matches_opensim_shipped_ik():
    """Pelvis + both legs, thigh clusters weighted 0.1, subtalar/mtp locked: < 2 deg from OpenSim's shipped IK over
    the 121 common frames (0.5-2.5 s; issue target)."""
    walk = S01 / "experimental/subject01_walk.trc"
    if not walk.is_file():
        pytest.skip("subject01 data not available")
    from drake_limb.io.osim import read_osim
    from drake_limb.io.storage import read_storage
    from drake_limb.kinematics.ik import both_legs, make_osim_ik
    from drake_limb.kinematics.markers import RIGHT_LIMB

    trial = read_trc(walk)
    ms = load_marker_set(MARKER_DIR / "subject01_gait2392_both_legs.yaml")
    ms = MarkerSet(tuple(m for m in ms.markers if m.name in trial.markers), ms.source)
    desc = read_osim(ROOT / "models/gait2392_subject01/subject01_simbody.osim", body_map=both_legs(RIGHT_LIMB),
                     muscles=[])
    sub = np.deg2rad(5.0433832)
    ik = make_osim_ik(desc, ms, locked={"subtalar_angle_r": sub, "mtp_angle_r": 0.0, "subtalar_angle_l": sub,
                                        "mtp_angle_l": 0.0})
    res = ik.solve(trial.window(0.5 - 1e-6, 2.5 + 1e-6))
    assert len(res.time) == 121 and "knee_angle_l" in res.coordinates and (res.markers_used == 27).all()
    ref = read_storage(S01 / "gait2392/subject01_walk1_ik.mot")
    for c in ("hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r",
              "knee_angle_l"):
        d = np.rad2deg(res.column(c)) - np.interp(res.time, ref.time, ref.column(c))
        assert np.sqrt(np.mean(d ** 2)) < 2.0, c


@needs_dm
def test_dm_hinge_osim_is_reproducible(tmp_path):
    pytest.importorskip("opensim")
    import hashlib
    import importlib.util

    spec = importlib.util.spec_from_file_location("prepare_dm_hinge", ROOT / "tools/prepare_dm_hinge.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    out = tool.prepare_dm_hinge(out=tmp_path / "DM_right_hinge.osim")
    shipped = ROOT / "models/dm_right_hinge/DM_right_hinge.osim"
    assert hashlib.sha256(out.read_bytes()).digest() == hashlib.sha256(shipped.read_bytes()).digest()
    assert not (tmp_path / "opensim.log").exists()
