"""Direct collocation (ours) side by side with OpenSim Moco on Moco's 2-D walking model: the same muscle
redundancy problem (prescribed kinematics, 9 right-leg DeGroote–Fregly muscles, rigid tendon, the same ground
force on the right foot, the same reserves), the same mesh and tolerance, solved in one script run.

    python benchmarks/bench_moco.py [--out results/bench_moco] [--knots 50] [--tolerance 1e-4]

The problem (both sides; remaining differences are listed in ``DIFFERENCES``):

    min  ∫ Σ_m a_m² dt + w_r ∫ Σ_j r_j² dt + w_u ∫ Σ_m (u_m − a_m)² dt      (trapezoidal quadrature)
    s.t. [M q̈ + C − τ_g − J_footᵀ F_GRF]_j = τ_muscle,j(q, q̇, a) + r_j   for hip_flexion_r, knee_angle_r,
         ankle_angle_r at every mesh point; q(t) prescribed (the trial spline); De Groote smooth activation dynamics
         ȧ = f(u, a) (τ_act 15 ms, τ_deact 60 ms, smoothing b = 10), trapezoidal defects;
         0.02 ≤ a, u ≤ 1;  |r_j| ≤ 200 N m;  w_r = 1 /(N m)²;  w_u = 1e-3.

Inputs derived from the copied Moco files (``derive_inputs``, written into ``models/moco_2d_walking/``):
- ``referenceCoordinates_named.sto``: referenceCoordinates.sto with short column names (values unchanged);
- ``referenceGRF_right_cop.sto``: the right-foot force of referenceGRF.sto (whose CoP and torque columns are all
  zero) with a centre of pressure on the floor (y = 0) from the model's two right smooth-sphere contacts evaluated
  at the reference kinematics (x_CoP = M_z / F_y of their resultant; free moment 0); zero below 1 N vertical.
"""

from __future__ import annotations

import argparse
import json
import sys
import time as wall
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
MODEL_DIR = REPO / "models" / "moco_2d_walking"
SCENARIO = REPO / "diagrams" / "optimize_2d_walking.yaml"
OSIM = MODEL_DIR / "2D_gait.osim"
RIGHT_MUSCLES = ["hamstrings_r", "bifemsh_r", "glut_max_r", "iliopsoas_r", "rect_fem_r", "vasti_r", "gastroc_r",
                 "soleus_r", "tib_ant_r"]
TRACKED = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
GRF_COLUMNS = [f"ground_force_r_v{a}" for a in "xyz"] + [f"ground_force_r_p{a}" for a in "xyz"] + \
    [f"ground_torque_r_{a}" for a in "xyz"]


def _write_sto(path: Path, time: np.ndarray, columns: dict, name: str) -> None:
    lines = [name, "version=1", f"nRows={len(time)}", f"nColumns={len(columns) + 1}", "inDegrees=no", "endheader",
             "\t".join(["time", *columns])]
    data = np.column_stack([time, *columns.values()])
    lines += ["\t".join(f"{v:.10g}" for v in row) for row in data]
    Path(path).write_text("\n".join(lines) + "\n")


def derive_inputs(model_dir: Path = MODEL_DIR) -> tuple[Path, Path]:
    """Write the two derived input files (module docstring) next to the copied Moco files; returns their paths."""
    import opensim as osim
    from scipy.interpolate import CubicSpline

    from drake_limb.io.storage import read_storage

    model_dir = Path(model_dir)
    ref = read_storage(model_dir / "referenceCoordinates.sto")
    short = {c: c.split("/")[-2] for c in ref.columns}
    coords_path = model_dir / "referenceCoordinates_named.sto"
    _write_sto(coords_path, ref.time, {short[c]: ref.column(c) for c in ref.columns}, "referenceCoordinates_named")

    grf = read_storage(model_dir / "referenceGRF.sto")
    model = osim.Model(str(model_dir / "2D_gait.osim"))
    state = model.initSystem()
    spline = CubicSpline(ref.time, np.column_stack([ref.column(c) for c in ref.columns]), axis=0)
    contacts = [osim.SmoothSphereHalfSpaceForce.safeDownCast(model.getComponent(n))
                for n in ("contactHeel_r", "contactFront_r")]
    cop_x = np.zeros(len(grf.time))
    for k, t in enumerate(grf.time):
        q, qd = spline(t), spline(t, 1)
        for j, c in enumerate(ref.columns):
            coord = model.getCoordinateSet().get(short[c])
            coord.setValue(state, float(q[j]), False)
            coord.setSpeedValue(state, float(qd[j]))
        model.realizeVelocity(state)
        F, M = np.zeros(3), np.zeros(3)
        for f in contacts:
            rv = f.getRecordValues(state)
            vals = np.array([rv.get(i) for i in range(rv.getSize())])
            F -= vals[6:9]   # the half-space's reaction, negated: the force on the foot
            M -= vals[9:12]  # about the ground origin
        cop_x[k] = M[2] / F[1] if F[1] > 1.0 else np.nan
    # Swing/low-force rows: hold the nearest defined CoP (the force there is ~0 and skipped below 1 N anyway).
    ok = np.isfinite(cop_x)
    cop_x = np.interp(grf.time, grf.time[ok], cop_x[ok])
    fy = grf.column("ground_force_r_vy")
    on = fy > 1.0
    cols = {"ground_force_r_vx": grf.column("ground_force_r_vx") * on, "ground_force_r_vy": fy * on,
            "ground_force_r_vz": np.zeros_like(fy), "ground_force_r_px": cop_x, "ground_force_r_py": np.zeros_like(fy),
            "ground_force_r_pz": np.zeros_like(fy), **{f"ground_torque_r_{a}": np.zeros_like(fy) for a in "xyz"}}
    grf_path = model_dir / "referenceGRF_right_cop.sto"
    _write_sto(grf_path, grf.time, cols, "referenceGRF_right_cop")
    return coords_path, grf_path


RESERVE_OPTIMAL_FORCE = 1.0   # N m per unit control: Moco's reserve cost x² = r² [(N m)²], our w_r = 1
ACTIVATION_SMOOTHING = 10.0   # De Groote smooth activation dynamics b (ours: partials.activation_dynamics_partials)

DIFFERENCES = [
    "Model: ours is the pelvis + right leg (Drake plant from 2D_gait.osim); Moco's is the whole 2D_gait.osim with the "
    "left-leg muscles and the four contact spheres removed. The right hip/knee/ankle inverse-dynamics moments of a "
    "tree depend only on the subtree below each joint and its loads, so they are the same; Moco's extra coordinates "
    "(pelvis, left leg, lumbar) carry zero-weight, wide-bound actuators that the equations fix (muscle forces are "
    "internal: no contribution to the pelvis or left-leg equations) and that are left out of every term.",
    "Kinematics: the same not-a-knot cubic spline of the (unfiltered) reference; ours evaluates it at the knots, Moco "
    "gets it sampled every 0.25 ms (20 ms beyond each end of the window) and re-splines it (PositionMotion, GCV "
    "quintic): q̈ differs where the cubic's q̈ has kinks (the impact, 0–60 ms), seen as the dynamics residual of "
    "Moco's solution in our model (check_in_our_model).",
    "Ground force: the same file (right-foot force + CoP derived from the contact spheres); ours interpolates "
    "linearly and skips rows below 1 N vertical, Moco splines it (ExternalForce); the mesh points lie on the data "
    "rows.",
    "Excitation regularizer w_u ∫Σ(u − a)²: ours a quadratic cost; Moco one MocoOutputGoal per muscle "
    "(excitation − activation, exponent 2). Moco's MocoInverse 'excitation_effort' (Σu²) and "
    "'initial_activation' goals are switched off (weights 0 / disabled): ours has neither.",
    "Transcription: both trapezoidal with controls at the mesh points; Moco: implicit multibody dynamics with "
    "prescribed kinematics (CasADi, finite-difference derivatives with sparsity detection), IPOPT only; ours: "
    "hand-assembled Jacobians, SNOPT or IPOPT, warm start = strategy A (Moco: its default guess).",
    "Tolerance: ours 'Major optimality/feasibility' (SNOPT) or tol/constr_viol_tol (IPOPT) with the dynamics residual "
    "scaled by 1/10 N m; Moco optim_convergence_tolerance/optim_constraint_tolerance (IPOPT tol / constr_viol_tol) on "
    "its own scaling. Equal numbers, not identical stopping tests.",
]


def _trapz_terms(t, a, u, r, weights) -> dict:
    """Our objective terms (trapezoidal quadrature) of trajectories at the mesh points."""
    w = np.zeros(len(t))
    h = np.diff(t)
    w[:-1] += h / 2
    w[1:] += h / 2
    terms = {"activation": float(weights.activation * np.sum(w[:, None] * a**2)),
             "reserve": float(weights.reserve * np.sum(w[:, None] * r**2)),
             "excitation": float(weights.excitation * np.sum(w[:, None] * (u - a) ** 2))}
    terms["total"] = sum(terms.values())
    return terms


def moco_model_file(out: Path) -> Path:
    """2D_gait.osim without the left-leg muscles and the contact forces (written into ``out``)."""
    tree = ET.parse(OSIM)
    components = tree.getroot().find("Model/components")
    for el in list(components):
        name = el.get("name") or ""
        if el.tag == "SmoothSphereHalfSpaceForce" or (el.tag == "DeGrooteFregly2016Muscle" and name.endswith("_l")):
            components.remove(el)
    path = out / "moco_2D_gait_right_muscles.osim"
    tree.write(path)
    return path


def external_loads_file(out: Path, grf_path: Path) -> Path:
    root = ET.Element("OpenSimDocument", Version="40000")
    loads = ET.SubElement(root, "ExternalLoads", name="right_grf")
    objs = ET.SubElement(loads, "objects")
    f = ET.SubElement(objs, "ExternalForce", name="right_grf")
    for tag, text in (("applied_to_body", "calcn_r"), ("force_expressed_in_body", "ground"),
                      ("point_expressed_in_body", "ground"), ("force_identifier", "ground_force_r_v"),
                      ("point_identifier", "ground_force_r_p"), ("torque_identifier", "ground_torque_r_"),
                      ("data_source_name", "")):
        ET.SubElement(f, tag).text = text
    ET.SubElement(loads, "groups")
    ET.SubElement(loads, "datafile").text = str(grf_path)
    path = out / "right_grf.xml"
    ET.ElementTree(root).write(path)
    return path


def configure_ipopt(solver, *, intervals: int, tolerance: float, max_iterations: int) -> None:
    """The MocoCasADiSolver settings both Moco benchmarks compare at: trapezoidal mesh of ``intervals``, IPOPT
    with the same convergence and constraint tolerance as ours, an iteration cap, quiet."""
    solver.set_num_mesh_intervals(int(intervals))
    solver.set_transcription_scheme("trapezoidal")
    solver.set_optim_solver("ipopt")
    solver.set_optim_convergence_tolerance(tolerance)
    solver.set_optim_constraint_tolerance(tolerance)
    solver.set_optim_max_iterations(max_iterations)
    solver.set_verbosity(0)
    solver.set_optim_ipopt_print_level(0)


def solve_moco(*, gp, out: Path, tolerance: float, max_iterations: int) -> dict:
    """MocoInverse on the same problem as ``gp`` (module docstring, DIFFERENCES); returns the report and arrays."""
    import opensim as osim
    from scipy.interpolate import CubicSpline

    from drake_limb.io.storage import read_storage

    spec, scenario = gp.spec, gp.scenario
    t0, t1 = spec.window
    weights = spec.weights
    model = osim.Model(str(moco_model_file(out)))
    model.finalizeConnections()
    for name in RIGHT_MUSCLES:
        m = osim.DeGrooteFregly2016Muscle.safeDownCast(model.getComponent(name))
        lo, hi = spec.activation_bounds
        m.setMinControl(lo)
        m.setMaxControl(hi)
        m.set_ignore_tendon_compliance(True)
        m.set_ignore_passive_fiber_force(False)
        m.set_fiber_damping(0.0)
        m.set_activation_dynamics_smoothing(ACTIVATION_SMOOTHING)
        m.set_activation_time_constant(scenario.number("muscles.activation_time_constant"))
        m.set_deactivation_time_constant(scenario.number("muscles.deactivation_time_constant"))
        m.set_active_force_width_scale(1.0)
    coords = [model.getCoordinateSet().get(i) for i in range(model.getCoordinateSet().getSize())]
    reserve_paths = {}
    for c in coords:
        act = osim.CoordinateActuator(c.getName())
        act.setName(f"reserve_{c.getName()}")
        act.setOptimalForce(RESERVE_OPTIMAL_FORCE)
        bound = spec.reserve_limit / RESERVE_OPTIMAL_FORCE if c.getName() in TRACKED else 1.0e5
        act.setMinControl(-bound)
        act.setMaxControl(bound)
        model.addForce(act)
        reserve_paths[c.getName()] = f"/forceset/reserve_{c.getName()}"
    model.finalizeConnections()
    processor = osim.ModelProcessor(model)
    processor.append(osim.ModOpAddExternalLoads(str(external_loads_file(out, Path(scenario.path("trial.grf"))))))

    # Kinematics: the not-a-knot cubic spline of the reference (= our trial spline: unfiltered, same data), sampled
    # every 0.25 ms from 20 ms before to 20 ms after the window (the cubic's end pieces extended), so that Moco's
    # re-spline (PositionMotion) has no end effects inside the window; the time range is set to the window.
    ref = read_storage(scenario.path("trial.coordinates"))
    spline = CubicSpline(ref.time, np.column_stack([ref.column(c) for c in ref.columns]), axis=0)
    pad, dt = 0.02, 2.5e-4
    tk = np.concatenate([t0 - pad + dt * np.arange(int(round(pad / dt))),
                         np.linspace(t0, t1, int(round((t1 - t0) / dt)) + 1),
                         t1 + dt * np.arange(1, int(round(pad / dt)) + 1)])
    table = osim.TimeSeriesTable()
    labels = osim.StdVectorString()
    joint_of = {c.getName(): c.getJoint().getName() for c in coords}
    for c in ref.columns:
        labels.append(f"/jointset/{joint_of[c]}/{c}/value")
    table.setColumnLabels(labels)
    table.addTableMetaDataString("inDegrees", "no")
    Q = spline(tk)
    for k, t in enumerate(tk):
        table.appendRow(float(t), osim.RowVector(Q[k].tolist()))

    inverse = osim.MocoInverse()
    inverse.setModel(processor)
    inverse.setKinematics(osim.TableProcessor(table))
    inverse.set_kinematics_allow_extra_columns(True)
    inverse.set_initial_time(float(t0))
    inverse.set_final_time(float(t1))
    inverse.set_minimize_sum_squared_activations(True)
    inverse.set_convergence_tolerance(tolerance)
    inverse.set_constraint_tolerance(tolerance)
    inverse.set_max_iterations(max_iterations)
    inverse.set_mesh_interval((t1 - t0) / (spec.knots - 1))
    build_start = wall.perf_counter()
    study = inverse.initialize()
    problem = study.updProblem()
    effort = osim.MocoControlGoal.safeDownCast(problem.updGoal("excitation_effort"))
    for name in RIGHT_MUSCLES:
        effort.setWeightForControl(f"/{name}", 0.0)
    for c, path in reserve_paths.items():
        effort.setWeightForControl(path, weights.reserve * RESERVE_OPTIMAL_FORCE**2 if c in TRACKED else 0.0)
    effort.setWeight(1.0)
    problem.updGoal("initial_activation").setEnabled(False)
    problem.updGoal("activation_effort").setWeight(weights.activation)
    for name in RIGHT_MUSCLES:
        g = osim.MocoOutputGoal(f"excitation_minus_activation_{name}", weights.excitation)
        g.setOutputPath(f"/{name}|excitation")
        g.setSecondOutputPath(f"/{name}|activation")
        g.setOperation("subtraction")
        g.setExponent(2)
        problem.addGoal(g)
    configure_ipopt(osim.MocoCasADiSolver.safeDownCast(study.updSolver()), intervals=spec.knots - 1,
                    tolerance=tolerance, max_iterations=max_iterations)
    start = wall.perf_counter()
    solution = study.solve()
    total = wall.perf_counter() - start
    success = solution.success()
    solution.unseal()
    t = solution.getTimeMat()
    a = np.column_stack([solution.getStateMat(f"/{m}/activation") for m in RIGHT_MUSCLES])
    u = np.column_stack([solution.getControlMat(f"/{m}") for m in RIGHT_MUSCLES])
    r = np.column_stack([solution.getControlMat(reserve_paths[c]) * RESERVE_OPTIMAL_FORCE for c in TRACKED])
    moco_terms = {n: float(solution.getObjectiveTerm(n)) for n in solution.getObjectiveTermNames()}
    solution.write(str(out / "moco_solution.sto"))
    return {"report": {"solver": "moco (ipopt)", "status": solution.getStatus(), "success": bool(success),
                       "iterations": int(solution.getNumIterations()),
                       "solve_time_s": float(solution.getSolverDuration()), "wall_time_s": total,
                       "setup_time_s": start - build_start, "objective": float(solution.getObjective()),
                       "moco_objective_terms": moco_terms, "objective_terms": _trapz_terms(t, a, u, r, weights),
                       "mesh_points": int(len(t))},
            "time": t, "activation": a, "excitation": u, "reserve": r}


def check_in_our_model(gp, moco: dict) -> dict:
    """Moco's solution (a, r at its mesh points) in our model: the dynamics residual [N m] and activation defect."""
    from drake_limb.optimization.partials import activation_dynamics_partials

    pr = gp.problem
    t, a, u, r = moco["time"], moco["activation"], moco["excitation"], moco["reserve"]
    if len(t) != pr.N or np.max(np.abs(t - pr.times)) > 1e-9:
        raise RuntimeError("Moco's mesh is not our knots")
    res = np.array([pr.knot_residual(i, np.concatenate([pr.q_full[i, pr.dyn.qi], pr.v_full[i, pr.dyn.vi],
                                                        pr.vdot_full[i, pr.dyn.vi], a[i], r[i]]),
                                     jacobian=False)[0].value for i in range(pr.N)])
    f = activation_dynamics_partials(u, a, pr.tau_act, pr.tau_deact, ACTIVATION_SMOOTHING)[0]
    defect = a[1:] - a[:-1] - pr.h[:, None] / 2 * (f[1:] + f[:-1])
    forces = np.array([pr.knot_residual(i, np.concatenate([pr.q_full[i, pr.dyn.qi], pr.v_full[i, pr.dyn.vi],
                                                           pr.vdot_full[i, pr.dyn.vi], a[i], r[i]]),
                                        jacobian=False)[0].muscle_force for i in range(pr.N)])
    worst = np.unravel_index(int(np.argmax(np.abs(res))), res.shape)
    return {"max_dynamics_residual_Nm": float(np.abs(res).max()),
            "max_residual_at": {"time_s": float(t[worst[0]]), "coordinate": pr.dyn.tracked[worst[1]]},
            "residual_Nm": res.tolist(),
            "rms_dynamics_residual_Nm": {c: float(np.sqrt(np.mean(res[:, j] ** 2)))
                                         for j, c in enumerate(pr.dyn.tracked)},
            "max_activation_defect": float(np.abs(defect).max()), "muscle_force": forces}


def compare(ours, moco: dict, moco_force: np.ndarray) -> dict:
    def rho(x, y):
        return float(np.corrcoef(x, y)[0, 1]) if np.std(x) > 1e-9 and np.std(y) > 1e-9 else None
    out = {}
    for j, m in enumerate(RIGHT_MUSCLES):
        a0, a1 = ours.activation[:, j], moco["activation"][:, j]
        f0, f1 = ours.muscle_force[:, j], moco_force[:, j]
        out[m] = {"activation_rms_difference": float(np.sqrt(np.mean((a0 - a1) ** 2))),
                  "activation_pearson": rho(a0, a1),
                  "force_rms_difference_N": float(np.sqrt(np.mean((f0 - f1) ** 2))), "force_pearson": rho(f0, f1)}
    return out


def run_benchmark(*, scenario: Path = SCENARIO, out: Path = REPO / "results" / "bench_moco", knots: int | None = None,
                  tolerance: float | None = None, max_iterations: int | None = None,
                  solvers: tuple[str, ...] = ("snopt", "ipopt")) -> dict:
    """Solve the problem with our collocation (each of ``solvers``) and with MocoInverse; write ``out``/
    bench_moco.json and return the results (also printed as a Markdown table by ``main``)."""
    from drake_limb.optimization.tracking import (build_gait_problem, load_optimization_scenario, strategy_a_log,
                                                  warm_start_from_log)

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    overrides = {"optimization.prescribe_tracked": True}
    if knots is not None:
        overrides["optimization.knots"] = knots
    if tolerance is not None:
        overrides["optimization.tolerance"] = tolerance
    if max_iterations is not None:
        overrides["optimization.max_iterations"] = max_iterations
    sc, spec = load_optimization_scenario(scenario, overrides)
    t = wall.perf_counter()
    log_a = strategy_a_log(sc, spec)
    warm_time = wall.perf_counter() - t
    rows, ours = [], {}
    gp = None
    for solver in solvers:
        gp = build_gait_problem(sc, spec.replace(solver=solver))
        warm_start_from_log(gp, log_a)
        sol = gp.problem.solve(solver, tolerance=spec.tolerance, max_iterations=spec.max_iterations)
        rep = sol.report()
        terms = {k: v for k, v in rep["objective_terms"].items() if k in ("activation", "reserve", "excitation")}
        rep["objective_terms"] = {**terms, "total": sum(terms.values())}
        rep["max_violation_overall"] = max(rep["largest_violations"][0]["violation"], 0.0) \
            if rep["largest_violations"] else 0.0
        ours[solver] = sol
        rows.append({**rep, "solver": f"ours ({solver})"})
    moco = solve_moco(gp=gp, out=out, tolerance=spec.tolerance, max_iterations=spec.max_iterations)
    check = check_in_our_model(gp, moco)
    moco_force = check.pop("muscle_force")
    rows.append({**moco["report"], "max_violation_overall": None, "check_in_our_model": check})
    for row in rows:
        row["objective_difference_vs_moco_percent"] = 100.0 * (row["objective_terms"]["total"]
                                                               - moco["report"]["objective_terms"]["total"]) \
            / moco["report"]["objective_terms"]["total"]
    result = {
        "scenario": str(scenario), "window_s": list(spec.window), "knots": spec.knots, "mesh_intervals": spec.knots - 1,
        "tolerance": spec.tolerance, "weights": vars(spec.weights), "reserve_limit_Nm": spec.reserve_limit,
        "activation_bounds": list(spec.activation_bounds), "strategy_a_warm_start_s": warm_time,
        "rows": rows, "ours_vs_moco": {s: compare(ours[s], moco, moco_force) for s in solvers},
        "differences": DIFFERENCES,
    }
    for s in solvers:
        c = result["ours_vs_moco"][s]
        result[f"summary_{s}_vs_moco"] = {
            "mean_activation_rms_difference": float(np.mean([d["activation_rms_difference"] for d in c.values()])),
            "mean_force_rms_difference_N": float(np.mean([d["force_rms_difference_N"] for d in c.values()])),
            "mean_force_pearson": float(np.mean([d["force_pearson"] for d in c.values()
                                                 if d["force_pearson"] is not None]))}
    (out / "bench_moco.json").write_text(json.dumps(result, indent=2))
    return result


def markdown(result: dict) -> str:
    lines = [f"window {result['window_s']} s, {result['mesh_intervals']} mesh intervals, "
             f"tolerance {result['tolerance']:g}",
             "", "| solver | status | solve time [s] | iterations | objective | ∫Σa² | ∫Σr² [N²m²s] | "
             "w_u∫Σ(u−a)² | "
             "Δ vs Moco | max violation |", "|---|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in result["rows"]:
        T = r["objective_terms"]
        viol = (f"{r['largest_violations'][0]['violation']:.2g} {r['largest_violations'][0]['unit']} "
                f"({r['largest_violations'][0]['constraint']})") if r.get("largest_violations") else \
            f"our-model residual {r['check_in_our_model']['max_dynamics_residual_Nm']:.2g} N m"
        it = r["iterations"] if r["iterations"] is not None else f"({r['function_evaluations']} evals)"
        lines.append(f"| {r['solver']} | {r['status'][:40]} | {r['solve_time_s']:.2f} | {it} | {T['total']:.5g} | "
                     f"{T['activation']:.5g} | {T['reserve']:.5g} | {T['excitation']:.3g} | "
                     f"{r['objective_difference_vs_moco_percent']:+.2f} % | {viol} |")
    for key in [k for k in result if k.startswith("summary_")]:
        s = result[key]
        lines.append(f"\n{key}: mean activation RMS Δ {s['mean_activation_rms_difference']:.4f}, mean force RMS Δ "
                     f"{s['mean_force_rms_difference_N']:.1f} N, mean force ρ {s['mean_force_pearson']:.4f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "results" / "bench_moco")
    ap.add_argument("--knots", type=int)
    ap.add_argument("--tolerance", type=float)
    ap.add_argument("--max-iterations", type=int)
    ap.add_argument("--derive-inputs", action="store_true", help="rewrite the two derived input files and exit")
    args = ap.parse_args(argv)
    if args.derive_inputs:
        print(*derive_inputs(), sep="\n")
        return 0
    result = run_benchmark(out=args.out, knots=args.knots, tolerance=args.tolerance, max_iterations=args.max_iterations)
    print(markdown(result))
    print(f"\nwritten {args.out / 'bench_moco.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
