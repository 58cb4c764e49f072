"""``drake-limb ik TRIAL.trc --model LIMB.yaml --out DIR [--static STATIC.trc --mass KG]``.

Without ``--static``: IK of the trial on the model as it is, with ``--markers`` (default
``models/markers/subject01_gait2392.yaml``). With ``--static``: the model's ``.osim`` is first scaled to the subject
from the static trial (markers: ``--markers``, default the right-limb + pelvis markers of the model's own
``<MarkerSet>``; for the generic gait2392, which has none, ``models/markers/gait2392_generic.yaml``), written to ``DIR/model/`` (``scaled.osim`` + ``limb.yaml``), the markers scaled alike and then placed on the static trial
in its pose (OpenSim's MarkerPlacer, ``scaling.place_markers``; ``DIR/model/markers.yaml``; ``--no-placement`` skips
it), and IK runs on the scaled model with them. With ``--both-legs`` the IK runs on the pelvis and both legs of the model's ``.osim``
(markers on the other leg under OpenSim's body names, e.g. ``models/markers/subject01_gait2392_both_legs.yaml``).
Gaps (empty fields or 0,0,0) are left out of their frames' fits and counted; markers never seen are listed. Writes ``DIR/ik.mot`` (degrees; usable as a scenario's ``trial.coordinates``),
``DIR/ik_residuals.csv`` (per-frame marker residual RMS / max [m], markers used) and ``DIR/ik_summary.json``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from drake_limb.errors import InputError
from drake_limb.kinematics.markers import MARKER_DIR, Marker, MarkerSet, load_marker_set


def add_ik_parser(sub) -> None:
    p = sub.add_parser("ik", help="marker-based inverse kinematics of a .trc trial (optionally scaling first)")
    p.add_argument("trial", help="marker trajectories (.trc)")
    p.add_argument("--model", required=True, help="limb model file (limb.yaml)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--markers", default=None, help="marker-set YAML (see models/markers/)")
    p.add_argument("--static", default=None, help="static trial (.trc) to scale the model from first")
    p.add_argument("--mass", type=float, default=None, help="subject mass [kg] for scaling (default: the model's)")
    p.add_argument("--lock", action="append", default=[], metavar="COORD=VALUE",
                   help="hold a coordinate fixed (degrees for rotations, m for translations); repeatable")
    p.add_argument("--no-placement", action="store_true",
                   help="with --static: only scale (marker locations scaled with their bodies), do not place the "
                        "markers on the static trial")
    p.add_argument("--both-legs", action="store_true",
                   help="solve on the pelvis and both legs of the model's .osim (the other leg's markers inform the "
                        "pelvis pose through its hip); ik.mot then also holds the other leg's coordinates")


def _locks(specs, description) -> dict:
    out = {}
    for spec in specs:
        if "=" not in spec:
            raise InputError(f"--lock {spec!r} must be COORD=VALUE")
        name, value = spec.split("=", 1)
        coord = description.coordinate(name.strip())
        try:
            v = float(value)
        except ValueError:
            raise InputError(f"--lock {spec!r}: {value!r} is not a number") from None
        out[coord.name] = np.deg2rad(v) if coord.is_rotation else v
    return out


def run_ik(trial, model_path, out, *, markers=None, static=None, mass=None, lock=(), both_legs=False,
           place=True, quiet=False) -> dict:
    from drake_limb.io.storage import write_csv
    from drake_limb.kinematics.ik import both_legs as _both_legs, make_ik, make_osim_ik
    from drake_limb.kinematics.trc import read_trc
    from drake_limb.model.limb_model import load_limb_model

    out = Path(out)
    data = read_trc(trial)
    model = load_limb_model(model_path)
    summary = {"trial": str(trial), "model": str(model_path)}
    if static is not None:
        from drake_limb.kinematics.scaling import scale_from_static
        import yaml

        spec = yaml.safe_load(Path(model_path).read_text())
        osim = Path(model_path).parent / spec["osim"]
        if markers is None:
            from drake_limb.kinematics.markers import _right_or_pelvis, read_osim_markers

            try:  # the markers placed on the model being scaled
                ms = read_osim_markers(osim, spec["bodies"], include=_right_or_pelvis)
            except InputError:
                raise InputError(f"{osim.name} has no marker set; give the markers on it with --markers "
                                 "(e.g. models/markers/gait2392_generic.yaml for the generic gait2392)") from None
        else:
            ms = load_marker_set(markers)
        res = scale_from_static(osim, ms, read_trc(static), float(mass or model.mass), out / "model",
                                limb_template=model_path, name="scaled")
        f = {b.name: res.factors.get({"talus": "foot", "calcn": "foot", "toes": "foot"}.get(b.name, b.name), 1.0)
             for b in model.description.bodies}
        ms = MarkerSet(tuple(Marker(m.name, m.body, tuple(np.asarray(m.location) * f.get(m.body, 1.0)), m.weight,
                                    m.fixed) for m in ms.markers), f"{ms.source} scaled")
        model = load_limb_model(res.limb_yaml)
        summary["scale_factors"] = res.factors
        summary["scaled_model"] = str(res.limb_yaml)
        if place:
            from drake_limb.kinematics.markers import write_marker_set
            from drake_limb.kinematics.scaling import place_markers

            static_data = read_trc(static)
            pl = place_markers(res.osim, MarkerSet(tuple(m for m in ms.markers if m.name in static_data.markers),
                                                   ms.source),
                               static_data, locked=_locks(lock, model.description), body_map=spec["bodies"])
            placed = {m.name: m for m in pl.markers.markers}
            ms = MarkerSet(tuple(placed.get(m.name, m) for m in ms.markers), pl.markers.source)
            write_marker_set(out / "model" / "markers.yaml", ms, comment="Markers placed on the static trial by "
                             "drake_limb.kinematics.scaling.place_markers (drake-limb ik --static).")
            summary["placement"] = {"static_rms_before_m": pl.rms_before, "static_max_before_m": pl.max_before,
                                    "moved_m": pl.moved, "markers": str(out / "model" / "markers.yaml")}
    else:
        ms = load_marker_set(markers or MARKER_DIR / "subject01_gait2392.yaml")
    absent = [n for n in ms.names if n not in data.markers]
    ms = MarkerSet(tuple(m for m in ms.markers if m.name in data.markers), ms.source)
    if both_legs:
        import yaml

        limb_yaml = Path(summary.get("scaled_model", model_path))
        spec = yaml.safe_load(limb_yaml.read_text())
        from drake_limb.io.osim import read_osim

        desc = read_osim(limb_yaml.parent / spec["osim"], body_map=_both_legs(spec["bodies"]), muscles=[])
        ik = make_osim_ik(desc, ms, locked=_locks(lock, desc), coupled_reference=model.coupled_reference)
    else:
        ik = make_ik(model, ms, locked=_locks(lock, model.description))
    result = ik.solve(data)
    n_frames = len(result.time)
    never = [k for k, v in result.missing.items() if v == n_frames]
    partial = {k: v for k, v in result.missing.items() if 0 < v < n_frames}
    out.mkdir(parents=True, exist_ok=True)
    result.write_mot(out / "ik.mot", name=Path(trial).stem + "_ik")
    write_csv(out / "ik_residuals.csv", result.time, {"marker_rms_m": result.residual_rms,
                                                       "marker_max_m": result.residual_max,
                                                       "markers_used": result.markers_used.astype(float)})
    summary.update(result.summary(), markers_not_in_trial=absent, markers_never_seen=never, both_legs=both_legs)
    (out / "ik_summary.json").write_text(json.dumps(summary, indent=2))
    if not quiet:
        print(f"{Path(trial).name}: {len(result.time)} frames in {result.wall_time:.2f} s "
              f"({summary['frames_per_second']:.0f} frames/s); marker residual RMS mean "
              f"{1000 * summary['marker_rms_mean_m']:.1f} mm, max {1000 * summary['marker_error_max_m']:.1f} mm")
        if absent:
            print(f"markers of the set not in the trial (not used): {', '.join(absent)}")
        if never:
            print(f"markers never seen in the trial (gaps in all {n_frames} frames; not used): {', '.join(never)}")
        if partial:
            print("gaps (frames missing, left out of those frames' fits): "
                  + ", ".join(f"{k} {v}/{n_frames}" for k, v in partial.items()))
        print(f"coordinates written to {out / 'ik.mot'}")
    return summary


def ik_command(args) -> int:
    run_ik(args.trial, args.model, args.out, markers=args.markers, static=args.static, mass=args.mass,
           lock=args.lock, both_legs=args.both_legs, place=not args.no_placement)
    return 0


def add_grf_parser(sub) -> None:
    p = sub.add_parser("grf", help="ground reaction forces of a c3d's force plates as an OpenSim .mot GRF table")
    p.add_argument("trial", help="c3d file with FORCE_PLATFORM parameters")
    p.add_argument("--out", required=True, help="output .mot (columns {i}_ground_force_v/p{x,y,z}, "
                                                "{i}_ground_torque_{x,y,z})")
    p.add_argument("--trc", default=None,
                   help="a .trc exported from this c3d: its time base (OrigDataStartFrame) and frame (rotation fitted "
                        "to its markers) are used, and the table covers its frames")
    p.add_argument("--rotation", default=None,
                   help="lab -> model rotation, successive lab-axis rotations in degrees, e.g. 'x=-90' (Z-up lab) or "
                        "'x=-90,y=180' (default: from --trc, else 'x=-90')")
    p.add_argument("--lowpass", type=float, default=None, help="zero-lag low-pass cutoff [Hz] (default: none)")
    p.add_argument("--threshold", type=float, default=20.0, help="unloaded below this normal force [N] (default 20)")
    p.add_argument("--time-offset", type=float, default=None,
                   help="seconds subtracted from c3d time (t = 0 at c3d frame 1); default: from --trc, else 0")
    p.add_argument("--start", type=float, default=None, help="first time kept [s] (after the offset)")
    p.add_argument("--end", type=float, default=None, help="last time kept [s] (after the offset)")


def run_grf(trial, out, *, trc=None, rotation=None, lowpass=None, threshold=20.0, time_offset=None, start=None,
            end=None, quiet=False) -> dict:
    """``drake-limb grf``: read the plates (``force_plates.read_force_plates``), write the .mot; returns a summary."""
    from drake_limb.kinematics.force_plates import align_to_trc, read_force_plates, write_grf_mot

    summary = {"trial": str(trial)}
    if trc is not None:
        from drake_limb.kinematics.trc import read_trc

        a = align_to_trc(trial, read_trc(trc))
        summary.update(trc=str(trc), trc_fit_residual_mm=1000 * a.residual_rms, trc_markers=a.markers)
        if time_offset is None:
            time_offset = a.time_offset
        if rotation is None:
            rotation = a.rotation
        start = a.window[0] if start is None else start
        end = a.window[1] if end is None else end
    data = read_force_plates(trial, threshold=threshold, lowpass_hz=lowpass, time_offset=time_offset or 0.0,
                             rotation="x=-90" if rotation is None else rotation, start=start, end=end)
    write_grf_mot(out, data)
    summary.update(out=str(out), rotation=np.asarray(data.rotation).tolist(), time_offset_s=time_offset or 0.0,
                   start_s=float(data.time[0]), end_s=float(data.time[-1]), rate_hz=data.rate, lowpass_hz=lowpass,
                   threshold_N=threshold,
                   plates={p.number: {"type": p.type, "channels": list(p.channels),
                                      "loaded_samples": int(p.loaded.sum()),
                                      "peak_vertical_N": float(p.force[:, 1].max())} for p in data.plates})
    if not quiet:
        print(f"{Path(trial).name}: {len(data.plates)} plates, {len(data.time)} samples at {data.rate:g} Hz, "
              f"{data.time[0]:.4f}-{data.time[-1]:.4f} s" + (f" (time base and frame of {Path(trc).name}, marker "
                                                            f"fit {summary['trc_fit_residual_mm']:.3f} mm)" if trc else ""))
        for n, p in summary["plates"].items():
            print(f"  plate {n} (type {p['type']}): loaded in {p['loaded_samples']} samples, peak vertical "
                  f"{p['peak_vertical_N']:.0f} N")
        print(f"GRF written to {out} (trial.grf_columns: {{force: 1_ground_force_v, point: 1_ground_force_p, "
              "torque: 1_ground_torque_} for plate 1)")
    return summary


def grf_command(args) -> int:
    run_grf(args.trial, args.out, trc=args.trc, rotation=args.rotation, lowpass=args.lowpass,
            threshold=args.threshold, time_offset=args.time_offset, start=args.start, end=args.end)
    return 0
