"""Benchmark (issue #3): wall and CPU time per simulated second, contact knee vs hinge knee and vs mesh resolution.

Strategy A on Grand Challenge PS ss1 (left leg), the same trial window for every case (``--duration`` s from the
trial start), each case in a fresh interpreter, one after the other:

- hinge knee: ``diagrams/gait_ps_ss1.yaml`` as shipped (2 ms step) and at the contact knee's 1 ms step;
- contact knee: ``diagrams/gait_ps_ss1_contact.yaml`` (DM implant, 1 ms step) with the shipped 2 mm implant meshes
  and with the implant re-meshed at other edge lengths by ``tools/prepare_dm_implant.py`` (scenario field
  ``knee.contact_mesh_dir``; ``drake_limb.knee.plant.with_contact_meshes``), and optionally a 2 ms step;
- ``--mixed R:C …``: the implant re-meshed on one side only, the rigid femoral condyles at R mm and the compliant
  insert halves and button at C mm (``prepare_dm_implant(rigid_edge_length=…, compliant_edge_length=…)``);
- per contact case: at every 10th logged state, the hydroelastic query alone (``QueryObject.ComputeContactSurfaces``,
  ms per call, contact polygons) and the plant's contact results (query + SAP solve: one step's contact work; the
  SAP part is the difference), CPU best of 3, and a least-squares line ms = a + b · polygons over all contact cases'
  samples (cost per contact polygon); the tibiofemoral force difference vs the finest uniform mesh (RMS / max of
  |ΔF| of the medial, lateral and total (medial + lateral) force vectors over the logged samples, N and BW).

``--profile`` adds a cProfile split of one short contact run: Drake's C++ (the time inside ``AdvanceTo`` outside
any Python callback) and the Python systems by module (cumulative time of their callbacks; cProfile inflates
Python time), plus the query-only cost and the calls per plant step of the Python systems' work (path
evaluations requested and computed, port calcs vs outputs computed: ``COUNTED``); ``--profile-scenario S …``
profiles other scenarios the same way (e.g. the force-driven SO one, ``diagrams/gait_ps_ss1_contact_so.yaml``).

    python benchmarks/bench_knee_speed.py --out results/knee_speed [--duration 0.3] [--edges 1.5 2 3 4 5 6]
        [--mixed 6:2 2:6] [--no-2ms] [--no-hinge] [--profile [--profile-scenario S ...]]

Timings on a shared 2-core machine: CPU time (``time.process_time`` of the simulation loop) is less sensitive than
wall time to other jobs; both are reported.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
HINGE = REPO / "diagrams" / "gait_ps_ss1.yaml"
CONTACT = REPO / "diagrams" / "gait_ps_ss1_contact.yaml"
SHIPPED_EDGE_MM = 2.0  # models/knee_dm_implant/PROVENANCE.md: prepare_dm_implant(edge_length=0.002)


# ---------------------------------------------------------------------------------------------------------------
# mesh sets
# ---------------------------------------------------------------------------------------------------------------
def mesh_set(edge_mm: float, root: Path) -> Path | None:
    """The DM implant meshes at ``edge_mm`` (None: the shipped 2 mm set), written once into ``root/edge_<mm>mm``."""
    if abs(edge_mm - SHIPPED_EDGE_MM) < 1e-9:
        return None
    sys.path.insert(0, str(REPO))
    from tools.prepare_dm_implant import prepare_dm_implant

    out = Path(root) / f"edge_{edge_mm:g}mm"
    if not (out / "PROVENANCE.md").is_file():
        prepare_dm_implant(out_dir=out, edge_length=edge_mm * 1e-3)
    return out


def mixed_mesh_set(rigid_mm: float, compliant_mm: float, root: Path) -> Path:
    """The DM implant with the rigid femoral condyles at ``rigid_mm`` and the compliant inserts and button at
    ``compliant_mm``, written once into ``root/rigid_<R>mm_compliant_<C>mm``."""
    sys.path.insert(0, str(REPO))
    from tools.prepare_dm_implant import prepare_dm_implant

    out = Path(root) / f"rigid_{rigid_mm:g}mm_compliant_{compliant_mm:g}mm"
    if not (out / "PROVENANCE.md").is_file():
        prepare_dm_implant(out_dir=out, edge_length=compliant_mm * 1e-3, rigid_edge_length=rigid_mm * 1e-3,
                           compliant_edge_length=compliant_mm * 1e-3)
    return out


def parse_mixed(text: str) -> tuple[float, float]:
    """'R:C' [mm] → (R, C)."""
    try:
        r, c = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--mixed wants RIGID_MM:COMPLIANT_MM (e.g. 6:2), got {text!r}") from None
    if not (r > 0 and c > 0):
        raise argparse.ArgumentTypeError(f"--mixed edge lengths must be positive, got {text!r}")
    return r, c


# ---------------------------------------------------------------------------------------------------------------
# one case (worker)
# ---------------------------------------------------------------------------------------------------------------
def query_cost(diagram, log, every: int = 10, contact_results: bool = False) -> dict:
    """ComputeContactSurfaces alone at every ``every``-th logged plant state: CPU ms per call (best of 3),
    contact polygons per call; with ``contact_results`` also the plant's contact results at the same states (query
    + SAP solve, recomputed by re-setting the state; best of 3), the SAP part as the difference, and the samples
    [polygons, query ms, contact-results ms]."""
    from pydrake.geometry import HydroelasticContactRepresentation
    from pydrake.systems.analysis import Simulator

    plant = diagram.limb.plant
    ctx = Simulator(diagram.diagram).get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    port = plant.get_geometry_query_input_port()
    ms, faces, full = [], [], []
    for x in log.plant_state[::every]:
        plant.SetPositionsAndVelocities(pc, x)
        query = port.Eval(pc)
        best = np.inf
        for _ in range(3):  # CPU time, best of 3 (the machine is shared)
            t0 = time.process_time()
            surfaces = query.ComputeContactSurfaces(HydroelasticContactRepresentation.kPolygon)
            best = min(best, time.process_time() - t0)
        ms.append(best * 1e3)
        faces.append(sum(s.num_faces() for s in surfaces))
        if contact_results:
            best = np.inf
            for _ in range(3):
                plant.SetPositionsAndVelocities(pc, x)  # invalidates the cached contact results
                t0 = time.process_time()
                plant.get_contact_results_output_port().Eval(pc)
                best = min(best, time.process_time() - t0)
            full.append(best * 1e3)
    r = {"query_ms_mean": float(np.mean(ms)), "query_ms_max": float(np.max(ms)),
         "polygons_mean": float(np.mean(faces)), "polygons_max": int(np.max(faces))}
    if contact_results:
        r.update({"contact_ms_mean": float(np.mean(full)), "sap_ms_mean": float(np.mean(np.subtract(full, ms))),
                  "samples": [[int(n), q, c] for n, q, c in zip(faces, ms, full)]})
    return r


def run_case(*, scenario: str, overrides: dict, duration: float, out: str, label: str,
             query: bool = False) -> dict:
    """Build + simulate one case from the trial start for ``duration`` s; save its log arrays to ``out/label.npz``."""
    from drake_limb.diagrams import MakeLimbDiagram
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate

    s = load_scenario(scenario, overrides)
    t0 = time.perf_counter()
    d = MakeLimbDiagram(s)
    build = time.perf_counter() - t0
    c0 = time.process_time()
    log = simulate(s, end=d.trial.start + duration, diagram=d)
    cpu = time.process_time() - c0
    sim = float(log.time[-1] - log.time[0])
    np.savez(Path(out) / f"{label}.npz", time=log.time, q=log.q, tendon_force=log.tendon_force,
             **{f"knee_{k}": v for k, v in log.knee.items()})
    r = {"label": label, "build_s": build, "wall_s": log.wall_time, "cpu_s": cpu, "simulated_s": sim,
         "wall_per_sim": log.wall_time / sim, "cpu_per_sim": cpu / sim, "body_weight_N": log.body_weight,
         "tracking_rmse_deg": log.tracking_rmse_deg(),
         "steps": int(round(sim / s.number("simulation.time_step", positive=True)))}
    if query:
        r.update(query_cost(d, log, contact_results=True))
    return r


COUNTED = {  # (file suffix, function) → what the call is; counted per plant step by profile_case
    ("muscles/paths.py", "_geometry"): "path geometry (MusclePaths: muscles and ligament bundles)",
    ("muscles/system.py", "_outputs"): "muscle system: outputs computed",
    ("muscles/system.py", "calc"): "muscle system: output-port calcs",
    ("ligaments/system.py", "evaluate"): "ligament system: forces computed",
    ("ligaments/system.py", "calc"): "ligament system: output-port calcs",
    ("controllers/pid_tracking.py", "_outputs"): "PID controller: outputs computed",
    ("controllers/pid_tracking.py", "calc"): "PID controller: output-port calcs",
    ("controllers/force_table.py", "_calc"): "muscle force table: τ = Rᵀ F",
    ("contact/metrics.py", "_calc_metrics"): "knee contact reporter: metrics computed",
    ("contact/metrics.py", "calc"): "knee contact reporter: output-port calcs",
}


def call_counts(st: dict, steps: float) -> dict:
    """Calls per plant step of the ``COUNTED`` functions (cProfile stats), and the path evaluations requested
    (``MusclePaths.evaluate``, whose one-configuration cache may answer without computing) by their caller."""
    out = {}
    for (file, _, func), (_, ncalls, _, _, callers) in st.items():
        for (suffix, name), what in COUNTED.items():
            if file.endswith(suffix) and func == name:
                out[what] = out.get(what, 0.0) + ncalls / steps
        if file.endswith("muscles/paths.py") and func == "evaluate":  # BodyPoints' is called from paths/wrapping
            for (cfile, _, cfunc), c in callers.items():
                if not cfile.endswith(("muscles/paths.py", "muscles/wrapping.py")):
                    key = f"path evaluations requested by {cfile.split('drake_limb/')[-1]}:{cfunc}"
                    out[key] = out.get(key, 0.0) + c[1] / steps
    return dict(sorted(out.items()))


def profile_case(*, duration: float, out: str, scenario: str = str(CONTACT)) -> dict:
    """cProfile of a contact case (default: the shipped meshes, strategy A): C++ inside AdvanceTo vs Python
    callbacks by module, and calls per plant step of the Python systems' work (``COUNTED``)."""
    import cProfile
    import pstats

    from drake_limb.diagrams import MakeLimbDiagram
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate

    s = load_scenario(scenario)
    d = MakeLimbDiagram(s)
    prof = cProfile.Profile()
    prof.enable()
    log = simulate(s, end=d.trial.start + duration, diagram=d)
    prof.disable()
    prof.dump_stats(str(Path(out) / f"{Path(scenario).stem}.prof"))
    st = pstats.Stats(prof).stats
    sim = float(log.time[-1] - log.time[0])
    cxx = sum(v[2] for k, v in st.items() if k[2] in ("<built-in method pydrake.systems.analysis.AdvanceTo>",
                                                     "<built-in method pydrake.systems.analysis.Initialize>"))
    # Python callbacks entered from C++ (caller: AdvanceTo/Initialize or a port Eval made by Drake), by module.
    groups: dict[str, float] = {}
    for (file, _, func), (_, _, _, ct, callers) in st.items():
        if "drake_limb" not in file:
            continue
        if not any(c[2].startswith("<built-in method pydrake.systems") for c in callers):
            continue
        module = file.split("drake_limb/")[-1]
        groups[module] = groups.get(module, 0.0) + ct
    r = {"simulated_s": sim, "profiled_wall_s": log.wall_time, "drake_cxx_s": cxx,
         "python_callbacks_s": dict(sorted(groups.items(), key=lambda kv: -kv[1])), **query_cost(d, log, every=4)}
    steps = sim / s.number("simulation.time_step", positive=True)
    r["query_s_estimate"] = r["query_ms_mean"] * 1e-3 * steps
    r["split_ms"] = cpu_split(d, log)
    r["scenario"] = Path(scenario).name
    r["calls_per_step"] = call_counts(st, duration / s.number("simulation.time_step", positive=True))
    return r


def cpu_split(d, log, every: int = 4) -> dict:
    """Without the profiler, CPU ms at every ``every``-th logged state (caches invalidated by re-setting the state):
    the hydroelastic query; the plant's contact results (query + SAP solve: one discrete step's contact work); the
    knee contact reporter (evaluated at log times only); the muscle-system outputs; the ligament forces."""
    from pydrake.geometry import HydroelasticContactRepresentation
    from pydrake.systems.analysis import Simulator

    plant = d.limb.plant
    ctx = Simulator(d.diagram).get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    systems = {x.get_name(): x for x in d.diagram.GetSystems()}
    reporter, ligaments, muscles = systems["knee_contact_reporter"], systems["ligaments"], d.muscles
    rc, mc = reporter.GetMyContextFromRoot(ctx), muscles.GetMyContextFromRoot(ctx)
    nq = plant.num_positions()
    out = {"query": [], "contact_results": [], "reporter": [], "muscles": [], "ligaments": []}
    for x in log.plant_state[::every]:
        plant.SetPositionsAndVelocities(pc, x)
        t0 = time.process_time()
        plant.get_geometry_query_input_port().Eval(pc).ComputeContactSurfaces(
            HydroelasticContactRepresentation.kPolygon)
        t1 = time.process_time()
        plant.get_contact_results_output_port().Eval(pc)
        t2 = time.process_time()
        reporter.GetOutputPort("medial_force").Eval(rc)
        t3 = time.process_time()
        muscles._paths._last = None  # (path cache of the last configuration)
        muscles._outputs(x, mc.get_discrete_state(0).CopyToVector(),  # (fiber lengths: elastic tendons only)
                         mc.get_discrete_state(1).CopyToVector() if muscles._elastic else None)
        t4 = time.process_time()
        ligaments._paths._last = None
        ligaments.evaluate(x[:nq], x[nq:])
        t5 = time.process_time()
        for k, a, b in (("query", t0, t1), ("contact_results", t1, t2), ("reporter", t2, t3), ("muscles", t3, t4),
                        ("ligaments", t4, t5)):
            out[k].append((b - a) * 1e3)
    return {k: float(np.mean(v)) for k, v in out.items()}


def _worker(kind: str, kwargs: dict) -> dict:
    cmd = [sys.executable, __file__, "--worker", kind, json.dumps(kwargs)]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=str(REPO),
                       env={**__import__("os").environ, "PYTHONPATH": str(REPO)})
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if p.returncode != 0 or not line:
        return {"label": kwargs.get("label", kind), "error": (p.stderr or p.stdout).strip().splitlines()[-1:]}
    return json.loads(line[-1])


# ---------------------------------------------------------------------------------------------------------------
# comparison and tables
# ---------------------------------------------------------------------------------------------------------------
def force_difference(a: dict, b: dict, body_weight: float) -> dict:
    """|ΔF| of the medial, lateral and total (medial + lateral) tibiofemoral force vectors of two logs on their
    common sample times: RMS and max [N], RMS in BW."""
    ta, tb = a["time"], b["time"]
    common = np.intersect1d(np.round(ta, 6), np.round(tb, 6))
    ia = np.searchsorted(np.round(ta, 6), common)
    ib = np.searchsorted(np.round(tb, 6), common)
    out = {}
    for name, f in (("medial", lambda d: d["knee_medial_force"]), ("lateral", lambda d: d["knee_lateral_force"]),
                    ("total", lambda d: d["knee_medial_force"] + d["knee_lateral_force"])):
        diff = np.linalg.norm(f(a)[ia] - f(b)[ib], axis=1)
        out[f"{name}_rms_N"] = float(np.sqrt(np.mean(diff ** 2)))
        out[f"{name}_max_N"] = float(np.max(diff))
        out[f"{name}_rms_BW"] = out[f"{name}_rms_N"] / body_weight
    peak = lambda d: float(np.max(np.linalg.norm(d["knee_medial_force"] + d["knee_lateral_force"], axis=1)))
    out["peak_total_N"], out["peak_total_ref_N"] = peak(a), peak(b)
    return out


def per_polygon_cost(results: dict) -> dict | None:
    """Least-squares lines ms = a + b · polygons of the query, the contact results and the SAP part (their
    difference) over the samples of every contact case (``query_cost(contact_results=True)``); b in µs/polygon."""
    rows = [s for r in results.values() if "error" not in r for s in r.get("samples", [])]
    if len(rows) < 3:
        return None
    n, q, c = (np.array(col, dtype=float) for col in zip(*rows))
    out = {"samples": len(rows), "polygons_min": int(n.min()), "polygons_max": int(n.max())}
    A = np.column_stack([np.ones_like(n), n])
    for name, y in (("query", q), ("contact", c), ("sap", c - q)):
        (a, b), *_ = np.linalg.lstsq(A, y, rcond=None)
        resid = y - A @ [a, b]
        out[name] = {"intercept_ms": float(a), "us_per_polygon": float(b * 1e3),
                     "rms_residual_ms": float(np.sqrt(np.mean(resid ** 2)))}
    return out


def run(*, out: Path, duration: float = 0.3, edges=(1.5, 2.0, 3.0, 4.0, 5.0, 6.0), contact_2ms: bool = True,
        profile: bool = False, profile_duration: float = 0.1, mixed=(), hinge: bool = True,
        profile_scenarios=()) -> dict:
    out = Path(out).resolve()  # (the scenario resolves a relative knee.contact_mesh_dir against its own folder)
    out.mkdir(parents=True, exist_ok=True)
    cases = [("hinge_2ms", str(HINGE), {}, False),
             ("hinge_1ms", str(HINGE), {"simulation.time_step": 0.001}, False)] if hinge else []
    for e in edges:
        mesh = mesh_set(e, out / "meshes")
        ov = {} if mesh is None else {"knee.contact_mesh_dir": str(mesh)}
        cases.append((f"contact_{e:g}mm", str(CONTACT), ov, True))
    for r_mm, c_mm in mixed:
        mesh = mixed_mesh_set(r_mm, c_mm, out / "meshes")
        cases.append((f"contact_rigid{r_mm:g}_compliant{c_mm:g}mm", str(CONTACT),
                      {"knee.contact_mesh_dir": str(mesh)}, True))
    if contact_2ms:
        coarse = max(edges)
        mesh = mesh_set(coarse, out / "meshes")
        cases.append((f"contact_{coarse:g}mm_2ms", str(CONTACT),
                      {"simulation.time_step": 0.002, **({} if mesh is None else {"knee.contact_mesh_dir": str(mesh)})},
                      False))
    results = {}
    for label, scen, ov, q in cases:
        print(f"running {label} ...", flush=True)
        results[label] = _worker("case", {"scenario": scen, "overrides": ov, "duration": duration, "out": str(out),
                                          "label": label, "query": q})
        print(json.dumps(results[label]), flush=True)
    finest = f"contact_{min(edges):g}mm"
    ref = np.load(out / f"{finest}.npz") if (out / f"{finest}.npz").is_file() else None
    for label, r in results.items():
        if label.startswith("contact") and ref is not None and "error" not in r:
            r["vs_finest"] = force_difference(dict(np.load(out / f"{label}.npz")), dict(ref), r["body_weight_N"])
    report = {"duration_s": duration, "finest": finest, "cases": results, "per_polygon": per_polygon_cost(results)}
    if profile:
        report["profile"] = _worker("profile", {"duration": profile_duration, "out": str(out)})
    for scen in profile_scenarios:  # counts (and the same split) of other scenarios, e.g. the force-driven SO one
        report[f"profile_{Path(scen).stem}"] = _worker("profile", {"duration": profile_duration, "out": str(out),
                                                                   "scenario": str(Path(scen).resolve())})
    (out / "knee_speed.json").write_text(json.dumps(report, indent=1))
    (out / "knee_speed.md").write_text(markdown(report))
    print(markdown(report))
    return report


def markdown(report: dict) -> str:
    cases = report["cases"]
    lines = [f"Window: {report['duration_s']:g} s from the PS ss1 trial start; force differences vs "
             f"`{report['finest']}` (the finest mesh).", "",
             "| case | step [ms] | wall s / sim s | CPU s / sim s | query ms (mean / max) | polygons (mean / max) | "
             "ΔF total RMS / max [N] | ΔF total RMS [BW] | ΔF medial / lateral RMS [N] | peak total [N] | "
             "tracking RMSE hip / knee / ankle [deg] |", "|" + "---|" * 11]
    for label, r in cases.items():
        if "error" in r:
            lines.append(f"| {label} | failed: {r['error']} |" + " |" * 9)
            continue
        dt = r["simulated_s"] / max(r["steps"], 1) * 1e3
        q = (f"{r['query_ms_mean']:.1f} / {r['query_ms_max']:.1f}" if "query_ms_mean" in r else "–")
        p = (f"{r['polygons_mean']:.0f} / {r['polygons_max']}" if "polygons_mean" in r else "–")
        v = r.get("vs_finest")
        dF = (f"{v['total_rms_N']:.1f} / {v['total_max_N']:.1f}", f"{v['total_rms_BW']:.4f}",
              f"{v['medial_rms_N']:.1f} / {v['lateral_rms_N']:.1f}", f"{v['peak_total_N']:.0f}") if v else ("–",) * 4
        rm = " / ".join(f"{x:.2f}" for x in r["tracking_rmse_deg"].values())
        lines.append(f"| {label} | {dt:.0f} | {r['wall_per_sim']:.1f} | {r['cpu_per_sim']:.1f} | {q} | {p} | "
                     f"{' | '.join(dF)} | {rm} |")
    split = [(label, r) for label, r in cases.items() if "contact_ms_mean" in r]
    if split:
        lines += ["", "Contact work per step at every 10th logged state (CPU ms, best of 3; SAP = contact results − "
                      "query):", "", "| case | polygons (mean) | query ms | SAP ms | contact results ms | "
                      "query µs / polygon | SAP µs / polygon |", "|---|---|---|---|---|---|---|"]
        for label, r in split:
            n = r["polygons_mean"]
            lines.append(f"| {label} | {n:.0f} | {r['query_ms_mean']:.1f} | {r['sap_ms_mean']:.1f} | "
                         f"{r['contact_ms_mean']:.1f} | {r['query_ms_mean'] / n * 1e3:.2f} | "
                         f"{r['sap_ms_mean'] / n * 1e3:.2f} |")
    fit = report.get("per_polygon")
    if fit:
        lines += ["", f"Least-squares lines over {fit['samples']} samples ({fit['polygons_min']}–"
                      f"{fit['polygons_max']} polygons): " + "; ".join(
                          f"{k} {fit[k]['intercept_ms']:.2f} ms + {fit[k]['us_per_polygon']:.2f} µs × polygons "
                          f"(RMS residual {fit[k]['rms_residual_ms']:.2f} ms)" for k in ("query", "sap", "contact"))]
    prof = report.get("profile")
    if prof and "error" not in prof:
        sim = prof["simulated_s"]
        lines += ["", f"Profile (cProfile, shipped meshes, {sim:.3f} s simulated, wall {prof['profiled_wall_s']:.1f} s = "
                      f"{prof['profiled_wall_s'] / sim:.1f} s / sim s):", "",
                  "| part | s per simulated s |", "|---|---|",
                  f"| Drake C++ inside AdvanceTo (discrete solve + hydroelastic query) | {prof['drake_cxx_s'] / sim:.1f} |",
                  f"| of which the hydroelastic query alone (measured separately, {prof['query_ms_mean']:.1f} ms per "
                  f"step, {prof['polygons_mean']:.0f} polygons) | {prof['query_s_estimate'] / sim:.1f} |"]
        for module, t in prof["python_callbacks_s"].items():
            if t / sim >= 0.05:
                lines.append(f"| Python: {module} (cumulative, incl. nested) | {t / sim:.2f} |")
        sp = prof.get("split_ms")
        if sp:
            lines += ["", "Same run's states without the profiler (CPU ms; per 1 ms step unless stated):", "",
                      "| part | ms |", "|---|---|",
                      f"| contact results = hydroelastic query + SAP solve (one step's contact work) | "
                      f"{sp['contact_results']:.1f} |",
                      f"| of which the hydroelastic query | {sp['query']:.1f} |",
                      f"| knee contact reporter, per log event (every simulation.log_period) | {sp['reporter']:.1f} |",
                      f"| muscle system outputs (paths + elastic tendon) | {sp['muscles']:.2f} |",
                      f"| ligament forces (148 bundles) | {sp['ligaments']:.2f} |"]
    for key, prof in report.items():
        if key.startswith("profile") and isinstance(prof, dict) and "calls_per_step" in prof:
            lines += ["", f"Calls per plant step (cProfile, `{prof['scenario']}`, {prof['simulated_s']:.3f} s):", "",
                      "| call | per step |", "|---|---|"]
            lines += [f"| {what} | {n:.2f} |" for what, n in prof["calls_per_step"].items()]
            sp = prof.get("split_ms")
            if sp and key != "profile":
                lines += ["", "CPU ms without the profiler: " + ", ".join(f"{k} {v:.2f}" for k, v in sp.items())]
    return "\n".join(lines) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=REPO / "results" / "knee_speed")
    p.add_argument("--duration", type=float, default=0.3)
    p.add_argument("--edges", type=float, nargs="+", default=[1.5, 2.0, 3.0, 4.0, 5.0, 6.0],
                   help="implant mesh edge lengths [mm]; the smallest is the reference")
    p.add_argument("--no-2ms", action="store_true", help="skip the contact case at a 2 ms step")
    p.add_argument("--no-hinge", action="store_true", help="skip the two hinge-knee cases")
    p.add_argument("--mixed", type=parse_mixed, nargs="*", default=[], metavar="R:C",
                   help="one-side re-meshing: rigid femoral condyles at R mm, compliant inserts and button at C mm")
    p.add_argument("--profile", action="store_true")
    p.add_argument("--profile-duration", type=float, default=0.1)
    p.add_argument("--profile-scenario", type=Path, nargs="*", default=[],
                   help="also profile these scenarios (calls per step, CPU split), e.g. "
                        "diagrams/gait_ps_ss1_contact_so.yaml")
    p.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        kind, kwargs = a.worker[0], json.loads(a.worker[1])
        print(json.dumps(run_case(**kwargs) if kind == "case" else profile_case(**kwargs)))
        return
    run(out=a.out, duration=a.duration, edges=tuple(a.edges), contact_2ms=not a.no_2ms, profile=a.profile,
        profile_duration=a.profile_duration, mixed=tuple(a.mixed), hinge=not a.no_hinge,
        profile_scenarios=tuple(a.profile_scenario))


if __name__ == "__main__":
    main()
