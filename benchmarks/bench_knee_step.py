"""Benchmark (issue #3): the force-driven contact knee's cost per simulated second vs time step and mesh resolution.

``diagrams/gait_ps_ss1_contact_so.yaml`` (minimum-effort SO forces driving the DM implant knee, PS ss1 left leg),
the first ``--duration`` s of the trial, one case per "EDGE_MM:STEP_MS[:LOG_MS]" (implant re-meshed by
``tools/prepare_dm_implant.py`` as in ``bench_knee_speed.py``; 2 mm is the shipped set; LOG_MS = the log period,
which is also the SO frame period, default 5 ms). Per case: CPU s per simulated s of the simulation loop alone (the
diagram, with its SO, is built before the clock starts), the knee tracking RMSE, and |ΔF| of the total tibiofemoral
force (|F_medial + F_lateral|) against the first case (the reference: put the shipped 2 mm at 1 ms first). Cases run
one after another in this process.

    python benchmarks/bench_knee_step.py --out results/knee_step [--duration 0.3] [--cases 2:1 6:1 6:5 10:5:10 ...]

Unlike strategy A (``bench_knee_speed.py``), no feedback recruits muscles from the contact knee's state, so the
mesh's effect on the force stays small; the step is limited by the explicit ligament forces on the patella.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from drake_limb.errors import InputError, SimulationDivergedError

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
SCENARIO = REPO / "diagrams" / "gait_ps_ss1_contact_so.yaml"
BW = 735.49875  # N, PS (summary.json body_weight_N)


def parse_case(text: str) -> tuple[float, float, float]:
    """'EDGE_MM:STEP_MS[:LOG_MS]' → (edge [mm], step [s], log period [s])."""
    try:
        parts = [float(x) for x in text.split(":")]
    except ValueError:
        parts = []
    if len(parts) not in (2, 3) or min(parts) <= 0:
        raise argparse.ArgumentTypeError(f"case {text!r}: expected EDGE_MM:STEP_MS[:LOG_MS], positive numbers")
    return parts[0], parts[1] * 1e-3, (parts[2] if len(parts) == 3 else 5.0) * 1e-3


def run_case(edge_mm: float, step: float, log_period: float, duration: float, mesh_root: Path) -> dict:
    from bench_knee_speed import mesh_set
    from drake_limb.diagrams import MakeLimbDiagram
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate

    mesh = mesh_set(edge_mm, mesh_root)
    overrides = {"simulation.time_step": step, "simulation.log_period": log_period, "trial.end": duration}
    if mesh is not None:
        overrides["knee.contact_mesh_dir"] = str(mesh)
    scenario = load_scenario(SCENARIO, overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        diagram = MakeLimbDiagram(scenario)
        cpu = time.process_time()
        log = simulate(scenario, diagram=diagram)
        cpu = time.process_time() - cpu
    total = np.linalg.norm(log.knee["medial_force"] + log.knee["lateral_force"], axis=1)
    return {"edge_mm": edge_mm, "step_ms": step * 1e3, "log_ms": log_period * 1e3,
            "cpu_s_per_sim_s": cpu / (log.time[-1] - log.time[0]),
            "knee_rmse_deg": log.summary()["tracking_rmse_deg"]["knee_angle_l"],
            "time": log.time.tolist(), "total_N": total.tolist()}


def table(rows: list[dict]) -> str:
    ref = rows[0]
    lines = ["| mesh [mm] | step [ms] | log / SO frames [ms] | CPU s / sim s | knee RMSE [deg] | peak total [N] | "
             "ΔF total RMS / max [N] | ΔF RMS [BW] |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d = np.interp(ref["time"], r["time"], r["total_N"]) - np.asarray(ref["total_N"])
        lines.append(f"| {r['edge_mm']:g} | {r['step_ms']:g} | {r['log_ms']:g} | {r['cpu_s_per_sim_s']:.2f} | "
                     f"{r['knee_rmse_deg']:.2f} | {max(r['total_N']):.0f} | {np.sqrt(np.mean(d ** 2)):.1f} / "
                     f"{np.abs(d).max():.0f} | {np.sqrt(np.mean(d ** 2)) / BW:.3f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=REPO / "results" / "knee_step")
    p.add_argument("--duration", type=float, default=0.3)
    p.add_argument("--cases", type=parse_case, nargs="+",
                   default=[parse_case(c) for c in ("2:1", "2:5", "6:1", "6:5", "6:6:6", "8:5", "10:5", "10:5:10")])
    a = p.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    rows, failed = [], []
    for edge, step, log_period in a.cases:
        try:  # a failed case (bad input, a diverging run) is reported and does not lose the others
            rows.append(run_case(edge, step, log_period, a.duration, a.out / "meshes"))
        except (InputError, SimulationDivergedError) as exc:
            failed.append(f"{edge:g} mm, {step * 1e3:g} ms, log {log_period * 1e3:g} ms: {exc}")
            print("failed:", failed[-1], flush=True)
            continue
        print(f"{edge:g} mm, {step * 1e3:g} ms: {rows[-1]['cpu_s_per_sim_s']:.2f} CPU s/s", flush=True)
    if not rows:
        print("no case ran")
        return 1
    md = table(rows) + "".join(f"\n\nFailed: {f}" for f in failed)
    (a.out / "knee_step.md").write_text(md + "\n")
    (a.out / "knee_step.json").write_text(json.dumps(rows))
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
