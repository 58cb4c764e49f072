"""Strategies A–D on Grand Challenge patient PS, trial ss1 (left leg), with the contact knee: tracking, activation
vs processed EMG, and the tibiofemoral force against the measured eTibia curve (issue 5's must-show).

    python benchmarks/strategies_knee_ps.py --out results/strategies_knee_ps      (≈ 6–10 min on 2 cores)

Runs the four contact-knee scenarios one after the other (each into OUT/<strategy>/, the ordinary run results),
then writes OUT/table.md (per strategy: tracking RMSE hip/knee/ankle, median Pearson ρ of activation vs the
processed EMG, medial/lateral/total RMSE [BW] vs eTibia, ρ², predicted and measured peak total force) and
OUT/knee_total_force.png (total TF force of every strategy against eTibia over the cycle).

Strategy C is a swing-phase study (0.792–1.05 s): it is compared with that window of the measured cycle (the
101 eTibia samples placed on the full trial's window, the run's force interpolated at those in its window).
D's "tracking" error is the PD error of its prescribed hip/knee/ankle. A scenario that fails (diverges, bad
input) is listed with its error instead of numbers.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np

from drake_limb.cli import run
from drake_limb.errors import DrakeLimbError
from drake_limb.scenario import load_scenario
from drake_limb.simulation.knee_loads import read_measured_knee_forces
from drake_limb.simulation.metrics import pearson, rmse
from drake_limb.simulation.validation import compare_activations_with_emg

ROOT = Path(__file__).resolve().parents[1]
STRATEGIES = {
    "A": ROOT / "diagrams/gait_ps_ss1_contact.yaml",
    "B": ROOT / "diagrams/gait_ps_ss1_contact_b.yaml",
    "C": ROOT / "diagrams/swing_ps_ss1_contact_c.yaml",
    "D": ROOT / "diagrams/gait_ps_ss1_contact_d.yaml",
    # D with the EMG gains calibrated against minimum-effort SO on the first half (strategy_d_normalization.py), and
    # D's step 2 without EMG: minimum-effort SO, passive fibre force excluded (knee_accuracy_ps.py's selection)
    "D_calibrated": ROOT / "diagrams/gait_ps_ss1_contact_d_calibrated.yaml",
    "SO_nopassive": ROOT / "diagrams/gait_ps_ss1_contact_so_nopassive.yaml",
}
# EMG for the activation comparison of every strategy (A's scenario has no validation.emg of its own).
EMG = ROOT / "diagrams/gait_ps_ss1_contact_b.yaml"
COMPONENTS = ("medial", "lateral", "total")


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    data = np.array([[float(x) for x in row.split(",")] for row in lines[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def compare_in_window(time, predicted: dict, measured: dict, cycle: tuple[float, float], body_weight: float) -> dict:
    """Per component: RMSE [N, BW], Pearson ρ², peaks, against the measured samples (placed evenly on ``cycle``)
    that fall inside the run's window; the prediction linearly interpolated at their times."""
    out = {}
    for name, m in measured.items():
        t_m = np.linspace(cycle[0], cycle[1], len(m))
        inside = (t_m >= time[0] - 1e-9) & (t_m <= time[-1] + 1e-9)
        p = np.interp(t_m[inside], time, predicted[name])
        mm = m[inside]
        out[name] = {"rmse_N": rmse(p, mm), "rmse_BW": rmse(p, mm) / body_weight,
                     "pearson_rho2": pearson(p, mm) ** 2, "peak_N": float(p.max()),
                     "measured_peak_N": float(mm.max()), "samples": int(inside.sum())}
    return out


def compare_strategies(*, out, strategies: dict | None = None, end: float | None = None) -> dict:
    """Run each strategy's scenario into ``out``/<key>/ and collect the comparison rows; write table.md and the
    plot. ``end`` stops every run early (a quick check; the knee comparison then covers only that window)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    strategies = strategies or STRATEGIES
    emg = load_scenario(EMG)
    measured = read_measured_knee_forces(emg.path("validation.knee_forces"), emg.get("validation.knee_forces_trial"))
    rows, curves, cycle = {}, {}, None
    for key, path in strategies.items():
        folder = out / key
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                summary = run(str(path), str(folder), end=end, quiet=True)
        except DrakeLimbError as exc:
            rows[key] = {"scenario": Path(path).stem, "error": str(exc).splitlines()[0]}
            print(f"{key}: FAILED: {rows[key]['error']}")
            continue
        knee = _read_csv(folder / "knee_contact.csv")
        acts = _read_csv(folder / "activations.csv")
        muscles = [c for c in acts if c != "time"]
        rho = compare_activations_with_emg(acts["time"], muscles, np.stack([acts[m] for m in muscles], axis=1),
                                           emg.path("validation.emg"), emg.get("validation.emg_map"),
                                           time_offset=emg.number("validation.emg_time_offset"))
        rows[key] = {"scenario": summary["scenario"], "tracking_rmse_deg": summary["tracking_rmse_deg"],
                     "median_rho_activation_emg": rho["median_pearson_rho"], "body_weight_N": summary["body_weight_N"],
                     "window_s": summary["window_s"], "wall_s_per_simulated_s": summary["wall_s_per_simulated_s"],
                     "peak_total_BW": summary["knee_contact"]["peak_total_BW"]}
        curves[key] = (knee["time"], {c: knee[f"{c}_N"] for c in COMPONENTS})
        if "knee_forces_vs_measured" in summary and "skipped" not in summary["knee_forces_vs_measured"]:
            cycle = tuple(summary["window_s"])  # a whole-cycle run gives the measured curve's time base
        print(f"{key}: {summary['scenario']} done ({summary['wall_time_s']:.0f} s wall)")
    if cycle is None:  # no whole-cycle run: the trial's window from A's scenario
        from drake_limb.diagrams import load_model_and_trial

        _, trial = load_model_and_trial(load_scenario(strategies.get("A", STRATEGIES["A"])))
        cycle = (trial.start, trial.end)
    for key, (time, loads) in curves.items():
        rows[key]["knee_vs_etibia"] = compare_in_window(time, loads, measured, cycle, rows[key]["body_weight_N"])
    (out / "results.json").write_text(json.dumps(rows, indent=2))
    (out / "table.md").write_text(markdown_table(rows))
    plot_total_force(curves, measured, cycle, rows, out / "knee_total_force.png")
    return rows


def markdown_table(rows: dict) -> str:
    lines = ["| strategy (scenario) | RMSE hip / knee / ankle [deg] | median ρ act–EMG | TF RMSE medial / lateral / "
             "total [BW] | ρ² medial / lateral / total | peak total [BW] pred / meas | wall s / sim s |",
             "|---|---|---|---|---|---|---|"]
    for key, r in rows.items():
        if "error" in r:
            lines.append(f"| {key} ({r['scenario']}) | failed: {r['error']} | | | | | |")
            continue
        k = r["knee_vs_etibia"]
        bw = r["body_weight_N"]
        track = " / ".join(f"{v:.2f}" for v in r["tracking_rmse_deg"].values())
        rho = "" if r["median_rho_activation_emg"] is None else f"{r['median_rho_activation_emg']:.2f}"
        lines.append(
            f"| {key} ({r['scenario']}) | {track} | {rho} | "
            + " / ".join(f"{k[c]['rmse_BW']:.2f}" for c in COMPONENTS) + " | "
            + " / ".join(f"{k[c]['pearson_rho2']:.2f}" for c in COMPONENTS) + " | "
            + f"{k['total']['peak_N'] / bw:.2f} / {k['total']['measured_peak_N'] / bw:.2f} | "
            + f"{r['wall_s_per_simulated_s']:.0f} |")
    return "\n".join(lines) + "\n"


def plot_total_force(curves: dict, measured: dict, cycle, rows: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    span = cycle[1] - cycle[0]
    fig, ax = plt.subplots(figsize=(7, 4))
    bw = next(iter(rows.values())).get("body_weight_N", 1.0)
    ax.plot(np.linspace(0, 100, len(measured["total"])), measured["total"] / bw, "k--", lw=2, label="eTibia")
    for key, (time, loads) in curves.items():
        ax.plot(100 * (time - cycle[0]) / span, loads["total"] / bw, label=f"{key} ({rows[key]['scenario']})")
    ax.set_xlabel("% of the trial's cycle")
    ax.set_ylabel("total tibiofemoral force [BW]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/strategies_knee_ps")
    parser.add_argument("--only", default=None, help="comma-separated keys (default all)")
    parser.add_argument("--end", type=float, default=None, help="stop every run at this trial time [s]")
    args = parser.parse_args(argv)
    keys = args.only.split(",") if args.only else list(STRATEGIES)
    compare_strategies(out=args.out, strategies={k: STRATEGIES[k] for k in keys}, end=args.end)
    print((Path(args.out) / "table.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
