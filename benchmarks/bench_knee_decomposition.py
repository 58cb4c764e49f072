"""Study: where the contact knee's tibiofemoral force comes from (issue #3), source by source, over the cycle.

Runs a contact-knee gait scenario (default ``diagrams/gait_ps_ss1_contact.yaml``) once and splits the compressive
tibiofemoral force along the tibial axis (as the eTibia measures) into the share of every source acting on the
tibia-side subtree (``drake_limb.simulation.knee_loads.tibial_axis_decomposition``): each knee-spanning muscle,
the patellar-tendon bundles (= the quadriceps, which end on the patella), the other ligament bundles, gravity,
the ground reaction, joint damping and the subtree's inertia. Checks closure against the contact reporter's
force. Writes ``decomposition.csv`` / ``decomposition.md`` / ``decomposition.png`` into ``--out`` plus the run's
usual results.

    PYTHONPATH=/work/main python benchmarks/bench_knee_decomposition.py --out /tmp/decomp
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
HAMSTRINGS = ("semimem_l", "semiten_l", "bflh_l", "bfsh_l")
GASTROCS = ("gasmed_l", "gaslat_l")
PHASES = {"loading 0-15 %": (0, 15), "mid-stance 15-40 %": (15, 40), "push-off 40-60 %": (40, 60),
          "swing 60-100 %": (60, 100)}


def grf_generalized(plant, ctx, body, grf: np.ndarray, threshold: float = 1.0) -> np.ndarray:
    """Generalized force of the measured ground force (f, CoP, free moment; world) on ``body`` (as applied)."""
    from pydrake.multibody.tree import JacobianWrtVariable

    f, p, tau = grf[:3], grf[3:6], grf[6:9]
    if f[1] <= threshold:
        return np.zeros(plant.num_velocities())
    W = plant.world_frame()
    X_WB = body.EvalPoseInWorld(ctx)
    p_B = X_WB.inverse() @ p
    Jv = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, body.body_frame(), p_B, W, W)
    Jw = plant.CalcJacobianAngularVelocity(ctx, JacobianWrtVariable.kV, body.body_frame(), W, W)
    return Jv.T @ f + Jw.T @ tau


def decompose(d, log, knee) -> dict:
    """Per-sample shares [N] along the tibial axis, keyed by source."""
    from drake_limb.simulation.knee_loads import tibial_axis_decomposition, tibiofemoral_loads

    plant = d.limb.plant
    nq = plant.num_positions()
    muscles = d.muscles._paths  # the muscle system's MusclePaths (same geometry the plant's forces use)
    lig_sys = d.diagram.GetSubsystemByName("ligaments")
    names = [lig.name for lig in lig_sys.ligaments]
    is_pt = np.array([n.startswith("PT") for n in names])
    calcn = plant.GetBodyByName("calcn")
    ctx = plant.CreateDefaultContext()
    x = log.plant_state
    v_all = x[:, nq:]
    vdot_all = np.gradient(v_all, log.time, axis=0)
    rows = []
    for k in range(len(log.time)):
        q, v = x[k, :nq], x[k, nq:]
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        R = muscles.evaluate(q).moment_arms  # (n_muscles, nv)
        T = log.tendon_force[k]
        lig = lig_sys.evaluate(q, v)
        geom = lig_sys.paths.evaluate(q, v)
        r_lig = -geom.dl_dv
        src = {m: R[i] * T[i] for i, m in enumerate(log.muscles)}
        src["patellar_tendon"] = r_lig[is_pt].T @ lig["force"][is_pt]
        src["other_ligaments"] = r_lig[~is_pt].T @ lig["force"][~is_pt]
        src["ground"] = grf_generalized(plant, ctx, calcn, log.grf[k])
        f_c = np.nan_to_num(log.knee["medial_force"][k]) + np.nan_to_num(log.knee["lateral_force"][k])
        tib = plant.GetBodyByName("tibia")
        from pydrake.multibody.tree import JacobianWrtVariable
        W = plant.world_frame()
        Jt = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, tib.body_frame(), np.zeros(3), W, W)
        src["contact"] = Jt.T @ f_c  # (pure translations: the application point does not matter)
        rows.append(tibial_axis_decomposition(plant, q, v, vdot_all[k], src, joint_damping=knee.joint_damping))
    out = {name: np.array([r[name] for r in rows]) for name in rows[0]}
    out["contact_compressive"] = tibiofemoral_loads(d.limb, log)["medial"] + tibiofemoral_loads(d.limb, log)["lateral"]
    return out


def grouped(dec: dict, muscles: list[str]) -> dict:
    """Sources grouped for the table: hamstrings, gastrocnemii, patellar tendon (quadriceps), other muscles, ..."""
    g = {"hamstrings": sum(dec[m] for m in HAMSTRINGS), "gastrocnemii": sum(dec[m] for m in GASTROCS),
         "patellar_tendon": dec["patellar_tendon"],
         "other_muscles": sum(dec[m] for m in muscles if m not in HAMSTRINGS + GASTROCS),
         "other_ligaments": dec["other_ligaments"], "gravity": dec["gravity"], "ground": dec["ground"],
         "inertia": dec["inertia"], "joint_damping": dec["joint_damping"]}
    g["sum_of_sources"] = sum(g.values())
    g["contact_compressive"] = dec["contact_compressive"]
    return g


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "diagrams" / "gait_ps_ss1_contact.yaml"))
    ap.add_argument("--out", default="/tmp/knee_decomposition")
    ap.add_argument("--end", type=float, default=None)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=YAML",
                    help="scenario override, e.g. --set controller.baseline=static_optimization")
    args = ap.parse_args(argv)
    from drake_limb.diagrams import MakeLimbDiagram
    from drake_limb.knee.limb_knee import load_contact_knee_limb
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.knee_loads import read_measured_knee_forces
    from drake_limb.simulation.metrics import time_normalize
    from drake_limb.simulation.simulate import simulate

    import yaml

    overrides = {k: yaml.safe_load(v) for k, v in (item.split("=", 1) for item in args.set)}
    scenario = load_scenario(args.scenario, overrides or None)
    d = MakeLimbDiagram(scenario)
    log = simulate(scenario, diagram=d, end=args.end)
    _, knee = load_contact_knee_limb(scenario.path("model"))
    dec = decompose(d, log, knee)
    g = grouped(dec, log.muscles)
    bw = log.body_weight
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cols = list(g)
    np.savetxt(out / "decomposition.csv", np.column_stack([log.time] + [g[c] for c in cols]), delimiter=",",
               header="time," + ",".join(cols), comments="")
    np.savez(out / "decomposition_sources.npz", time=log.time, **dec)
    measured = None
    if scenario.get("validation.knee_forces") is not None:
        measured = read_measured_knee_forces(scenario.path("validation.knee_forces"),
                                             scenario.get("validation.knee_forces_trial"))
    pct = np.linspace(0, 100, 101)
    norm = {c: time_normalize(log.time, g[c], n=101) for c in cols}
    lines = ["| source [BW], mean over phase | " + " | ".join(PHASES) + " |", "|---|" + "---|" * len(PHASES)]
    for c in cols:
        vals = [np.mean(norm[c][(pct >= a) & (pct <= b)]) / bw for a, b in PHASES.values()]
        lines.append(f"| {c} | " + " | ".join(f"{x:+.2f}" for x in vals) + " |")
    if measured is not None:
        m = measured["medial"] + measured["lateral"]
        vals = [np.mean(m[(pct >= a) & (pct <= b)]) / bw for a, b in PHASES.values()]
        lines.append("| measured medial+lateral | " + " | ".join(f"{x:+.2f}" for x in vals) + " |")
    closure = np.max(np.abs(g["sum_of_sources"] - g["contact_compressive"]))
    lines.append(f"\nclosure max |Σ sources − contact| = {closure:.1f} N (inertia from finite-differenced v)")
    (out / "decomposition.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for c in cols:
        ax.plot(pct, norm[c] / bw, lw=2.5 if c == "contact_compressive" else 1.2, label=c)
    if measured is not None:
        ax.plot(pct, (measured["medial"] + measured["lateral"]) / bw, "k--", label="measured med+lat")
    ax.set_xlabel("% of window")
    ax.set_ylabel("share of compressive TF force [BW]")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "decomposition.png", dpi=100)
    from drake_limb.simulation.knee_loads import compare_with_measured, tibiofemoral_loads

    if measured is not None:
        cmp = compare_with_measured(log.time, tibiofemoral_loads(d.limb, log), measured, bw)
        (out / "vs_measured.json").write_text(json.dumps(cmp, indent=1))
        for c, r in cmp.items():
            print(f"{c}: RMSE {r['rmse_BW']:.2f} BW ({r['rmse_N']:.0f} N), rho2 {r['pearson_rho2']:.2f}, "
                  f"R2 {r['r_squared']:.2f}, peak {r['peak_N']:.0f} N (measured {r['measured_peak_N']:.0f})")
    print("tracking RMSE [deg]:", {c: round(v, 3) for c, v in log.tracking_rmse_deg().items()})
    (out / "muscles_peak.json").write_text(json.dumps({m: float(log.tendon_force[:, i].max())
                                                       for i, m in enumerate(log.muscles)}, indent=1))


if __name__ == "__main__":
    main()
