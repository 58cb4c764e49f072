"""Moco's example2DWalking TRACKING problem solved by our collocation and by OpenSim Moco in one run (issue #6).

Both sides solve the problem of ``drake_limb.optimization.moco_tracking`` (the example's "gaitTracking": whole 2-D
model free, 18 muscles, 4 smooth sphere contacts, state + speed tracking weight 1, control effort weight 10, GRF
tracking weight 1 with plane projection, left-right symmetry / periodicity of a half cycle, the example's state
bounds), on the same mesh (Moco's mesh points = our knots), trapezoidal transcription with implicit multibody
dynamics on both sides (Moco: ``set_transcription_scheme("trapezoidal")``, ``set_multibody_dynamics_mode
("implicit")``; the example's own default is Hermite–Simpson), IPOPT on both sides with the same convergence and
constraint tolerances.

References: MocoTrack's processing, by OpenSim: referenceCoordinates.sto low-passed at 6 Hz
(``TabOpLowPassFilter(6)``), GCV splines (degree 5) for values and their derivatives for speeds; GRF: GCV splines
of referenceGRF.sto; evaluated at the mesh points and handed to our problem, so both track the same numbers.

Outputs (``--out``): bench_moco_tracking.json, moco_solution.sto, ours.npz; a Markdown table on stdout.
Also: our objective terms evaluated on Moco's solution (checks that the two problems have the same objective), and
RMS differences of the two solutions per coordinate and per muscle activation.

    python benchmarks/bench_moco_tracking.py [--intervals 24] [--tolerance 1e-3] [--max-iterations 3000]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time as wall
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "models" / "moco_2d_walking"
FINAL_TIME = 0.47   # the example: 0.47008941; MocoTrack here refuses it (the filtered table ends at 0.4700893399)


_KEEP: list = []


def _vec(x):
    import opensim as osim
    return osim.Vector(1, float(x))


def moco_study(intervals, tolerance, max_iterations):
    """The example's tracking study (example2DWalking.py, "gaitTracking"), with our mesh, tolerance and
    transcription set on its solver."""
    import opensim as osim
    from bench_moco import configure_ipopt  # (this folder: benchmarks/)

    track = osim.MocoTrack()
    track.setName("gaitTracking")
    tp = osim.TableProcessor(str(DATA / "referenceCoordinates.sto"))
    tp.append(osim.TabOpLowPassFilter(6))
    mp = osim.ModelProcessor(str(DATA / "2D_gait.osim"))
    track.setModel(mp)
    track.setStatesReference(tp)
    track.set_states_global_tracking_weight(1.0)
    track.set_allow_unused_references(True)
    track.set_track_reference_position_derivatives(True)
    track.set_apply_tracked_states_to_guess(True)
    track.set_initial_time(0.0)
    track.set_final_time(FINAL_TIME)
    study = track.initialize()
    problem = study.updProblem()
    sym = osim.MocoPeriodicityGoal("symmetryGoal")
    problem.addGoal(sym)
    model = mp.process()
    model.initSystem()
    names = [model.getStateVariableNames().getitem(i) for i in range(model.getNumStateVariables())]
    def mirror(s):  # a right-side state ends where the left one began, and vice versa
        if "_r" in s:
            sym.addStatePair(osim.MocoPeriodicityGoalPair(s, re.sub(r"_r", "_l", s)))
        if "_l" in s:
            sym.addStatePair(osim.MocoPeriodicityGoalPair(s, re.sub(r"_l", "_r", s)))

    for s in names:
        if s.startswith("/jointset"):
            mirror(s)
            if not ("_r" in s or "_l" in s or "pelvis_tx/value" in s or "/activation" in s):
                sym.addStatePair(osim.MocoPeriodicityGoalPair(s))
    for s in names:
        if s.endswith("/activation"):
            mirror(s)
    sym.addControlPair(osim.MocoPeriodicityGoalPair("/lumbarAct"))
    osim.MocoControlGoal.safeDownCast(problem.updGoal("control_effort")).setWeight(10.0)
    contact = osim.MocoContactTrackingGoal("contact", 1.0)
    contact.setExternalLoadsFile(str(DATA / "referenceGRF.xml"))
    right, left = osim.StdVectorString(), osim.StdVectorString()
    for v, side in ((right, "r"), (left, "l")):
        v.append(f"contactHeel_{side}")
        v.append(f"contactFront_{side}")
    contact.addContactGroup(right, "Right_GRF")
    contact.addContactGroup(left, "Left_GRF")
    contact.setProjection("plane")
    contact.setProjectionVector(osim.Vec3(0, 0, 1))
    problem.addGoal(contact)
    from drake_limb.optimization.moco_tracking import STATE_BOUNDS
    joint = {"pelvis_tilt": "groundPelvis", "pelvis_tx": "groundPelvis", "pelvis_ty": "groundPelvis",
             "lumbar": "lumbar"}
    for c, (lo, hi) in STATE_BOUNDS.items():
        j = joint.get(c, c.replace("hip_flexion", "hip").replace("knee_angle", "knee").replace("ankle_angle",
                                                                                               "ankle"))
        problem.setStateInfo(f"/jointset/{j}/{c}/value", [float(lo), float(hi)])
    # MocoTrack's solver settings, carried over to a fresh solver bound to the problem with the goals added above
    # (the one MocoTrack made predates them: createGuess on it crashes).
    old = osim.MocoCasADiSolver.safeDownCast(study.updSolver())
    default_intervals = old.get_num_mesh_intervals()
    carried = {k: getattr(old, "get_" + k)() for k in ("optim_sparsity_detection", "optim_finite_difference_scheme",
                                                      "optim_hessian_approximation")}
    solver = study.initCasADiSolver()
    for k, val in carried.items():
        getattr(solver, "set_" + k)(val)
    configure_ipopt(solver, intervals=intervals or default_intervals, tolerance=tolerance,
                    max_iterations=max_iterations)
    solver.set_multibody_dynamics_mode("implicit")
    # The goals must outlive this function (SWIG: addGoal does not keep Python's objects alive -> segfault).
    _KEEP.extend([track, tp, mp, sym, contact, right, left, model])
    return study, model, tp, default_intervals, solver.get_num_mesh_intervals(), solver


def set_moco_guess(solver, coords, muscles, q, v, vd, activation=0.1):
    """Moco's initial guess = ours: q, v (and the implicit accelerations) from the reference, a = u = 0.1,
    lumbar control 0 (MocoTrack's own guess was made for its default mesh and scheme, which we changed)."""
    import opensim as osim

    guess = solver.createGuess()
    N = guess.getNumTimes()
    if N != len(q):
        raise RuntimeError(f"Moco guess has {N} times, ours {len(q)}")
    vec = lambda x: osim.Vector(list(map(float, x)))  # noqa: E731
    derivs = list(guess.getDerivativeNames())
    for j, c in enumerate(coords):
        guess.setState(_coordinate_path(c) + "/value", vec(q[:, j]))
        guess.setState(_coordinate_path(c) + "/speed", vec(v[:, j]))
        if _coordinate_path(c) + "/accel" in derivs:
            guess.setDerivative(_coordinate_path(c) + "/accel", vec(vd[:, j]))
    for m in muscles:
        guess.setState(f"/{m}/activation", vec(np.full(N, activation)))
        guess.setControl(f"/{m}", vec(np.full(N, activation)))
    guess.setControl("/lumbarAct", vec(np.zeros(N)))
    solver.setGuess(guess)
    return derivs


def _coordinate_path(c: str) -> str:
    jp = {"pelvis_tilt": "groundPelvis", "pelvis_tx": "groundPelvis", "pelvis_ty": "groundPelvis", "lumbar": "lumbar"}
    return f"/jointset/{jp.get(c, c.split('_')[0] + '_' + c[-1])}/{c}"


def references(model, tp, times, coords):
    """MocoTrack's references at ``times``: q, v (N, k) and GRF (N, 2, 3)."""
    import opensim as osim

    table = tp.processAndConvertToRadians(model)
    splines = osim.GCVSplineSet(table, osim.StdVectorString(), 5, 0)
    labels = list(table.getColumnLabels())
    short = [lb.split("/")[-2] for lb in labels]
    deriv = osim.StdVectorInt()
    deriv.append(0)
    q = np.zeros((len(times), len(coords)))
    v = np.zeros_like(q)
    for j, c in enumerate(coords):
        sp = splines.get(labels[short.index(c)])
        for i, t in enumerate(times):
            q[i, j] = sp.calcValue(_vec(t))
            v[i, j] = sp.calcDerivative(deriv, _vec(t))
    grf_table = osim.TimeSeriesTable(str(DATA / "referenceGRF.sto"))
    gs = osim.GCVSplineSet(grf_table)
    grf = np.zeros((len(times), 2, 3))
    for gi, side in enumerate("rl"):
        for ax, a in enumerate("xyz"):
            sp = gs.get(f"ground_force_{side}_v{a}")
            grf[:, gi, ax] = [sp.calcValue(_vec(t)) for t in times]
    return q, v, grf


def moco_arrays(sol, coords, muscles):
    path = _coordinate_path
    q = np.column_stack([sol.getStateMat(path(c) + "/value") for c in coords])
    v = np.column_stack([sol.getStateMat(path(c) + "/speed") for c in coords])
    a = np.column_stack([sol.getStateMat(f"/{m}/activation") for m in muscles])
    u = np.column_stack([sol.getControlMat(f"/{m}") for m in muscles])
    lumbar = np.asarray(sol.getControlMat("/lumbarAct")).ravel()
    return q, v, a, u, lumbar


def decision_vector(pr, q, v, vd, a, u, r):
    x = np.zeros(pr.prog.num_vars())
    for X, val in ((pr.Q, q), (pr.V, v), (pr.Vd, vd), (pr.A, a), (pr.U, u), (pr.R, r)):
        x[pr.prog.FindDecisionVariableIndices(X.ravel())] = np.asarray(val, dtype=float).ravel()
    return x


def run(intervals, tolerance, max_iterations, out: Path, solver_name="ipopt") -> dict:
    from drake_limb.optimization.moco_tracking import build_moco_tracking

    out.mkdir(parents=True, exist_ok=True)
    study, model, tp, default_intervals, M, solver = moco_study(intervals, tolerance, max_iterations)
    times = np.linspace(0.0, FINAL_TIME, M + 1)

    # --- ours -------------------------------------------------------------------------------------------------
    from drake_limb.model.limb_model import load_limb_model
    coords = load_limb_model(DATA / "full_body.yaml").tracked_coordinates
    q_ref, v_ref, grf_ref = references(model, tp, times, coords)
    vd_guess = np.gradient(v_ref, times, axis=0)
    from drake_limb.model.limb_model import load_limb_model as _l
    muscles = [m.name for m in _l(DATA / "full_body.yaml").description.muscles]
    set_moco_guess(solver, coords, muscles, q_ref, v_ref, vd_guess)
    t0 = wall.perf_counter()
    P = build_moco_tracking(times, q_ref, v_ref, grf_ref, vdot_guess=vd_guess)
    build_time = wall.perf_counter() - t0
    pr = P.problem
    ours = pr.solve(solver_name, tolerance=tolerance, max_iterations=max_iterations)
    print(f"ours: {ours.status}, {ours.solve_time:.1f} s, iterations {ours.iterations}, objective "
          f"{ours.objective:.6g}", flush=True)

    # --- Moco -------------------------------------------------------------------------------------------------
    start = wall.perf_counter()
    sol = study.solve()
    moco_wall = wall.perf_counter() - start
    sol.unseal()
    sol.write(str(out / "moco_solution.sto"))
    t_m = np.asarray(sol.getTimeMat()).ravel()
    if len(t_m) != len(times) or np.max(np.abs(t_m - times)) > 1e-9:
        raise RuntimeError(f"Moco's mesh ({len(t_m)} points) is not our knots ({len(times)})")
    mq, mv, ma, mu, mlumbar = moco_arrays(sol, coords, P.muscles)
    mr = np.zeros((len(times), len(coords)))
    mr[:, coords.index("lumbar")] = mlumbar
    moco_terms = {n: float(sol.getObjectiveTerm(n)) for n in sol.getObjectiveTermNames()}
    print(f"moco: {sol.getStatus()}, {sol.getSolverDuration():.1f} s, iterations {sol.getNumIterations()}, "
          f"objective {sol.getObjective():.6g}", flush=True)

    # Our objective on Moco's solution (same formula, same nodes): checks the two objectives are the same.
    mvd = np.gradient(mv, times, axis=0)
    on_moco = pr.solution_from(decision_vector(pr, mq, mv, mvd, ma, mu, mr))

    def our_terms(s):
        t = s.objective_terms
        return {"control_effort": t.get("excitation_effort", 0.0) + t["reserve"],
                "state_tracking": t["tracking"] + t.get("speed_tracking", 0.0),
                "contact": t.get("grf_tracking", 0.0), "total": s.objective}

    scale = {c: (1.0 if c in ("pelvis_tx", "pelvis_ty") else 180 / np.pi) for c in coords}
    diff = {
        "coordinate_rms": {c: float(np.sqrt(np.mean((ours.q[:, j] - mq[:, j]) ** 2)) * scale[c])
                           for j, c in enumerate(coords)},
        "coordinate_unit": "deg (pelvis_tx, pelvis_ty: m)",
        "activation_rms": {m: float(np.sqrt(np.mean((ours.activation[:, j] - ma[:, j]) ** 2)))
                           for j, m in enumerate(P.muscles)},
        "lumbar_torque_rms_Nm": float(np.sqrt(np.mean((ours.reserve[:, coords.index("lumbar")] - mlumbar) ** 2))),
        "grf_rms_N": {f"{side}_{ax}": float(np.sqrt(np.mean((ours.contact_force[:, g, k]
                                                             - on_moco.contact_force[:, g, k]) ** 2)))
                      for g, side in enumerate(("right", "left")) for k, ax in enumerate("xy")},
    }
    result = {
        "mesh": {"intervals": M, "points": len(times), "moco_track_default_intervals": default_intervals,
                 "transcription": "trapezoidal, implicit multibody dynamics (both)"},
        "tolerance": tolerance, "max_iterations": max_iterations,
        "ours": {**ours.report(), "build_time_s": build_time, "terms": our_terms(ours)},
        "moco": {"status": sol.getStatus(), "success": bool(sol.success()), "iterations": int(sol.getNumIterations()),
                 "solve_time_s": float(sol.getSolverDuration()), "wall_time_s": moco_wall,
                 "objective": float(sol.getObjective()), "terms": moco_terms,
                 "our_formula_on_moco_solution": our_terms(on_moco),
                 "our_constraint_violations_on_moco_solution": on_moco.max_violation},
        "objective_difference_percent": 100.0 * (ours.objective - sol.getObjective()) / sol.getObjective(),
        "solution_difference": diff,
    }
    np.savez(out / "ours.npz", times=times, q=ours.q, v=ours.v, activation=ours.activation,
             excitation=ours.excitation, reserve=ours.reserve, contact_force=ours.contact_force,
             moco_q=mq, moco_v=mv, moco_activation=ma, moco_excitation=mu, moco_lumbar=mlumbar, q_ref=q_ref,
             v_ref=v_ref, grf_ref=grf_ref)
    (out / "bench_moco_tracking.json").write_text(json.dumps(result, indent=2, default=float))
    return result


def table(r: dict) -> str:
    o, m = r["ours"], r["moco"]
    rows = [("mesh intervals / points", f"{r['mesh']['intervals']} / {r['mesh']['points']}", "same"),
            ("tolerance (IPOPT tol = constr_viol_tol)", f"{r['tolerance']:g}", f"{r['tolerance']:g}"),
            ("status", o["status"], m["status"]),
            ("solve time [s]", f"{o['solve_time_s']:.1f}", f"{m['solve_time_s']:.1f} (wall {m['wall_time_s']:.1f})"),
            ("iterations", str(o["iterations"]), str(m["iterations"])),
            ("objective", f"{o['objective']:.6g}", f"{m['objective']:.6g}")]
    for key, mk in (("control_effort", "control_effort"), ("state_tracking", "state_tracking"),
                    ("contact", "contact")):
        rows.append((f"  {key}", f"{o['terms'][key]:.6g}",
                     f"{m['terms'].get(mk, float('nan')):.6g} (ours on it: {m['our_formula_on_moco_solution'][key]:.6g})"))
    lines = ["| | ours | Moco |", "|---|---|---|"] + [f"| {a} | {b} | {c} |" for a, b, c in rows]
    lines.append(f"\nobjective difference: {r['objective_difference_percent']:+.2f} %")
    d = r["solution_difference"]
    lines.append("RMS difference per coordinate (" + d["coordinate_unit"] + "): "
                 + ", ".join(f"{k} {v:.3g}" for k, v in d["coordinate_rms"].items()))
    lines.append("RMS difference per activation: " + ", ".join(f"{k} {v:.3f}" for k, v in d["activation_rms"].items()))
    lines.append(f"lumbar torque RMS difference: {d['lumbar_torque_rms_Nm']:.2f} N m; GRF RMS difference [N]: "
                 + ", ".join(f"{k} {v:.1f}" for k, v in d["grf_rms_N"].items()))
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--intervals", type=int, default=None, help="mesh intervals (default: MocoTrack's, 0.02 s)")
    ap.add_argument("--tolerance", type=float, default=1e-3)
    ap.add_argument("--max-iterations", type=int, default=3000)
    ap.add_argument("--solver", default="ipopt", choices=("ipopt", "snopt"))
    ap.add_argument("--out", type=Path, default=REPO / "results" / "bench_moco_tracking")
    args = ap.parse_args(argv)
    args.out = args.out.resolve()
    args.out.mkdir(parents=True, exist_ok=True)
    os.chdir(args.out)   # MocoTrack writes gaitTracking_tracked_states.sto into the working directory
    r = run(args.intervals, args.tolerance, args.max_iterations, args.out, args.solver)
    print(table(r))
    print(f"\nwritten {args.out / 'bench_moco_tracking.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
