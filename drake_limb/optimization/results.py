"""Outputs of ``drake-limb optimize``: the same files as ``run`` plus the solver report and the comparison with
strategy A — written whole or not at all (a hidden folder beside ``out``, moved into place when complete; the
pattern of ``drake_limb.simulation.results``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_limb.optimization.transcription import CollocationSolution
from drake_limb.simulation.metrics import pearson, rmse
from drake_limb.simulation.results import write_results
from drake_limb.simulation.simulate import SimulationLog


def solution_log(sol: CollocationSolution, gp, name: str) -> SimulationLog:
    """The collocation solution as a ``SimulationLog`` at the knots (so ``run``'s tables and plots apply):
    moment_command = the inverse-dynamics moments the muscles and reserves supply; prescribed_actuation = the
    generalized forces the prescribed motion supplies (inverse dynamics at the solution)."""
    limb, dyn, trial, problem = gp.limb, gp.dynamics, gp.trial, gp.problem
    coords = limb.coordinates
    q = np.stack([sol.q_full[:, limb.q_index(c)] for c in coords], axis=1)
    vdot_full = problem.vdot_full.copy()
    vdot_full[:, dyn.vi] = sol.vdot
    pv = [limb.v_index(c) for c in limb.prescribed]
    grf = problem.grf if problem.grf is not None else np.zeros((len(sol.times), 9))
    prescribed = np.array([dyn.inverse_dynamics(sol.q_full[i], sol.v_full[i], vdot_full[i], grf[i])[pv]
                           for i in range(len(sol.times))])
    return SimulationLog(
        scenario=name, time=sol.times, coordinates=coords, q=q, q_reference=trial.q(sol.times),
        plant_state=np.hstack([sol.q_full, sol.v_full]), tracked=list(sol.tracked), muscles=list(sol.muscles),
        activation=sol.activation, excitation=sol.excitation, tendon_force=sol.muscle_force,
        norm_fiber_length=sol.norm_fiber_length, moment_command=sol.inverse_dynamics, reserve_moment=sol.reserve,
        prescribed=list(limb.prescribed), prescribed_actuation=prescribed, grf=grf, pcsa=gp.model.pcsa(),
        body_weight=gp.model.mass * 9.80665, wall_time=sol.solve_time)


def compare_with_strategy_a(sol: CollocationSolution, log_a) -> dict:
    """Per muscle, at the knots (strategy A interpolated): RMS force difference [N], Pearson ρ of forces and of
    activations (None where a series is constant), peak forces of both; tracking RMSE [deg] of both."""
    t = sol.times
    out = {"muscles": {}, "window_s": [float(t[0]), float(t[-1])]}
    for j, m in enumerate(sol.muscles):
        i = log_a.muscles.index(m)
        fa = np.interp(t, log_a.time, log_a.tendon_force[:, i])
        aa = np.interp(t, log_a.time, log_a.activation[:, i])
        f, a = sol.muscle_force[:, j], sol.activation[:, j]

        def rho(x, y):
            return pearson(x, y) if np.std(x) > 1e-9 and np.std(y) > 1e-9 else None
        out["muscles"][m] = {"rms_force_difference_N": rmse(f, fa), "force_pearson": rho(f, fa),
                             "activation_pearson": rho(a, aa), "peak_force_N": float(f.max()),
                             "peak_force_strategy_a_N": float(fa.max())}
    q_ref = np.stack([np.interp(t, log_a.time, log_a.q_reference[:, log_a.coordinates.index(c)])
                      for c in sol.tracked], axis=1)
    qa = np.stack([np.interp(t, log_a.time, log_a.q[:, log_a.coordinates.index(c)]) for c in sol.tracked], axis=1)
    out["tracking_rmse_deg"] = {c: {"collocation": float(np.degrees(rmse(sol.q[:, k], q_ref[:, k]))),
                                    "strategy_a": float(np.degrees(rmse(qa[:, k], q_ref[:, k])))}
                                for k, c in enumerate(sol.tracked)}
    rho = [d["force_pearson"] for d in out["muscles"].values() if d["force_pearson"] is not None]
    out["mean_force_pearson"] = float(np.mean(rho)) if rho else None
    out["mean_rms_force_difference_N"] = float(np.mean([d["rms_force_difference_N"] for d in out["muscles"].values()]))
    return out


def plot_comparison(sol: CollocationSolution, log_a, comparison: dict, path: Path) -> None:
    from drake_limb.simulation.plots import _grid, plt

    fig, axes = _grid(len(sol.muscles))
    inside = (log_a.time >= sol.times[0] - 1e-9) & (log_a.time <= sol.times[-1] + 1e-9)
    for ax, (j, m) in zip(axes, enumerate(sol.muscles)):
        ax.plot(sol.times, sol.muscle_force[:, j], "C0.-", lw=1.2, ms=3, label="collocation")
        ax.plot(log_a.time[inside], log_a.tendon_force[inside, log_a.muscles.index(m)], "C1", lw=1.0,
                label="strategy A")
        c = comparison["muscles"][m]
        rho = "n/a" if c["force_pearson"] is None else f"{c['force_pearson']:.2f}"
        ax.set_title(f"{m}: RMS Δ {c['rms_force_difference_N']:.0f} N, ρ {rho}", fontsize=8)
    axes[0].legend(fontsize=7)
    fig.supylabel("tendon force [N]")
    fig.supxlabel("time [s]")
    fig.suptitle("muscle forces: direct collocation vs strategy A (same window)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_optimization_results(sol: CollocationSolution, gp, out, *, log_a=None, rotational: set[str],
                               plots: bool = True, sto: bool = True, csv: bool = True,
                               extra_summary: dict | None = None) -> dict:
    """Write summary.json (run's summary + ``optimization`` report + ``comparison_with_strategy_a``), the
    time series (.sto/.csv; elastic tendon: also ``tendon_states``: F̃ᵀ, dF̃ᵀ, fiber length and velocity) and
    plots (tracking, activations, forces, comparison) into ``out``, whole or not at all.
    Written also when the solver failed (``optimization.success`` false, status and largest violations)."""
    log = solution_log(sol, gp, gp.scenario.name)
    comparison = compare_with_strategy_a(sol, log_a) if log_a is not None else None
    extra = {"wall_s_per_simulated_s": None,  # a solve, not a simulation: see optimization.solve_time_s
             "optimization": sol.report(), **(extra_summary or {})}
    if comparison is not None:
        extra["comparison_with_strategy_a"] = comparison
    states = {**{f"{c}_speed": sol.v[:, k] for k, c in enumerate(sol.tracked)},
              **{f"{c}_acceleration": sol.vdot[:, k] for k, c in enumerate(sol.tracked)},
              **{f"{c}_muscle_moment": sol.muscle_moment[:, k] for k, c in enumerate(sol.tracked)}}
    series = {"collocation_states": states}
    if sol.norm_tendon_force is not None:   # elastic tendon: F̃ᵀ, dF̃ᵀ [1/s], l_M [m], ṽ_M per muscle
        tendon = {}
        for j, m in enumerate(sol.muscles):
            tendon[f"{m}_norm_tendon_force"] = sol.norm_tendon_force[:, j]
            tendon[f"{m}_norm_tendon_force_rate"] = sol.norm_tendon_force_rate[:, j]
            tendon[f"{m}_fiber_length"] = sol.fiber_length[:, j]
            tendon[f"{m}_norm_fiber_velocity"] = sol.norm_fiber_velocity[:, j]
        series["tendon_states"] = tendon
    plots_more = ([lambda folder: plot_comparison(sol, log_a, comparison, folder / "comparison_strategy_a.png")]
                  if comparison is not None else [])
    summary = write_results(log, out, rotational=rotational, plots=plots, sto=sto, csv=csv, extra_summary=extra,
                            extra_series=series, extra_plots=plots_more)
    return summary
