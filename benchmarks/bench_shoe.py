"""Cost of shoe–floor contact: wall seconds per simulated second with the measured GRF applied vs predicted by the
shoe (drake_limb/contact/shoe.py), the same scenario and window otherwise.

    python benchmarks/bench_shoe.py                       # subject01, the whole cycle
    python benchmarks/bench_shoe.py --trial ps_ss1        # PS ss1
    python benchmarks/bench_shoe.py --end 1.0 --repeats 2
    python benchmarks/bench_shoe.py --knee --out results/knee_grf   # contact knee: applied vs predicted GRF

``bench_shoe`` (keyword-only, returns a dict) runs ``simulate`` on the shoe scenario twice per repeat: once with
``ground.mode: applied`` (the measured GRF on the foot; the shoe bodies are not built) and once with
``ground.mode: contact``; both use the shoe scenario's gains, so only the ground differs. Wall time is the
simulation loop's (``SimulationLog.wall_time``: diagram build excluded).

``knee_comparison`` (``--knee``) runs the contact-knee + shoe scenario (diagrams/gait_ps_ss1_contact_shoe.yaml)
once per ground mode and compares the medial/lateral/total tibiofemoral force of each with the measured eTibia
curves (``drake_limb.simulation.knee_loads``), the predicted GRF with the measured one, and with ``--out`` writes
``knee_grf_comparison.png`` (both runs' knee forces and vertical GRF against the measured curves) and the numbers
as ``knee_grf_comparison.json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = {"subject01": REPO / "diagrams/gait_subject01_shoe.yaml", "ps_ss1": REPO / "diagrams/gait_ps_ss1_shoe.yaml",
             "ps_ss1_contact": REPO / "diagrams/gait_ps_ss1_contact_shoe.yaml"}


def bench_shoe(*, trial: str = "subject01", end: float | None = None, repeats: int = 1) -> dict:
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate

    out = {"scenario": str(SCENARIOS[trial].relative_to(REPO)), "end": end}
    for mode in ("applied", "contact"):
        runs = []
        for _ in range(repeats):
            log = simulate(load_scenario(SCENARIOS[trial], {"ground.mode": mode}), end=end)
            runs.append(log.wall_time / float(log.time[-1] - log.time[0]))
        out[f"wall_s_per_simulated_s_{mode}"] = statistics.median(runs)
        out[f"runs_{mode}"] = runs
    out["contact_cost_s_per_simulated_s"] = out["wall_s_per_simulated_s_contact"] - out["wall_s_per_simulated_s_applied"]
    out["ratio"] = out["wall_s_per_simulated_s_contact"] / out["wall_s_per_simulated_s_applied"]
    return out


def knee_comparison(*, scenario: Path = SCENARIOS["ps_ss1_contact"], out: Path | None = None) -> dict:
    """Knee contact forces vs eTibia with the measured GRF applied and with the GRF predicted by the shoe."""
    from drake_limb.diagrams import load_model_and_trial
    from drake_limb.plant.limb_plant import ContinuousLimbPlant
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.knee_loads import compare_with_measured, read_measured_knee_forces, tibiofemoral_loads
    from drake_limb.simulation.simulate import simulate
    from drake_limb.simulation.validation import compare_ground_reaction

    result, runs = {"scenario": str(Path(scenario).resolve().relative_to(REPO))}, {}
    for mode in ("applied", "contact"):
        sc = load_scenario(scenario, {"ground.mode": mode})
        log = simulate(sc)
        model, _ = load_model_and_trial(sc)
        limb = ContinuousLimbPlant(model)
        loads = tibiofemoral_loads(limb, log)
        measured = read_measured_knee_forces(sc.path("validation.knee_forces"), sc.get("validation.knee_forces_trial"))
        bw = log.body_weight
        r = {"knee_forces_vs_measured": compare_with_measured(log.time, loads, measured, bw),
             "tracking_rmse_deg": log.summary()["tracking_rmse_deg"], "wall_time_s": log.wall_time}
        if log.ground:
            r["ground_reaction_vs_measured"] = compare_ground_reaction(log.time, log.ground["total"], log.grf, bw)
        result[mode] = r
        runs[mode] = (log, loads, measured)
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "knee_grf_comparison.json").write_text(json.dumps(result, indent=2))
        _plot_knee_comparison(runs, out / "knee_grf_comparison.png")
    return result


def _plot_knee_comparison(runs: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 4, figsize=(14, 3.4))
    for mode, color in (("applied", "C0"), ("contact", "C3")):
        log, loads, measured = runs[mode]
        bw = log.body_weight
        pct = 100 * (log.time - log.time[0]) / (log.time[-1] - log.time[0])
        label = "GRF applied" if mode == "applied" else "GRF predicted (shoe)"
        for ax, name in zip(axes[:3], ("medial", "lateral", "total")):
            ax.plot(pct, loads[name] / bw, color, lw=1.2, label=label)
        axes[3].plot(pct, (np.nan_to_num(log.ground["total"][:, 1]) if mode == "contact" else log.grf[:, 1]) / bw,
                     color, lw=1.2, label=label if mode == "contact" else "measured (applied)")
    log, _, measured = runs["applied"]
    for ax, name in zip(axes[:3], ("medial", "lateral", "total")):
        ax.plot(np.linspace(0, 100, len(measured[name])), measured[name] / log.body_weight, "k--", lw=1.2,
                label="eTibia")
        ax.set_title(f"{name} tibiofemoral", fontsize=9)
    axes[3].set_title("vertical GRF", fontsize=9)
    for ax in axes:
        ax.set_xlabel("% of gait cycle")
    axes[0].set_ylabel("force [BW]")
    axes[0].legend(fontsize=7)
    axes[3].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trial", choices=sorted(SCENARIOS), default="subject01")
    parser.add_argument("--end", type=float, default=None)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--knee", action="store_true", help="contact knee: knee forces with applied vs predicted GRF")
    parser.add_argument("--out", type=Path, default=None, help="--knee: folder for the plot and the numbers")
    args = parser.parse_args(argv)
    warnings.filterwarnings("ignore", category=UserWarning)
    if args.knee:
        print(json.dumps(knee_comparison(out=args.out), indent=2))
        return 0
    print(json.dumps(bench_shoe(trial=args.trial, end=args.end, repeats=args.repeats), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
