"""Command line: ``drake-limb run SCENARIO.yaml --out DIR``.

Errors the user can fix (bad input, diverged simulation) print as one line, ``drake-limb: error: ...``, and exit
with status 2; nothing is written then.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from drake_limb.errors import DrakeLimbError


def run(scenario_path: str, out: str, *, end: float | None = None, quiet: bool = False) -> dict:
    """Run a scenario and write its results into ``out``; returns the summary."""
    from drake_limb.io.storage import read_storage
    from drake_limb.simulation.results import write_results
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate
    from drake_limb.simulation.validation import (compare_activations_with_emg, compare_muscle_forces,
                                                  reserve_by_phase)

    scenario = load_scenario(scenario_path)
    if scenario.get("controller.kind") == "emg_assisted_so":  # strategy D: an analysis along the trial
        from drake_limb.simulation.emg_assisted_so import run_emg_assisted_so

        if end is not None:
            scenario = load_scenario(scenario_path, {"trial.end": end})
        log = run_emg_assisted_so(scenario)
    else:
        log = simulate(scenario, end=end)
    # Rotational coordinates are written in degrees (OpenSim convention for .sto/.mot).
    from drake_limb.diagrams import load_model_and_trial

    model, trial = load_model_and_trial(scenario)
    rotational = {c.name for c in model.description.coordinates if c.is_rotation}
    out_opts = scenario.get("output")
    extra = {"reserve_moment_by_phase_Nm": reserve_by_phase(log.time, log.reserve_moment, log.tracked,
                                                            scenario.get("trial.events"))}
    reference = None
    if scenario.get("validation.muscle_forces") is not None:
        extra["muscle_forces_vs_reference"] = compare_muscle_forces(
            log.time, log.muscles, log.tendon_force, scenario.path("validation.muscle_forces"))
        reference = read_storage(scenario.path("validation.muscle_forces"))
    if scenario.get("validation.emg") is not None:
        extra["activations_vs_emg"] = compare_activations_with_emg(
            log.time, log.muscles, log.activation, scenario.path("validation.emg"),
            scenario.get("validation.emg_map"), time_offset=scenario.number("validation.emg_time_offset"))
    series, plots = _knee_outputs(scenario, log, extra, model, trial)
    summary = write_results(log, out, rotational=rotational, plots=bool(out_opts.get("plots", True)),
                            sto=bool(out_opts.get("sto", True)), csv=bool(out_opts.get("csv", True)),
                            extra_summary=extra, reference_forces=reference, extra_series=series,
                            extra_plots=plots)
    if not quiet:
        rmse = ", ".join(f"{c} {v:.3f}" for c, v in summary["tracking_rmse_deg"].items())
        print(f"{scenario.name}: tracked {summary['simulated_time_s']:.3f} s in {summary['wall_time_s']:.2f} s wall "
              f"({summary['wall_s_per_simulated_s']:.2f} s per simulated s)")
        print(f"tracking RMSE [deg]: {rmse}")
        print(f"results written to {out}")
    return summary


def _knee_outputs(scenario, log, summary: dict, model, trial):
    """Contact-knee runs: tibiofemoral/patellofemoral loads (series, summary peaks, measured comparison, plot)."""
    if not log.knee:
        return {}, []
    from drake_limb.plant.limb_plant import ContinuousLimbPlant
    from drake_limb.simulation.knee_loads import (compare_with_measured, plot_knee_forces,
                                                  read_measured_knee_forces, tibiofemoral_loads)

    limb = ContinuousLimbPlant(model)
    loads = tibiofemoral_loads(limb, log)
    bw = log.body_weight
    summary["knee_contact"] = {
        **{f"peak_{k}_N": float(v.max()) for k, v in loads.items()},
        **{f"peak_{k}_BW": float(v.max() / bw) for k, v in loads.items()},
        "peak_contact_area_mm2": {k: float(np.nanmax(log.knee["contact_area"][:, i]) * 1e6)
                                  for i, k in enumerate(("medial", "lateral", "patellofemoral"))},
        "peak_pressure_MPa": {k: float(np.nanmax(log.knee["peak_pressure"][:, i]) / 1e6)
                              for i, k in enumerate(("medial", "lateral", "patellofemoral"))},
        "peak_ligament_force_N": float(np.max(log.knee["ligament_force"])),
    }
    measured = None
    if scenario.get("validation.knee_forces") is not None:
        measured = read_measured_knee_forces(scenario.path("validation.knee_forces"),
                                             scenario.get("validation.knee_forces_trial"))
        span = (log.time[-1] - log.time[0]) / (trial.end - trial.start)
        # The measured curve spans the trial's cycle: compare only a run over (nearly) all of it.
        summary["knee_forces_vs_measured"] = (compare_with_measured(log.time, loads, measured, bw) if span > 0.95
                                              else {"skipped": f"the run covers {100 * span:.0f} % of the cycle"})
    series = {"knee_contact": {f"{k}_N": v for k, v in loads.items()}}
    return series, [lambda folder: plot_knee_forces(log.time, loads, folder, measured=measured, body_weight=bw)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="drake-limb", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_run = sub.add_parser("run", help="simulate a scenario and write results")
    p_run.add_argument("scenario")
    p_run.add_argument("--out", required=True, help="results folder (created or updated whole)")
    p_run.add_argument("--end", type=float, default=None, help="stop early at this trial time [s]")
    p_run.add_argument("--replay", action="store_true", help="also write OUT/replay.html (Meshcat replay page)")
    p_replay = sub.add_parser("replay", help="write RESULTS_DIR/replay.html, a Meshcat replay of a run")
    p_replay.add_argument("results_dir")
    p_replay.add_argument("--scenario", required=True, help="the scenario file the results were made with")
    p_replay.add_argument("--html", default=None, help="page to write (default RESULTS_DIR/replay.html)")
    p_draw = sub.add_parser("draw", help="draw a scenario's wired diagram to DIR/diagram.svg and .png (graphviz)")
    p_draw.add_argument("scenario")
    p_draw.add_argument("--out", required=True)
    p_draw.add_argument("--depth", type=int, default=1, help="subsystem depth drawn (default 1)")
    p_opt = sub.add_parser("optimize", help="direct collocation of a scenario's optimization: block; write results")
    p_opt.add_argument("scenario")
    p_opt.add_argument("--out", required=True, help="results folder (created or updated whole)")
    p_study = sub.add_parser("study", help="run a study: sweeps and comparisons of scenario variants")
    study_sub = p_study.add_subparsers(dest="study_command", required=True)
    p_srun = study_sub.add_parser("run", help="run every case of STUDY.yaml (resuming) and write the report")
    p_srun.add_argument("study")
    p_srun.add_argument("--out", required=True, help="study folder: cases/<case>/, table.csv, report.md")
    p_srun.add_argument("--scheduler", default=None, help="Dask scheduler address (default: local processes)")
    p_srun.add_argument("--workers", type=int, default=None, help="local worker processes (default: CPUs)")
    from drake_limb.kinematics.cli import add_grf_parser, add_ik_parser

    add_ik_parser(sub)
    add_grf_parser(sub)
    args = parser.parse_args(argv)
    try:
        if args.command == "run":
            run(args.scenario, args.out, end=args.end)
            if args.replay:
                from drake_limb.visualization.replay import write_replay

                print(f"replay written to {write_replay(args.out, args.scenario)}")
        elif args.command == "replay":
            from drake_limb.visualization.replay import write_replay

            print(f"replay written to {write_replay(args.results_dir, args.scenario, args.html)}")
        elif args.command == "ik":
            from drake_limb.kinematics.cli import ik_command

            return ik_command(args)
        elif args.command == "grf":
            from drake_limb.kinematics.cli import grf_command

            return grf_command(args)
        elif args.command == "draw":
            from drake_limb.visualization.replay import write_diagram_drawing

            for path in write_diagram_drawing(args.scenario, args.out, max_depth=args.depth):
                print(f"written {path}")
        elif args.command == "optimize":
            from drake_limb.optimization.run import optimize

            summary = optimize(args.scenario, args.out)
            if not summary["optimization"]["success"]:
                print("drake-limb: optimize: the solver did not converge (see summary.json: optimization)",
                      file=sys.stderr)
                return 1
        elif args.command == "study":
            from drake_limb.studies.cli import study_command

            return study_command(args)
    except DrakeLimbError as exc:
        print(f"drake-limb: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
