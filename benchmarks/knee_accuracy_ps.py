"""Knee accuracy on Grand Challenge patient PS, trial ss1 (issue #3): which physiologically motivated controller
choices bring the contact knee's predicted tibiofemoral force closer to the measured eTibia curve.

    PYTHONPATH=/work/main python benchmarks/knee_accuracy_ps.py --out results/knee_accuracy_ps --jobs 2
    (14 contact-knee runs of the whole cycle, 1–6 min each on 2 shared cores: ≈ 20–45 min; ``--only KEY,...`` for a
    subset, e.g. ``--only SO_nopassive_lb001,SO_nopassive_lb001_allknee``)

Runs every configuration of ``CONFIGS`` (a scenario file plus dotted-field overrides, written whole with absolute
paths to OUT/scenarios/<key>.yaml) one after the other (``--jobs N``: N at a time) into OUT/<key>/ (``drake-limb
run``'s folder, incl. its knee_forces.png), then compares the total, medial and lateral force with eTibia on the
101 time-normalized samples (as ``validation.knee_forces`` in summary.json) over three parts of the cycle:

* ``selection``: samples 0–50 (the first half, 0–50 % of the cycle), the only part used to choose a configuration;
* ``held_out``: samples 51–100 (the second half), never used for a choice;
* ``whole``: all 101 samples (= summary.json's ``knee_forces_vs_measured``).

Writes OUT/table.md (per configuration and part: medial / lateral / total RMSE [N] and [BW], Pearson ρ², R², peak
total predicted vs measured; wall time of the simulation (summary.json) and of the whole run incl. the diagram's
static optimization), OUT/results.json and OUT/knee_accuracy.png (medial / lateral / total of
every configuration against eTibia). ``--reuse`` skips configurations whose OUT/<key>/summary.json exists for the
same scenario text; ``--only A,SO`` runs a subset. Nothing in any configuration is fitted to eTibia: the choices
are stated in ``CONFIGS`` with their physiological reason, and the selection rule (lowest total RMSE on the first
half) is applied to the table afterwards.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from drake_limb.scenario import PATH_FIELDS, load_scenario  # noqa: E402
from drake_limb.simulation.knee_loads import plot_knee_forces, read_measured_knee_forces  # noqa: E402
from drake_limb.simulation.metrics import pearson, r_squared, rmse, time_normalize  # noqa: E402

D = ROOT / "diagrams"
COMPONENTS = ("medial", "lateral", "total")
# key: (scenario file, overrides, the choice and its reason). Nothing here is fitted to eTibia.
CONFIGS = {
    "A": (D / "gait_ps_ss1_contact.yaml", {},
          "strategy A as published (Navacchia 2019): recruitment around the constant initial hold a(t0), a ≥ 0.02"),
    "A_lb001": (D / "gait_ps_ss1_contact.yaml", {"controller.activation_bounds": [0.01, 1.0]},
                "A with a ≥ 0.01, the GC5 muscles' own minimum_activation (Millard2012EquilibriumMuscle)"),
    "A_so_baseline": (D / "gait_ps_ss1_contact.yaml", {"controller.baseline": "static_optimization"},
                      "A around a time-varying minimum-effort baseline (SO along the reference) instead of a(t0): "
                      "no co-contraction held over from heel strike"),
    "A_lb0": (D / "gait_ps_ss1_contact.yaml", {"controller.activation_bounds": [0.0, 1.0]},
              "A with a ≥ 0 instead of 0.02 (GC5's min_control is -inf, OpenSim SO bounds activations at 0): the "
              "initial hold and the recruitment may switch muscles off"),
    "D_calibrated": (D / "gait_ps_ss1_contact_d_calibrated.yaml", {},
                     "strategy D, EMG ±0.1 bands, gains calibrated to a minimum-effort SO on 0–0.545 s"),
    "SO": (D / "gait_ps_ss1_contact_so.yaml", {},
           "pure static optimization (min Σa², no EMG, a ∈ [0.02, 1]) driving the contact knee (force_driven)"),
    "SO_lb0": (D / "gait_ps_ss1_contact_so.yaml", {"controller.activation_bounds": [0.0, 1.0]},
              "SO with a ≥ 0 (as OpenSim SO / the Grand Challenge SO entries)"),
    "SO_p3": (D / "gait_ps_ss1_contact_so.yaml", {"controller.so.exponent": 3.0},
              "SO with Σa³ (Crowninshield & Brand 1981, muscle endurance)"),
    "SO_nopassive": (D / "gait_ps_ss1_contact_so.yaml", {"controller.so.passive": "exclude"},
                     "SO without the fibers' passive force (as OpenSim 3.x SO, i.e. the Modenese 2021 SO + JR "
                     "pipeline on this model; in vivo passive knee moments in swing are small: Silder 2007, "
                     "Uhlrich 2022)"),
    "SO_nopassive_lb0": (D / "gait_ps_ss1_contact_so.yaml",
                         {"controller.so.passive": "exclude", "controller.activation_bounds": [0.0, 1.0]},
                         "SO_nopassive with a ≥ 0"),
    "SO_nopassive_lb001": (D / "gait_ps_ss1_contact_so_nopassive.yaml", {},
                           "SO_nopassive with a ≥ 0.01 (GC5's minimum_activation); the selected configuration"),
    "D_calibrated_nopassive": (D / "gait_ps_ss1_contact_d_calibrated.yaml", {"controller.so.passive": "exclude"},
                               "D_calibrated without the fibers' passive force (reference SO too)"),
    "SO_nopassive_lb001_allknee": (D / "gait_ps_ss1_contact_so_nopassive_allknee.yaml", {},
                                   "the selected SO_nopassive_lb001 on gc5_ps_left_contact_allknee: + GC5's other "
                                   "knee-crossing muscles gracilis, sartorius, TFL (22 muscles; 'every muscle "
                                   "crossing the knee', as the Modenese 2021 SO + JR on all of GC5's muscles)"),
    "SO_nopassive_lb001_frontal": (D / "gait_ps_ss1_contact_so_nopassive_frontal.yaml", {},
                                   "SO_nopassive_lb001_allknee on gc5_ps_left_contact_frontal: + GC5's hip abductors "
                                   "/ adductors (35 muscles) and hip adduction muscle-driven (its inverse-dynamics "
                                   "moment balanced by the SO's muscles) instead of PD-prescribed"),
    "SO_nopassive_lb001_allknee_swing": (D / "gait_ps_ss1_contact_so_nopassive_allknee.yaml",
                                         {"knee.joint_damping": {"knee_add_l": 60.0}},
                                         "SO_nopassive_lb001_allknee with the knee's frontal (knee_add_l) damping "
                                         "5 -> 60 N m s/rad = 2 sqrt(k I), the loaded frontal mode's critical "
                                         "damping (k ~ 1.7e3 N m/rad, I = 0.52 kg m^2; 5 is 8 % of critical). "
                                         "HELD-OUT-MOTIVATED: found by looking at the terminal-swing event "
                                         "(benchmarks/knee_swing_event.py), in the held-out half"),
    "SO_nopassive_lb001_frontal_swing": (D / "gait_ps_ss1_contact_so_nopassive_frontal.yaml",
                                         {"knee.joint_damping": {"knee_add_l": 60.0}},
                                         "SO_nopassive_lb001_frontal with knee_add_l damping 60 N m s/rad (as "
                                         "SO_nopassive_lb001_allknee_swing; held-out-motivated)"),
    "SO_nopassive_lb001_allknee_resid2": (D / "gait_ps_ss1_contact_so_nopassive_allknee.yaml",
                                          {"controller.so.residual_iterations": 2},
                                          "SO_nopassive_lb001_allknee, rerun twice with the SO's target moments "
                                          "raised by the previous run's PD residual on the tracked coordinates "
                                          "(the contact knee's own flexion moment in the SO; COMAK-like)"),
    "SO_nopassive_lb001_frontal_resid2": (D / "gait_ps_ss1_contact_so_nopassive_frontal.yaml",
                                          {"controller.so.residual_iterations": 2},
                                          "SO_nopassive_lb001_frontal with the same two residual iterations"),
    "SO_nopassive_lb001_allknee_kneeresid2": (D / "gait_ps_ss1_contact_so_nopassive_allknee.yaml",
                                              {"controller.so.residual_iterations": 2,
                                               "controller.so.residual_coordinates": ["knee_angle_l"]},
                                              "as SO_nopassive_lb001_allknee_resid2, the knee flexion residual only "
                                              "(the contact's own flexion moment; the hip's grew when fed back)"),
    "SO_nopassive_lb001_frontal_kneeresid2": (D / "gait_ps_ss1_contact_so_nopassive_frontal.yaml",
                                              {"controller.so.residual_iterations": 2,
                                               "controller.so.residual_coordinates": ["knee_angle_l"]},
                                              "as SO_nopassive_lb001_frontal_resid2, the knee flexion residual only"),
    "SO_residual_knee4": (D / "gait_ps_ss1_contact_so_residual.yaml",
                          {"controller.so.residual_iterations": 4, "controller.so.residual_relaxation": 1.0},
                          "SO_nopassive_lb001_frontal_kneeresid2 with 4 residual iterations (the knee residual levels "
                          "off: 12.1, 5.9, 4.7, 3.2, 2.8 N m); the shipped scenario in session 4"),
    "SO_residual_relax05": (D / "gait_ps_ss1_contact_so_residual.yaml", {},
                            "gait_ps_ss1_contact_so_residual: SO_residual_knee4 under-relaxed, half the PD residual "
                            "per rerun (the plain iteration's knee target oscillated frame to frame in terminal "
                            "swing), up to 8 reruns, the run with the smallest knee residual (12.1, 4.4, 2.7, 2.1, "
                            "1.9, 1.75, 1.71, 1.73 N m: the 7th)"),
    "SO_residual_relax05_6mm": (D / "gait_ps_ss1_contact_so_residual_6mm.yaml", {},
                                "gait_ps_ss1_contact_so_residual_6mm: SO_residual_relax05 on the implant re-meshed at "
                                "6 mm (speed; not an accuracy choice)"),
    "SO_residual_relax03": (D / "gait_ps_ss1_contact_so_residual.yaml", {"controller.so.residual_relaxation": 0.3},
                            "sensitivity of SO_residual_relax05 to α: 0.3 (up to 8 reruns, the best kept)"),
    "SO_residual_relax07": (D / "gait_ps_ss1_contact_so_residual.yaml", {"controller.so.residual_relaxation": 0.7},
                            "sensitivity of SO_residual_relax05 to α: 0.7"),
    "SO_nopassive_lb001_frontal_actdyn": (D / "gait_ps_ss1_contact_so_nopassive_frontal.yaml",
                                          {"controller.so.activation_dynamics": True},
                                          "SO_nopassive_lb001_frontal with each frame's activations within reach "
                                          "of the previous frame's under the muscles' own activation dynamics "
                                          "(τ_act 10 ms, τ_deact 40 ms; Happee 1994): no muscle switches off or on "
                                          "faster than it can"),
    "SO_residual_relax05_actdyn": (D / "gait_ps_ss1_contact_so_residual.yaml",
                                   {"controller.so.activation_dynamics": True},
                                   "SO_residual_relax05 with the activation-dynamics bounds"),
    "A_allknee": (D / "gait_ps_ss1_contact.yaml", {"model": str(ROOT / "models/gc5_ps_left_contact_allknee/limb.yaml")},
                  "strategy A on gc5_ps_left_contact_allknee (groups by the moment arms over ss1: grac_l knee "
                  "flexor; sart_l hip and knee flexor; tfl_l hip flexor and knee extensor)"),
}


def parts(n: int = 101) -> dict[str, np.ndarray]:
    """Sample masks of the 101-point cycle: selection (0–50), held_out (51–100), whole."""
    i = np.arange(n)
    return {"selection": i <= (n - 1) // 2, "held_out": i > (n - 1) // 2, "whole": np.ones(n, dtype=bool)}


def knee_metrics(time_s, predicted: dict, measured: dict, body_weight: float) -> dict:
    """Per part and component: RMSE [N, BW], ρ², R², peak predicted / measured [N]; the prediction time-normalized
    to the measured sample count (cubic spline over the run's window, as ``compare_with_measured``)."""
    out = {}
    for part, mask in parts(len(measured["total"])).items():
        out[part] = {}
        for c in COMPONENTS:
            p, m = time_normalize(time_s, predicted[c], n=len(measured[c]))[mask], measured[c][mask]
            out[part][c] = {"rmse_N": rmse(p, m), "rmse_BW": rmse(p, m) / body_weight,
                            "pearson_rho2": pearson(p, m) ** 2, "r_squared": r_squared(p, m),
                            "peak_N": float(p.max()), "measured_peak_N": float(m.max())}
    return out


def _set(doc: dict, dotted: str, value) -> None:
    node = doc
    keys = dotted.split(".")
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value


def write_scenario(path: Path, overrides: dict, dest: Path) -> Path:
    """The scenario file with the overrides applied and relative data paths made absolute, written to ``dest``
    (loaded once to check it)."""
    doc = yaml.safe_load(Path(path).read_text())
    for dotted in PATH_FIELDS:
        node, keys = doc, dotted.split(".")
        for k in keys[:-1]:
            node = node.get(k, {}) if isinstance(node, dict) else {}
        value = node.get(keys[-1]) if isinstance(node, dict) else None
        if isinstance(value, str) and not Path(value).is_absolute():
            node[keys[-1]] = str((Path(path).parent / value).resolve())
    doc = copy.deepcopy(doc)
    for dotted, value in overrides.items():
        _set(doc, dotted, value)
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(f"# {Path(path).name} with {overrides} (benchmarks/knee_accuracy_ps.py)\n"
                    + yaml.safe_dump(doc, sort_keys=False))
    load_scenario(dest)
    return dest


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


def run_config(key: str, out: Path, *, reuse: bool) -> dict:
    """Run one configuration (or reuse its folder) and return its row."""
    from drake_limb.cli import run

    path, overrides, why = CONFIGS[key]
    scen = write_scenario(path, overrides, out / "scenarios" / f"{key}.yaml")
    folder = out / key
    stamp = folder / "scenario_used.yaml"
    if reuse and (folder / "summary.json").exists() and stamp.exists() and stamp.read_text() == scen.read_text():
        summary = json.loads((folder / "summary.json").read_text())
        print(f"{key}: reused {folder}", flush=True)
    else:
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            summary = run(str(scen), str(folder), quiet=True)
        stamp.write_text(scen.read_text())
        (folder / "run_wall.json").write_text(json.dumps({"run_wall_s": time.perf_counter() - start}))
        print(f"{key}: done ({time.perf_counter() - start:.0f} s wall)", flush=True)
    s = load_scenario(scen)
    measured = read_measured_knee_forces(s.path("validation.knee_forces"), s.get("validation.knee_forces_trial"))
    knee = _read_csv(folder / "knee_contact.csv")
    bw = summary["body_weight_N"]
    predicted = {c: knee[f"{c}_N"] for c in COMPONENTS}
    run_wall = json.loads((folder / "run_wall.json").read_text())["run_wall_s"] if (folder / "run_wall.json").exists() \
        else None
    return {"scenario": str(path.relative_to(ROOT)), "overrides": overrides, "choice": why, "body_weight_N": bw,
            "wall_time_s": summary["wall_time_s"], "wall_s_per_simulated_s": summary["wall_s_per_simulated_s"],
            "run_wall_s": run_wall,
            "tracking_rmse_deg": summary.get("tracking_rmse_deg"),
            "knee": knee_metrics(knee["time"], predicted, measured, bw), "time": knee["time"].tolist(),
            "predicted": {c: v.tolist() for c, v in predicted.items()}}


OPENSIM_JR = ("model_outputs_GC5_FemAntev12Deg/PS_ngait_og_ss1_JointReaction_ReactionLoads.sto",
              "walker_knee_l_on_tibia_l_in_tibia_l_f")


def opensim_reference(measured: dict, data_dir: Path, body_weight: float) -> dict | None:
    """Context, no run: the authors' OpenSim static optimization + JointReaction result for this trial and model
    (Modenese et al. 2021, in the shared data), |knee reaction force on the tibia| against the eTibia total on the
    same parts of the cycle (total only: the JointReaction has no compartments). None if the file is absent."""
    from drake_limb.io.storage import read_storage

    path = data_dir / OPENSIM_JR[0]
    if not path.exists():
        return None
    sto = read_storage(path)
    f = np.linalg.norm(np.stack([sto.column(OPENSIM_JR[1] + a) for a in "xyz"], axis=1), axis=1)
    p = time_normalize(sto.time, f, n=len(measured["total"]))
    out = {}
    for part, mask in parts(len(p)).items():
        m = measured["total"][mask]
        out[part] = {"rmse_N": rmse(p[mask], m), "rmse_BW": rmse(p[mask], m) / body_weight,
                     "pearson_rho2": pearson(p[mask], m) ** 2, "r_squared": r_squared(p[mask], m),
                     "peak_N": float(p[mask].max()), "measured_peak_N": float(m.max())}
    return out


def markdown_table(rows: dict, reference: dict | None = None) -> str:
    lines = ["| configuration | part | RMSE medial / lateral / total [N] | RMSE medial / lateral / total [BW] | "
             "ρ² medial / lateral / total | R² medial / lateral / total | peak total pred / meas [BW] | "
             "wall simulate / whole run [s] |", "|---|---|---|---|---|---|---|---|"]
    for key, r in rows.items():
        bw = r["body_weight_N"]
        for part, k in r["knee"].items():
            f = lambda q, fmt: " / ".join(format(k[c][q], fmt) for c in COMPONENTS)  # noqa: E731
            lines.append(f"| {key} | {part} | {f('rmse_N', '.0f')} | {f('rmse_BW', '.2f')} | "
                         f"{f('pearson_rho2', '.2f')} | {f('r_squared', '.2f')} | "
                         f"{k['total']['peak_N'] / bw:.2f} / {k['total']['measured_peak_N'] / bw:.2f} | "
                         f"{r['wall_time_s']:.0f} / "
                         f"{'–' if r['run_wall_s'] is None else format(r['run_wall_s'], '.0f')} |")
    best = min(rows, key=lambda key: rows[key]["knee"]["selection"]["total"]["rmse_BW"])
    b = rows[best]["knee"]
    lines += ["", f"Selected on the first half (lowest total RMSE, samples 0–50): **{best}** — "
              f"selection {b['selection']['total']['rmse_BW']:.2f} BW, held-out second half "
              f"{b['held_out']['total']['rmse_BW']:.2f} BW, whole cycle {b['whole']['total']['rmse_BW']:.2f} BW.", ""]
    lines += [f"- {key}: `{r['scenario']}` {r['overrides'] or ''} — {r['choice']}" for key, r in rows.items()]
    if reference:
        bw = next(iter(rows.values()))["body_weight_N"]
        lines += ["", "Context (no run): OpenSim SO + JointReaction of Modenese et al. 2021 on GC5 (passive fiber "
                  "force not in OpenSim 3.x SO), |knee reaction| vs eTibia total:", "",
                  "| part | RMSE total [N] / [BW] | ρ² | R² | peak pred / meas [BW] |", "|---|---|---|---|---|"]
        lines += [f"| {part} | {k['rmse_N']:.0f} / {k['rmse_BW']:.2f} | {k['pearson_rho2']:.2f} | "
                  f"{k['r_squared']:.2f} | {k['peak_N'] / bw:.2f} / {k['measured_peak_N'] / bw:.2f} |"
                  for part, k in reference.items()]
    return "\n".join(lines) + "\n", best


def plot(rows: dict, measured: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bw = next(iter(rows.values()))["body_weight_N"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6), sharey=True)
    for ax, c in zip(axes, COMPONENTS):
        ax.plot(np.linspace(0, 100, len(measured[c])), measured[c] / bw, "k--", lw=2, label="eTibia")
        for i, (key, r) in enumerate(rows.items()):
            t = np.asarray(r["time"])
            ax.plot(100 * (t - t[0]) / (t[-1] - t[0]), np.asarray(r["predicted"][c]) / bw, lw=1, label=key,
                    color=plt.cm.tab20(i % 20))
        ax.axvline(50, color="0.7", lw=0.8)
        ax.set_title(f"{c} (selection | held out)", fontsize=9)
        ax.set_xlabel("% of the cycle")
    axes[0].set_ylabel("tibiofemoral force [BW]")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results/knee_accuracy_ps"))
    ap.add_argument("--only", default=None, help=f"comma-separated keys of {list(CONFIGS)}")
    ap.add_argument("--reuse", action="store_true", help="reuse OUT/<key>/ runs made with the same scenario")
    ap.add_argument("--jobs", type=int, default=1, help="configurations run in parallel processes (default 1)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    keys = args.only.split(",") if args.only else list(CONFIGS)
    if args.jobs > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(args.jobs) as pool:
            futures = {k: pool.submit(run_config, k, out, reuse=args.reuse) for k in keys}
            rows = {k: f.result() for k, f in futures.items()}
    else:
        rows = {k: run_config(k, out, reuse=args.reuse) for k in keys}
    s = load_scenario(CONFIGS["A"][0])
    measured = read_measured_knee_forces(s.path("validation.knee_forces"), s.get("validation.knee_forces_trial"))
    reference = opensim_reference(measured, s.path("validation.knee_forces").parent, rows[keys[0]]["body_weight_N"])
    text, best = markdown_table(rows, reference)
    (out / "table.md").write_text(text)
    (out / "results.json").write_text(json.dumps({"selected": best, "rows": rows, "opensim_reference": reference},
                                                 indent=1))
    plot(rows, measured, out / "knee_accuracy.png")
    r = rows[best]  # the selected configuration's knee plot by the run's own plot code, into OUT/
    t = np.asarray(r["time"])
    plot_knee_forces(t, {**{c: np.asarray(v) for c, v in r["predicted"].items()},
                         "patellofemoral": _read_csv(out / best / "knee_contact.csv")["patellofemoral_N"]},
                     out, measured=measured, body_weight=r["body_weight_N"])
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
