"""Scaling a genuinely generic model (Rajagopal 2016, its own generic landmarks) to subject01 and placing the markers
on the static trial (OpenSim's MarkerPlacer)."""

import dataclasses

import numpy as np
import pytest

from drake_limb.kinematics.markers import (MARKER_DIR, RAJAGOPAL_GENERIC, RAJAGOPAL_LANDMARKS, RIGHT_LIMB, MarkerSet,
                                           load_marker_set, read_osim_markers)
from drake_limb.kinematics.trc import read_trc
from tests.paths import SHARED_DATA

STATIC = SHARED_DATA / "opensim_subject01_walk/experimental/subject01_static.trc"
pytestmark = pytest.mark.skipif(not (STATIC.is_file() and RAJAGOPAL_GENERIC.is_file()), reason="data not available")
LOCK = {"subtalar_angle_r": 0.0, "mtp_angle_r": 0.0}
# OpenSim 4.6 ScaleTool on the same inputs (python benchmarks/bench_ik.py --scaling, "opensim" entry): its measured
# "overall scale factor" per segment and the MarkerPlacer's static-pose marker RMS before placement.
OPENSIM_FACTORS = {"pelvis": 1.020949, "femur": 1.084372, "tibia": 1.138577, "foot": 1.003116}
OPENSIM_STATIC_RMS = 0.01474


def test_generic_marker_set_comes_from_the_generic_model():
    ms = load_marker_set(MARKER_DIR / "rajagopal2016_generic_subject01.yaml")
    generic = read_osim_markers(RAJAGOPAL_GENERIC, RIGHT_LIMB)
    for ours, theirs in RAJAGOPAL_LANDMARKS.items():
        np.testing.assert_allclose(ms[ours].location, generic[theirs].location, atol=1e-8)
        assert ms[ours].body == generic[theirs].body and ms[ours].weight == 1.0
    np.testing.assert_allclose(ms["V.Sacral"].location, 0.5 * (np.add(generic["RPSI"].location,
                                                                      generic["LPSI"].location)), atol=1e-8)
    assert all(m.weight == 0.0 for m in ms.markers if m.name not in RAJAGOPAL_LANDMARKS and m.name != "V.Sacral")


@pytest.fixture(scope="module")
def scaled(tmp_path_factory):
    from drake_limb.kinematics.scaling import RAJAGOPAL_SUBJECT01_PAIRS, scale_from_static, write_osim_markers

    tmp = tmp_path_factory.mktemp("scale")
    ms = load_marker_set(MARKER_DIR / "rajagopal2016_generic_subject01.yaml")
    generic = tmp / "generic.osim"
    write_osim_markers(RAJAGOPAL_GENERIC, ms, generic)
    static = read_trc(STATIC)
    res = scale_from_static(generic, ms, static, 72.6, tmp / "out", pairs=RAJAGOPAL_SUBJECT01_PAIRS)
    sms = read_osim_markers(res.osim, RIGHT_LIMB)
    sms = MarkerSet(tuple(dataclasses.replace(m, weight=ms[m.name].weight) for m in sms.markers), sms.source)
    return res, sms, static, ms


def test_factors_match_opensim_scaletool(scaled):
    res, sms, _, ms = scaled
    for seg, f in OPENSIM_FACTORS.items():
        assert res.factors[seg] == pytest.approx(f, rel=1e-5), seg
    # Markers are scaled with their bodies (femur markers by the femur factor).
    np.testing.assert_allclose(sms["R.Knee.Lat"].location, np.multiply(ms["R.Knee.Lat"].location,
                                                                       res.factors["femur"]), rtol=1e-9)


def test_marker_placement_puts_markers_on_the_static_trial(scaled):
    from drake_limb.io.osim import read_osim
    from drake_limb.kinematics.ik import MarkerIK
    from drake_limb.kinematics.scaling import _limb_plant, place_markers

    res, sms, static, _ = scaled
    fixed = dataclasses.replace(sms["R.Heel"], fixed=True)
    sms = MarkerSet(tuple(fixed if m.name == "R.Heel" else m for m in sms.markers), sms.source)
    pl = place_markers(res.osim, sms, static, locked=LOCK)
    # The static pose fits the 9 weighted landmarks at least as well as OpenSim's MarkerPlacer (same objective).
    assert 0.005 < pl.rms_before <= OPENSIM_STATIC_RMS
    assert pl.markers["R.Heel"].location == sms["R.Heel"].location and "R.Heel" not in pl.moved
    assert pl.moved["R.Shank.Front"] > 0.05          # cluster markers start far off and are moved
    # In the static pose every placed marker now sits on its mean static position.
    lp = _limb_plant(read_osim(res.osim, body_map=RIGHT_LIMB, muscles=[]))
    ik = MarkerIK(lp, pl.markers, limits=False)
    q = ik.q0.copy()
    for c, v in zip(pl.coordinates, pl.q):
        q[lp.q_index(c)] = v
    exp = static.mean()
    p = ik.marker_positions(q)
    for j, name in enumerate(ik.names):
        err = np.linalg.norm(p[j] - exp[name])
        assert (err > 1e-3) if name == "R.Heel" else (err < 1e-9), name


def test_ik_command_places_markers_after_scaling(tmp_path, root):
    from drake_limb.kinematics.cli import run_ik
    from drake_limb.kinematics.trc import write_trc

    walk = tmp_path / "walk.trc"
    write_trc(walk, read_trc(STATIC.parent / "subject01_walk.trc").window(0.5, 0.7))
    lock = ["subtalar_angle_r=5.0433832", "mtp_angle_r=0"]
    runs = {place: run_ik(walk, root / "models/gait2392_subject01/limb.yaml", tmp_path / str(place), static=STATIC,
                          mass=72.6, lock=lock, place=place, quiet=True) for place in (False, True)}
    assert "placement" not in runs[False] and (tmp_path / "True/model/markers.yaml").is_file()
    assert load_marker_set(tmp_path / "True/model/markers.yaml")["R.Shank.Front"].location != \
        load_marker_set(MARKER_DIR / "subject01_gait2392.yaml")["R.Shank.Front"].location
    assert runs[True]["marker_rms_mean_m"] < runs[False]["marker_rms_mean_m"] - 1e-3
