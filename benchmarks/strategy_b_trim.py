"""Strategy B's trim variants (issue #5): tracking, median ρ activation–EMG, TF RMSE vs eTibia, peak forces, chatter.

    python benchmarks/strategy_b_trim.py SCENARIO.yaml [key=value ...] [--end T] [--json OUT]

Overrides are scenario fields, values parsed as YAML, e.g. ``controller.trim.integration=implicit
controller.trim.stiffness=1e9 simulation.log_period=0.001``. "chatter": RMS of the second difference of each
muscle's force between log samples (≈ 0 for a smooth force), the worst muscle and the worst quadriceps.
"""
import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from strategies_knee_ps import compare_in_window  # noqa: E402

from drake_limb.scenario import load_scenario  # noqa: E402
from drake_limb.simulation.simulate import simulate  # noqa: E402
from drake_limb.simulation.validation import compare_activations_with_emg  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("overrides", nargs="*")
    ap.add_argument("--end", type=float)
    ap.add_argument("--json")
    a = ap.parse_args()

    def parse(v):
        try:
            return float(v) if "e" in v.lower() and not v.isalpha() else yaml.safe_load(v)
        except ValueError:
            return yaml.safe_load(v)
    ov = {k: parse(v) for k, v in (o.split("=", 1) for o in a.overrides)}
    if a.end is not None:
        ov["trial.end"] = a.end
    sc = load_scenario(a.scenario, ov)
    t0 = time.time()
    row = {"scenario": Path(a.scenario).stem, "overrides": ov}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            log = simulate(sc)
    except Exception as exc:  # noqa: BLE001
        row["error"] = str(exc).splitlines()[0][:300]
        row["wall_s"] = time.time() - t0
        print(json.dumps(row, indent=1))
        return
    row["wall_s"] = time.time() - t0
    row["sim_window_s"] = [float(log.time[0]), float(log.time[-1])]
    row["tracking_rmse_deg"] = {k: round(v, 3) for k, v in log.tracking_rmse_deg().items()}
    rho = compare_activations_with_emg(log.time, log.muscles, log.activation, sc.path("validation.emg"),
                                       sc.get("validation.emg_map"), time_offset=sc.number("validation.emg_time_offset"))
    row["median_rho"] = rho["median_pearson_rho"]
    peak = log.tendon_force.max(axis=0)
    order = np.argsort(peak)[::-1][:5]
    row["peak_muscle_N"] = {log.muscles[i]: round(float(peak[i])) for i in order}
    # chatter: RMS of the second difference of each muscle's force at the log period (a smooth force has ~0)
    d2 = np.sqrt(np.mean(np.diff(log.tendon_force, 2, axis=0) ** 2, axis=0))
    quad = [i for i, m in enumerate(log.muscles) if m.startswith(("vas", "recfem"))]
    row["chatter_rms_d2F_N"] = {"max": round(float(d2.max()), 1), "argmax": log.muscles[int(d2.argmax())],
                                "quadriceps_max": round(float(d2[quad].max()), 1) if quad else None}
    if log.knee and sc.get("validation.knee_forces") is not None:
        from drake_limb.diagrams import load_model_and_trial
        from drake_limb.plant.limb_plant import ContinuousLimbPlant
        from drake_limb.simulation.knee_loads import read_measured_knee_forces, tibiofemoral_loads
        model, trial = load_model_and_trial(load_scenario(a.scenario))
        limb = ContinuousLimbPlant(model)
        loads = tibiofemoral_loads(limb, log)
        meas = read_measured_knee_forces(sc.path("validation.knee_forces"), sc.get("validation.knee_forces_trial"))
        cmp = compare_in_window(log.time, {c: loads[c] for c in ("medial", "lateral", "total")}, meas,
                                (trial.start, trial.end), log.body_weight)
        row["tf_rmse_BW"] = {c: round(v["rmse_BW"], 3) for c, v in cmp.items()}
        row["tf_rho2"] = {c: round(v["pearson_rho2"], 3) for c, v in cmp.items()}
        row["tf_peak_total_BW"] = [round(cmp["total"]["peak_N"] / log.body_weight, 2),
                                   round(cmp["total"]["measured_peak_N"] / log.body_weight, 2)]
        row["tf_samples"] = cmp["total"]["samples"]
    print(json.dumps(row, indent=1))
    if a.json:
        Path(a.json).write_text(json.dumps(row, indent=1))


if __name__ == "__main__":
    main()
