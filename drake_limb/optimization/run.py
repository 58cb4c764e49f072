"""``drake-limb optimize SCENARIO.yaml --out DIR``: solve the scenario's collocation problem and write results."""

from __future__ import annotations

from drake_limb.optimization.results import write_optimization_results
from drake_limb.optimization.tracking import (OptimizationSpec, build_gait_problem, collocation_tendon,
                                              load_optimization_scenario, strategy_a_log, warm_start_from_log)

TENDON = {"rigid": "rigid tendon",
          "elastic": "elastic tendon (De Groote 2016 implicit: normalized tendon force state, its rate a variable, "
                     "fiber equilibrium at every knot)"}
TRANSCRIPTION = ("trapezoidal direct collocation, implicit multibody dynamics (inverse-dynamics residual of the "
                 "tracked coordinates at every knot), De Groote smooth activation dynamics, {tendon}; "
                 "prescribed coordinates eliminated (filtered trial)")


def optimize(scenario_path, out, *, overrides: dict | None = None, spec: OptimizationSpec | None = None,
             quiet: bool = False) -> dict:
    """Solve and write ``out`` (whole, also when the solver fails: see ``summary["optimization"]``).
    ``overrides``: dotted fields (``optimization.knots``…); ``spec`` replaces the optimization block."""
    scenario, file_spec = load_optimization_scenario(scenario_path, overrides)
    spec = spec or file_spec
    gp = build_gait_problem(scenario, spec)
    log_a = strategy_a_log(scenario, spec)
    if spec.warm_start == "strategy_a":
        warm_start_from_log(gp, log_a)
    sol = gp.problem.solve(spec.solver, tolerance=spec.tolerance, max_iterations=spec.max_iterations)
    rotational = {c.name for c in gp.model.description.coordinates if c.is_rotation}
    out_opts = scenario.get("output")
    summary = write_optimization_results(
        sol, gp, out, log_a=log_a, rotational=rotational, plots=bool(out_opts.get("plots", True)),
        sto=bool(out_opts.get("sto", True)), csv=bool(out_opts.get("csv", True)),
        extra_summary={"transcription": TRANSCRIPTION.format(tendon=TENDON[gp.dynamics.tendon]),
                       "optimization_settings": {
            "window_s": list(spec.window), "knots": spec.knots, "weights": vars(spec.weights),
            "reserve_limit_Nm": spec.reserve_limit, "solver": spec.solver, "tolerance": spec.tolerance,
            "max_iterations": spec.max_iterations, "warm_start": spec.warm_start,
            "activation_bounds": list(spec.activation_bounds), "prescribe_tracked": spec.prescribe_tracked,
            "tendon": collocation_tendon(scenario, spec)}})
    if not quiet:
        print(format_report(summary))
        print(f"results written to {out}")
    return summary


def format_report(summary: dict) -> str:
    o = summary["optimization"]
    terms = ", ".join(f"{k} {v:.4g}" for k, v in o["objective_terms"].items() if not isinstance(v, dict))
    lines = [f"{summary['scenario']}: {o['solver']} {'converged' if o['success'] else 'FAILED'}: {o['status']}",
             f"  {o['knots']} knots, solve time {o['solve_time_s']:.1f} s, iterations {o['iterations']}, "
             f"function evaluations {o['function_evaluations']}",
             f"  objective {o['objective']:.5g} ({terms})"]
    worst = o["largest_violations"][0] if o["largest_violations"] else None
    if worst is not None:
        lines.append(f"  largest constraint violation: {worst['constraint']} {worst['label']} at knot {worst['knot']}"
                     f" (t = {worst['time']:.3f} s): {worst['violation']:.3g} {worst['unit']}")
    rmse = ", ".join(f"{c} {v:.3f}" for c, v in summary["tracking_rmse_deg"].items())
    lines.append(f"  tracking RMSE [deg]: {rmse}")
    comp = summary.get("comparison_with_strategy_a")
    if comp:
        rho = comp["mean_force_pearson"]
        lines.append(f"  vs strategy A: mean RMS force difference {comp['mean_rms_force_difference_N']:.0f} N, "
                     f"mean force Pearson {'n/a' if rho is None else f'{rho:.2f}'}")
    return "\n".join(lines)
