"""Strategy D on PS ss1: EMG normalized to the trial's peak vs per-channel gains calibrated against a
minimum-effort static optimization (issue 5; drake_limb/emg/calibration.py).

    python benchmarks/strategy_d_normalization.py --out results/strategy_d_normalization    (≈ 3–5 min, 2 cores)

Step 1 on the hinge knee (diagrams/gait_ps_ss1_d*.yaml): SO reserve RMS per coordinate on the calibration window,
the held-out rest and the whole trial; peak muscle forces; the calibrated gains and the fit of the scaled EMG to
the minimum-effort SO on the calibration and held-out frames. Step 2 on the contact knee
(diagrams/gait_ps_ss1_contact_d*.yaml, one run after the other): reserves and the tibiofemoral force vs eTibia
(medial/lateral/total RMSE [BW], ρ², peaks) over the whole cycle and separately on the calibration and held-out
parts of the cycle. The eTibia curve plays no part in the calibration. Writes OUT/table.md and OUT/results.json.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from strategies_knee_ps import COMPONENTS, _read_csv, compare_in_window  # noqa: E402

from drake_limb.cli import run  # noqa: E402
from drake_limb.scenario import load_scenario  # noqa: E402
from drake_limb.simulation.emg_assisted_so import run_emg_assisted_so  # noqa: E402
from drake_limb.simulation.knee_loads import read_measured_knee_forces  # noqa: E402

HINGE = {"trial_peak": ROOT / "diagrams/gait_ps_ss1_d.yaml", "calibrated": ROOT / "diagrams/gait_ps_ss1_d_calibrated.yaml"}
CONTACT = {"trial_peak": ROOT / "diagrams/gait_ps_ss1_contact_d.yaml",
           "calibrated": ROOT / "diagrams/gait_ps_ss1_contact_d_calibrated.yaml"}


def _rms(x, mask):
    return [float(v) for v in np.sqrt(np.mean(x[mask] ** 2, axis=0))] if mask.any() else None


def _parts(time, window):
    cal = (time >= window[0] - 1e-9) & (time <= window[1] + 1e-9)
    return {"calibration": cal, "held_out": ~cal, "whole": np.ones_like(cal)}


def step1(window) -> dict:
    out = {}
    for key, path in HINGE.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            log = run_emg_assisted_so(load_scenario(path))
        info = log.extra["static_optimization"]
        row = {"reserve_rms_Nm": {p: _rms(log.reserve_moment, m) for p, m in _parts(log.time, window).items()},
               "peak_force_N": {m: float(f) for m, f in zip(log.muscles, log.tendon_force.max(axis=0))},
               "sum_peak_force_N": float(log.tendon_force.max(axis=0).sum()), "coordinates": list(log.tracked)}
        if "emg_calibration" in info:
            row["gains"] = info["emg_calibration"]["gains"]
        out[key] = row
    return out


def step2(window, out_dir: Path) -> dict:
    ref = load_scenario(CONTACT["trial_peak"])
    measured = read_measured_knee_forces(ref.path("validation.knee_forces"), ref.get("validation.knee_forces_trial"))
    rows = {}
    for key, path in CONTACT.items():
        folder = out_dir / f"contact_{key}"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            summary = run(str(path), str(folder), quiet=True)
        knee = _read_csv(folder / "knee_contact.csv")
        jm = _read_csv(folder / "joint_moments.csv")
        forces = _read_csv(folder / "muscle_forces.csv")
        t = knee["time"]
        cycle = tuple(summary["window_s"])
        reserves = np.column_stack([jm[c] for c in jm if c.endswith("_reserve")])
        loads = {c: knee[f"{c}_N"] for c in COMPONENTS}
        row = {"reserve_rms_Nm": {p: _rms(reserves, m) for p, m in _parts(jm["time"], window).items()},
               "peak_force_N": {m: float(np.max(v)) for m, v in forces.items() if m != "time"},
               "body_weight_N": summary["body_weight_N"], "wall_time_s": summary["wall_time_s"], "knee": {}}
        for part, mask in _parts(t, window).items():
            row["knee"][part] = compare_in_window(t[mask], {c: v[mask] for c, v in loads.items()}, measured, cycle,
                                                  summary["body_weight_N"])
        rows[key] = row
        print(f"contact {key}: done ({summary['wall_time_s']:.0f} s wall)", flush=True)
    return rows


def table(s1: dict, s2: dict, window) -> str:
    f = lambda v: " / ".join(f"{x:.1f}" for x in v) if v else "–"  # noqa: E731
    lines = [f"Calibration window {window[0]:g}–{window[1]:g} s (held out: the rest of the trial).", "",
             "| knee | normalization | SO reserve RMS hip / knee / ankle [N·m]: calibration · held-out · whole | "
             "Σ peak muscle force [N] |", "|---|---|---|---|"]
    for knee, rows in (("hinge (step 1)", s1), ("contact (step 2)", s2)):
        for key, r in rows.items():
            res = r["reserve_rms_Nm"]
            total = sum(v for m, v in r["peak_force_N"].items())
            lines.append(f"| {knee} | {key} | {f(res['calibration'])} · {f(res['held_out'])} · {f(res['whole'])} "
                         f"| {total:.0f} |")
    lines += ["", "| contact knee | part | TF RMSE medial / lateral / total [BW] | ρ² medial / lateral / total | "
              "peak total [BW] pred / meas |", "|---|---|---|---|---|"]
    for key, r in s2.items():
        bw = r["body_weight_N"]
        for part, k in r["knee"].items():
            lines.append(f"| {key} | {part} | " + " / ".join(f"{k[c]['rmse_BW']:.2f}" for c in COMPONENTS) + " | "
                         + " / ".join(f"{k[c]['pearson_rho2']:.2f}" for c in COMPONENTS) + " | "
                         + f"{k['total']['peak_N'] / bw:.2f} / {k['total']['measured_peak_N'] / bw:.2f} |")
    if "gains" in s1.get("calibrated", {}):
        lines += ["", "Calibrated gains (hinge step 1; channel maximum = trial peak / gain): "
                  + ", ".join(f"{c} {g:.3f}" for c, g in s1["calibrated"]["gains"].items())]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results/strategy_d_normalization"))
    ap.add_argument("--skip-contact", action="store_true", help="step 1 (hinge) only")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    window = load_scenario(HINGE["calibrated"]).get("controller.emg.calibration_window")
    s1 = step1(window)
    s2 = {} if args.skip_contact else step2(window, out)
    (out / "results.json").write_text(json.dumps({"window_s": window, "hinge": s1, "contact": s2}, indent=2))
    text = table(s1, s2, window)
    (out / "table.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
