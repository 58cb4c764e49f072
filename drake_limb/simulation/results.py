"""Write a run's results: summary.json, time series (.sto for OpenSim, .csv) and plots — whole or not at all.

Everything is written into a hidden temporary folder beside ``out`` and moved into place only when every file
is complete; a failure leaves ``out`` as it was.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np

from drake_limb.io.storage import write_csv, write_storage
from drake_limb.simulation.simulate import SimulationLog


def time_series(log: SimulationLog, rotational: set[str]) -> dict[str, tuple[dict, bool]]:
    """Named tables {file stem: (columns, in_degrees)} of a run."""
    coords = {c: (np.degrees(log.q[:, i]) if c in rotational else log.q[:, i]) for i, c in enumerate(log.coordinates)}
    reference = {c: (np.degrees(log.q_reference[:, i]) if c in rotational else log.q_reference[:, i])
                 for i, c in enumerate(log.coordinates)}
    return {
        "coordinates": (coords, True),
        "coordinates_reference": (reference, True),
        "activations": (dict(zip(log.muscles, log.activation.T)), False),
        "excitations": (dict(zip(log.muscles, log.excitation.T)), False),
        "muscle_forces": (dict(zip(log.muscles, log.tendon_force.T)), False),
        "norm_fiber_lengths": (dict(zip(log.muscles, log.norm_fiber_length.T)), False),
        "joint_moments": ({**{f"{c}_command": log.moment_command[:, i] for i, c in enumerate(log.tracked)},
                           **{f"{c}_reserve": log.reserve_moment[:, i] for i, c in enumerate(log.tracked)}}, False),
        "prescribed_actuation": (dict(zip(log.prescribed, log.prescribed_actuation.T)), False),
        "ground_force": (dict(zip(["force_vx", "force_vy", "force_vz", "force_px", "force_py", "force_pz",
                                   "torque_x", "torque_y", "torque_z"], log.grf.T)), False),
        "muscle_stress": ({"U_Pa": log.muscle_stress}, False),
    }


def _ground_reaction(log: SimulationLog, summary: dict, series: dict, plots: list):
    """Shoe-contact runs: predicted vs measured GRF into the summary, the predicted GRF per plate as series, the
    comparison plot."""
    if not log.ground:
        return series, plots
    from drake_limb.simulation.validation import compare_ground_reaction

    summary["ground_reaction_vs_measured"] = comparison = compare_ground_reaction(
        log.time, log.ground["total"], log.grf, log.body_weight)
    # With the GRF predicted the prescribed coordinates may be softened (ground.prescribed_gains_scale): how far
    # each strays from the trial [deg, or mm for translations], RMS and max over the window.
    deviation = {}
    for c in log.prescribed:
        if c in log.coordinates:
            i = log.coordinates.index(c)
            e = log.q[:, i] - log.q_reference[:, i]
            scale = 1e3 if c.endswith(("_tx", "_ty", "_tz")) else np.degrees(1.0)
            deviation[c] = {"rms": float(scale * np.sqrt(np.mean(e ** 2))), "max": float(scale * np.max(np.abs(e)))}
    summary["prescribed_deviation_deg_or_mm"] = deviation
    columns = ["force_vx", "force_vy", "force_vz", "force_px", "force_py", "force_pz", "torque_x", "torque_y",
               "torque_z"]
    for plate, rows in log.ground.items():
        series[f"ground_force_predicted_{plate}"] = dict(zip(columns, np.nan_to_num(rows).T))

    def plot(folder):
        from drake_limb.simulation.plots import plot_ground_reaction

        plot_ground_reaction(log.time, log.ground, log.grf, folder, body_weight=log.body_weight,
                             comparison=comparison)
    return series, plots + [plot]


def write_results(log: SimulationLog, out, *, rotational: set[str], plots: bool = True, sto: bool = True,
                  csv: bool = True, extra_summary: dict | None = None, reference_forces=None,
                  extra_series: dict | None = None, extra_plots=None) -> dict:
    """Write the run into folder ``out``; returns the summary dict.

    ``extra_series``: more tables {file stem: {column: values}}; ``extra_plots``: callables f(folder) writing more
    PNGs into the (temporary) results folder."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.partial-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        summary = {**log.summary(), **(extra_summary or {})}
        extra_series, extra_plots = _ground_reaction(log, summary, dict(extra_series or {}), list(extra_plots or ()))
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2))
        series = {**time_series(log, rotational), **{k: (v, False) for k, v in (extra_series or {}).items()}}
        for stem, (columns, in_degrees) in series.items():
            if sto:
                write_storage(tmp / f"{stem}.sto", log.time, columns, name=stem, in_degrees=in_degrees)
            if csv:
                write_csv(tmp / f"{stem}.csv", log.time, columns)
        if plots:
            from drake_limb.simulation.plots import plot_run

            plot_run(log, tmp, reference_forces=reference_forces)
            for plot in extra_plots or ():
                plot(tmp)
        from drake_limb.simulation.report import run_report

        (tmp / "report.md").write_text(run_report(summary, sorted(p.name for p in tmp.glob("*.png"))))
        if out.exists():
            for f in tmp.iterdir():
                os.replace(f, out / f.name)
            tmp.rmdir()
        else:
            os.rename(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return summary
