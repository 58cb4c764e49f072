"""Marker IK benchmark: subject01 walk against OpenSim (shipped IK file and OpenSim 4.6 run here), DM trials.

subject01 (``subject01_walk.trc``, 151 frames, on OpenSim's scaled ``subject01_simbody.osim`` with its placed
markers). Three IK setups, each solved by drake_limb AND by OpenSim 4.6's InverseKinematicsTool (``import opensim``;
skipped if absent) with identical markers, weights and locked coordinates:

- ``right_free``: pelvis + right-leg markers (15), weights 1, all coordinates free (the limb plant);
- ``right_locked``: the same with subtalar/mtp locked at the shipped file's constants (5.0434°, 0);
- ``both_legs``: pelvis + both legs (27 markers in the walk), thigh-cluster markers weighted 0.1, subtalar/mtp of
  both legs locked (``drake-limb ik --both-legs`` with ``models/markers/subject01_gait2392_both_legs.yaml``).

Reported: per-coordinate RMSE against the shipped ``subject01_walk1_ik.mot`` over the overlapping 0.5-2.5 s
(121 frames), the largest |difference| from OpenSim's own IK of the same setup, marker residual RMS (mean over
frames) and max (over frames and markers) [mm] for both solvers, and frames per second. Also the residuals of the
shipped file's own pose in the model. DM (``DM_smooth1_new.trc``, ``DM_bouncy5_new.trc``) on the hinge-knee DM
limb: marker RMS / max and frames/s.

Scaling (``scaling`` entry): a genuinely generic model with its own generic marker set — Rajagopal 2016
(``rajagopal2016_walk_emg/models/Rajagopal2016.osim``), its landmarks renamed to subject01's
(``models/markers/rajagopal2016_generic_subject01.yaml``) — scaled to subject01 from ``subject01_static.trc``
(72.6 kg; pairs ``scaling.RAJAGOPAL_SUBJECT01_PAIRS``), markers then placed from the static trial, by drake_limb
(``scale_from_static`` + ``place_markers``) and by OpenSim 4.6's ScaleTool (measurements on the same pairs and bodies,
MarkerPlacer with the same weights, subtalar/mtp held at 0) on the SAME input files. Reported: segment factors,
static-pose marker RMS / max before placement, placed marker locations (max difference), then IK of the walk (15
pelvis + right-leg markers, weights 1, subtalar/mtp at 0) by each tool on its own scaled model: per-coordinate RMSE
ours vs OpenSim, marker RMS / max, and our IK on OpenSim's scaled model. Run: ``python benchmarks/bench_ik.py``
(prints JSON; ``--scaling`` runs only the scaling comparison).
"""

import contextlib
import dataclasses
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drake_limb.io.osim import read_osim  # noqa: E402
from drake_limb.io.storage import read_storage  # noqa: E402
from drake_limb.kinematics.ik import both_legs, make_ik, make_osim_ik  # noqa: E402
from drake_limb.kinematics.markers import MARKER_DIR, RIGHT_LIMB, MarkerSet, load_marker_set  # noqa: E402
from drake_limb.kinematics.trc import read_trc  # noqa: E402
from drake_limb.model.limb_model import load_limb_model  # noqa: E402

DATA = ROOT.parent / "shared/data/opensim_subject01_walk"
OSIM = ROOT / "models/gait2392_subject01/subject01_simbody.osim"
WALK = DATA / "experimental/subject01_walk.trc"
REF = DATA / "gait2392/subject01_walk1_ik.mot"
DM = ROOT.parent / "shared/data/grand_challenge_DM_sixth_jam/experimental_data/motion_analysis"
SUBTALAR = np.deg2rad(5.0433832)   # the shipped file holds subtalar at this constant and mtp at 0
COMPARED = ("pelvis_tilt", "pelvis_list", "pelvis_rotation", "hip_flexion_r", "hip_adduction_r", "hip_rotation_r",
            "knee_angle_r", "ankle_angle_r")


def _in_trial(ms, trial):
    return MarkerSet(tuple(m for m in ms.markers if m.name in trial.markers), ms.source)


def setups(trial):
    model = load_limb_model(ROOT / "models/gait2392_subject01/limb.yaml")
    right = _in_trial(load_marker_set(MARKER_DIR / "subject01_gait2392.yaml"), trial)
    both = _in_trial(load_marker_set(MARKER_DIR / "subject01_gait2392_both_legs.yaml"), trial)
    lock_r = {"subtalar_angle_r": SUBTALAR, "mtp_angle_r": 0.0}
    lock_both = dict(lock_r, subtalar_angle_l=SUBTALAR, mtp_angle_l=0.0)
    desc = read_osim(OSIM, body_map=both_legs(RIGHT_LIMB), muscles=[])
    return {
        "right_free": (lambda: make_ik(model, right), right, {}),
        "right_locked": (lambda: make_ik(model, right, locked=lock_r), right, lock_r),
        "both_legs": (lambda: make_osim_ik(desc, both, locked=lock_both, coupled_reference=model.coupled_reference),
                      both, lock_both),
    }


@contextlib.contextmanager
def _quiet_stdout():
    """Silence file descriptor 1 (OpenSim prints its model summary from C++, past sys.stdout)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as devnull:
        os.dup2(devnull.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


def _lock_coordinates(osim, tasks, locked: dict) -> None:
    """OpenSim IK coordinate tasks holding each ``locked`` coordinate at its value (weight 1e6)."""
    for name, value in locked.items():
        t = osim.IKCoordinateTask()
        t.setName(name)
        t.setApply(True)
        t.setWeight(1e6)
        t.setValueType(osim.IKCoordinateTask.ManualValue)
        t.setValue(value)
        tasks.cloneAndAppend(t)


def opensim_ik(markers: MarkerSet, locked: dict, out_dir: Path, coords=COMPARED):
    """OpenSim 4.6 IK of the walk on subject01_simbody.osim: only ``markers`` (with their weights), ``locked``
    coordinates as IKCoordinateTasks of weight 1e6 at the value. Returns (time, {coord: deg}, rms, max, wall)."""
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(str(OSIM))
    tool = osim.InverseKinematicsTool()
    tool.setModel(model)
    tool.setMarkerDataFileName(str(WALK))
    tasks = osim.IKTaskSet()
    weights = {m.name: m.weight for m in markers.markers}
    for i in range(model.getMarkerSet().getSize()):
        name = model.getMarkerSet().get(i).getName()
        t = osim.IKMarkerTask()
        t.setName(name)
        t.setApply(name in weights)
        t.setWeight(weights.get(name, 0.0))
        tasks.cloneAndAppend(t)
    _lock_coordinates(osim, tasks, locked)
    tool.set_IKTaskSet(tasks)
    tool.setStartTime(0.0)
    tool.setEndTime(2.5)
    tool.set_accuracy(1e-6)
    tool.set_report_errors(True)
    tool.setResultsDir(str(out_dir))
    tool.setOutputMotionFileName(str(out_dir / "ik.mot"))
    with _quiet_stdout():
        t0 = time.perf_counter()
        tool.run()
        wall = time.perf_counter() - t0
    mot = read_storage(out_dir / "ik.mot")
    err = read_storage(out_dir / "_ik_marker_errors.sto")
    return mot.time, {c: mot.column(c) for c in coords}, err.column("marker_error_RMS"), \
        err.column("marker_error_max"), wall


def rmse_vs(time, deg, ref):
    ok = time >= ref.time[0] - 1e-9
    return int(ok.sum()), {c: float(np.sqrt(np.mean((deg[c][ok] - np.interp(time[ok], ref.time, ref.column(c))) ** 2)))
                           for c in COMPARED}


def reference_pose_residuals(trial, ref):
    """Marker residuals of the shipped file's pose in the model (pelvis + right leg, 15 markers)."""
    model = load_limb_model(ROOT / "models/gait2392_subject01/limb.yaml")
    ik = make_ik(model, _in_trial(load_marker_set(MARKER_DIR / "subject01_gait2392.yaml"), trial))
    X = trial.select(ik.names).positions
    per, rms = [], []
    for k, t in enumerate(trial.time):
        if t < ref.time[0] - 1e-9:
            continue
        q = ik.q0.copy()
        for j, c in enumerate(ik.coordinates):
            v = float(np.interp(t, ref.time, ref.column(c)))
            q[ik.lp.q_index(c)] = np.deg2rad(v) if ik.rotational[j] else v
        e = np.linalg.norm(ik.marker_positions(q) - X[k], axis=1)
        per.append(e)
        rms.append(np.sqrt(np.mean(e ** 2)))
    per = np.array(per)
    return {"marker_rms_mean_mm": round(1000 * float(np.mean(rms)), 2),
            "per_marker_rms_mm": {n: round(1000 * float(np.sqrt(np.mean(per[:, j] ** 2))), 1)
                                  for j, n in enumerate(ik.names)}}


STATIC = DATA / "experimental/subject01_static.trc"
SUBJECT_MASS = 72.6
SCALE_BODIES = {"pelvis": ["pelvis", "torso"], "femur": ["femur_r", "femur_l", "patella_r", "patella_l"],
                "tibia": ["tibia_r", "tibia_l"], "foot": ["talus_r", "calcn_r", "toes_r", "talus_l", "calcn_l", "toes_l"]}
FOOT_LOCK = {"subtalar_angle_r": 0.0, "mtp_angle_r": 0.0}
SCALE_COMPARED = ("pelvis_tilt", "pelvis_list", "pelvis_rotation", "hip_flexion_r", "hip_adduction_r",
                  "hip_rotation_r", "knee_angle_r", "ankle_angle_r")


def opensim_scale(generic: Path, markers: MarkerSet, pairs: dict, out: Path):
    """OpenSim 4.6 ScaleTool on ``generic``: measurement scaling with ``pairs`` on SCALE_BODIES (uniform), mass
    distribution preserved, MarkerPlacer on the whole static trial with ``markers``' weights and FOOT_LOCK as
    coordinate tasks (weight 1e6). Returns (factors, static RMS, static max [m], placed .osim, wall [s])."""
    import re

    import opensim as osim

    log = out / "opensim_scale.log"
    osim.Logger.setLevelString("info")
    osim.Logger.removeFileSink()
    osim.Logger.addFileSink(str(log))
    tool = osim.ScaleTool()
    tool.setName("subject01")
    tool.setSubjectMass(SUBJECT_MASS)
    tool.getGenericModelMaker().setModelFileName(str(generic))
    sc = tool.getModelScaler()
    sc.setApply(True)
    order = osim.ArrayStr()
    order.append("measurements")
    sc.setScalingOrder(order)
    for seg, ps in pairs.items():
        m = osim.Measurement()
        m.setName(seg)
        m.setApply(True)
        for a, b in ps:
            m.getMarkerPairSet().cloneAndAppend(osim.MarkerPair(a, b))
        for body in SCALE_BODIES[seg]:
            bs = osim.BodyScale()
            bs.setName(body)
            axes = osim.ArrayStr()
            for x in "XYZ":
                axes.append(x)
            bs.setAxisNames(axes)
            m.getBodyScaleSet().cloneAndAppend(bs)
        sc.addMeasurement(m)
    window = osim.ArrayDouble()
    window.append(0.0)
    window.append(10.0)
    sc.setMarkerFileName(str(STATIC))
    sc.setTimeRange(window)
    sc.setPreserveMassDist(True)
    sc.setOutputModelFileName(str(out / "opensim_scaled.osim"))
    mp = tool.getMarkerPlacer()
    mp.setApply(True)
    mp.setStaticPoseFileName(str(STATIC))
    mp.setTimeRange(window)
    tasks = mp.getIKTaskSet()
    for mk in markers.markers:
        t = osim.IKMarkerTask()
        t.setName(mk.name)
        t.setApply(mk.weight > 0)
        t.setWeight(mk.weight)
        tasks.cloneAndAppend(t)
    _lock_coordinates(osim, tasks, FOOT_LOCK)
    mp.setMaxMarkerMovement(-1.0)
    mp.setOutputModelFileName(str(out / "opensim_placed.osim"))
    mp.setOutputMotionFileName(str(out / "opensim_static_pose.mot"))
    with _quiet_stdout():
        t0 = time.perf_counter()
        if not tool.run():
            raise RuntimeError(f"OpenSim ScaleTool failed; see {log}")
        wall = time.perf_counter() - t0
    osim.Logger.removeFileSink()
    text = log.read_text()
    factors = [float(x) for x in re.findall(r"overall scale factor = ([0-9.eE+-]+)", text)]
    rms, mx = re.findall(r"marker error: RMS = ([0-9.eE+-]+), max = ([0-9.eE+-]+)", text)[-1]
    return dict(zip(pairs, factors)), float(rms), float(mx), out / "opensim_placed.osim", wall


def opensim_ik_on(model_path: Path, markers: MarkerSet, locked: dict, out_dir: Path, coords=SCALE_COMPARED):
    """OpenSim 4.6 IK of the walk on ``model_path`` (its markers), tasks as in ``opensim_ik``."""
    global OSIM
    saved, OSIM = OSIM, model_path
    try:
        return opensim_ik(markers, locked, out_dir, coords)
    finally:
        OSIM = saved


def scaling_comparison(have_opensim: bool) -> dict:
    from drake_limb.kinematics.markers import RAJAGOPAL_GENERIC, read_osim_markers
    from drake_limb.kinematics.scaling import (RAJAGOPAL_SUBJECT01_PAIRS, place_markers, scale_from_static,
                                               write_osim_markers)

    generic_set = load_marker_set(MARKER_DIR / "rajagopal2016_generic_subject01.yaml")
    static, walk = read_trc(STATIC), read_trc(WALK)
    out = {"generic_model": str(RAJAGOPAL_GENERIC), "static": str(STATIC), "subject_mass_kg": SUBJECT_MASS}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        generic = tmp / "generic.osim"      # Rajagopal2016.osim with the generic subject01-named marker set
        write_osim_markers(RAJAGOPAL_GENERIC, generic_set, generic)
        t0 = time.perf_counter()
        res = scale_from_static(generic, generic_set, static, SUBJECT_MASS, tmp / "ours", name="scaled",
                                pairs=RAJAGOPAL_SUBJECT01_PAIRS)
        scaled = read_osim_markers(res.osim, RIGHT_LIMB)
        scaled = MarkerSet(tuple(dataclasses.replace(m, weight=generic_set[m.name].weight) for m in scaled.markers),
                           scaled.source)
        pl = place_markers(res.osim, scaled, static, locked=FOOT_LOCK)
        ours_placed = tmp / "ours_placed.osim"
        write_osim_markers(res.osim, pl.markers, ours_placed)
        wall = time.perf_counter() - t0
        out["ours"] = {"factors": {k: round(v, 6) for k, v in res.factors.items()},
                       "static_rms_before_placement_mm": round(1000 * pl.rms_before, 2),
                       "static_max_before_placement_mm": round(1000 * pl.max_before, 2),
                       "static_pose_deg": {c: round(float(np.rad2deg(v)), 2) for c, v in zip(pl.coordinates, pl.q)
                                           if c in SCALE_COMPARED},
                       "scale_and_place_wall_s": round(wall, 2)}
        in_walk = MarkerSet(tuple(dataclasses.replace(m, weight=1.0) for m in pl.markers.markers
                                  if m.name in walk.markers), "placed")
        desc = read_osim(ours_placed, body_map=RIGHT_LIMB, muscles=[])
        ours_ik = make_osim_ik(desc, in_walk, locked=FOOT_LOCK).solve(walk)
        s = ours_ik.summary()
        out["ours"]["walk_ik"] = {"markers": len(in_walk.names),
                                  "marker_rms_mean_mm": round(1000 * s["marker_rms_mean_m"], 2),
                                  "marker_error_max_mm": round(1000 * s["marker_error_max_m"], 2),
                                  "frames_per_second": round(s["frames_per_second"], 1)}
        if have_opensim:
            f_os, rms_os, max_os, os_placed, wall_os = opensim_scale(generic, generic_set, RAJAGOPAL_SUBJECT01_PAIRS,
                                                                     tmp)
            os_markers = read_osim_markers(os_placed, RIGHT_LIMB)
            diff = {m.name: 1000 * float(np.linalg.norm(np.subtract(m.location, os_markers[m.name].location)))
                    for m in pl.markers.markers}
            t_os, deg_os, rms_w, max_w, wall_ik = opensim_ik_on(os_placed, in_walk, FOOT_LOCK, tmp)
            deg_ours = {c: np.interp(t_os, ours_ik.time, ours_ik.degrees()[:, ours_ik.coordinates.index(c)])
                        for c in SCALE_COMPARED}
            # Our IK on OpenSim's scaled + placed model: what is left is the two models' difference.
            d_os = read_osim(os_placed, body_map=RIGHT_LIMB, muscles=[])
            os_markers_walk = MarkerSet(tuple(dataclasses.replace(m, weight=1.0) for m in os_markers.markers
                                              if m.name in in_walk.names), "opensim placed")
            ours_on_os = make_osim_ik(d_os, os_markers_walk, locked=FOOT_LOCK).solve(walk)
            deg_oo = {c: np.interp(t_os, ours_on_os.time, ours_on_os.degrees()[:, ours_on_os.coordinates.index(c)])
                      for c in SCALE_COMPARED}
            out["opensim"] = {"factors": {k: round(v, 6) for k, v in f_os.items()},
                              "static_rms_before_placement_mm": round(1000 * rms_os, 2),
                              "static_max_before_placement_mm": round(1000 * max_os, 2),
                              "scale_and_place_wall_s": round(wall_os, 2),
                              "walk_ik": {"marker_rms_mean_mm": round(1000 * float(np.mean(rms_w)), 2),
                                          "marker_error_max_mm": round(1000 * float(np.max(max_w)), 2),
                                          "frames_per_second": round(len(t_os) / wall_ik, 1)}}
            out["placed_marker_location_diff_mm"] = {"max": round(max(diff.values()), 2),
                                                     "worst": max(diff, key=diff.get)}
            out["walk_ik_rmse_ours_vs_opensim_deg"] = {
                c: round(float(np.sqrt(np.mean((deg_ours[c] - deg_os[c]) ** 2))), 3) for c in SCALE_COMPARED}
            out["walk_ik_rmse_our_ik_on_opensim_model_vs_opensim_deg"] = {
                c: round(float(np.sqrt(np.mean((deg_oo[c] - deg_os[c]) ** 2))), 3) for c in SCALE_COMPARED}
    return out


def main():
    have_opensim = True
    try:
        import opensim  # noqa: F401
    except ImportError:
        have_opensim = False
    if "--scaling" in sys.argv:
        print(json.dumps({"scaling": scaling_comparison(have_opensim)}, indent=2))
        return
    trial = read_trc(WALK)
    ref = read_storage(REF)
    out = {"reference_pose_in_model": reference_pose_residuals(trial, ref)}
    for label, (build, markers, locked) in setups(trial).items():
        ik = build()
        res = ik.solve(trial)
        deg = {c: res.degrees()[:, res.coordinates.index(c)] for c in COMPARED}
        n, rmse = rmse_vs(res.time, deg, ref)
        s = res.summary()
        ok = res.time >= ref.time[0] - 1e-9
        full = np.array([m.weight == 1.0 for m in ik.marker_set.markers])
        e_full = res.marker_errors[:, full]
        rms_full = np.sqrt(np.nanmean(e_full ** 2, axis=1))
        row = {"markers": len(markers.names),
               "rmse_vs_shipped_deg": {c: round(v, 2) for c, v in rmse.items()}, "frames_compared": n,
               "ours": {"marker_rms_mean_mm": round(1000 * s["marker_rms_mean_m"], 2),
                        "marker_rms_mean_0.5-2.5s_mm": round(1000 * float(res.residual_rms[ok].mean()), 2),
                        "marker_error_max_mm": round(1000 * s["marker_error_max_m"], 2),
                        "weight_1_markers": int(full.sum()),
                        "marker_rms_mean_weight_1_mm": round(1000 * float(rms_full.mean()), 2),
                        "marker_error_max_weight_1_mm": round(1000 * float(np.nanmax(e_full)), 2),
                        "frames_per_second": round(s["frames_per_second"], 1)}}
        if have_opensim:
            with tempfile.TemporaryDirectory() as tmp:
                t_os, deg_os, rms_os, max_os, wall = opensim_ik(markers, locked, Path(tmp))
            _, rmse_os = rmse_vs(t_os, deg_os, ref)
            ours_at = {c: np.interp(t_os, res.time, deg[c]) for c in COMPARED}
            row["opensim"] = {"rmse_vs_shipped_deg": {c: round(v, 2) for c, v in rmse_os.items()},
                              "max_abs_diff_from_ours_deg": round(max(float(np.max(np.abs(ours_at[c] - deg_os[c])))
                                                                      for c in COMPARED), 4),
                              "marker_rms_mean_mm": round(1000 * float(np.mean(rms_os)), 2),
                              "marker_error_max_mm": round(1000 * float(np.max(max_os)), 2),
                              "frames_per_second": round(len(t_os) / wall, 1)}
        out[label] = row
    dm_model = load_limb_model(ROOT / "models/dm_right_hinge/limb.yaml")
    dm_markers = load_marker_set(MARKER_DIR / "dm_right.yaml")
    if DM.is_dir():
        for t in ("smooth1", "bouncy5"):
            data = read_trc(DM / f"DM_{t}_new.trc")
            res = make_ik(dm_model, dm_markers, locked={"mtp_angle_r": 0.0}).solve(data)
            s = res.summary()
            never = [k for k, v in res.missing.items() if v == len(res.time)]
            out[f"dm_{t}"] = {"frames": s["frames"], "markers_used": int(res.markers_used.max()),
                              "markers_never_seen": never,
                              "marker_rms_mean_mm": round(1000 * s["marker_rms_mean_m"], 2),
                              "marker_rms_max_mm": round(1000 * s["marker_rms_max_m"], 2),
                              "marker_error_max_mm": round(1000 * s["marker_error_max_m"], 2),
                              "frames_per_second": round(s["frames_per_second"], 1)}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
