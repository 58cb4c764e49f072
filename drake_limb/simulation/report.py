"""report.md of a run: the summary's numbers as tables, with the run's plots — written beside summary.json.

Every number is read from the summary dict the same run writes, so the report and summary.json cannot disagree.
"""

from __future__ import annotations

from pathlib import Path


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] * len(header)) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def _f(x, digits=2) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def run_report(summary: dict, images: list[str]) -> str:
    """Markdown of a run summary (``SimulationLog.summary()`` plus the extras ``drake-limb run`` adds)."""
    s = summary
    parts = [f"# Run `{s['scenario']}`", "",
             f"Window {s['window_s'][0]:.3f}–{s['window_s'][1]:.3f} s ({s['simulated_time_s']:.3f} s); "
             f"wall time {s['wall_time_s']:.2f} s" + (f" ({s['wall_s_per_simulated_s']:.2f} s per simulated s)"
                                                      if s.get("wall_s_per_simulated_s") else "") +
             f"; body weight {s['body_weight_N']:.0f} N.", ""]
    rmse, peak = s["tracking_rmse_deg"], s["tracking_max_error_deg"]
    reserve = s.get("reserve_moment_Nm", {})
    parts += ["## Tracking", "", _table(["coordinate", "RMSE [deg]", "max error [deg]", "reserve RMS [N m]",
                                         "reserve peak [N m]"],
                                        [[c, _f(rmse[c], 3), _f(peak[c], 3), _f(reserve.get(c, {}).get("rms"), 1),
                                          _f(reserve.get(c, {}).get("peak"), 1)] for c in rmse]), ""]
    history = s.get("so_residual_rms_Nm")
    if history:  # controller.so.residual_iterations (simulation/simulate.py)
        coords = list(history[0])
        parts += ["## Residual iterations", "", "PD residual RMS [N m] per run; the results are those of run "
                  f"{s['so_residual_run'] + 1} (the smallest fed-back residual).", "",
                  _table(["run"] + coords, [[str(k + 1) + (" (kept)" if k == s["so_residual_run"] else "")]
                                            + [_f(r[c], 2) for c in coords] for k, r in enumerate(history)]), ""]
    forces = s["peak_muscle_force_N"]
    parts += ["## Muscles", "", f"Muscle-stress criterion U: peak {s['muscle_stress_criterion_Pa']['peak'] / 1e3:.0f} "
              f"kPa, mean {s['muscle_stress_criterion_Pa']['mean'] / 1e3:.0f} kPa.", ""]
    ref = (s.get("muscle_forces_vs_reference") or {}).get("muscles", {})
    emg = (s.get("activations_vs_emg") or {}).get("muscles", {})
    parts += [_table(["muscle", "peak force [N]", "peak [BW]", "reference peak [N]", "ρ force vs reference",
                      "ρ activation vs EMG"],
                     [[m, _f(forces[m], 0), _f(s["peak_muscle_force_BW"][m]),
                       _f(ref.get(m, {}).get("reference_peak_N"), 0), _f(ref.get(m, {}).get("pearson_rho")),
                       _f(emg.get(m, {}).get("pearson_rho"))] for m in forces]), ""]
    knee = s.get("knee_contact")
    if knee:
        parts += ["## Knee contact", "", _table(["", "medial", "lateral", "total", "patellofemoral"], [
            ["peak force [BW]"] + [_f(knee[f"peak_{k}_BW"]) for k in ("medial", "lateral", "total", "patellofemoral")],
            ["peak area [mm²]", _f(knee["peak_contact_area_mm2"]["medial"], 0),
             _f(knee["peak_contact_area_mm2"]["lateral"], 0), "", _f(knee["peak_contact_area_mm2"]["patellofemoral"], 0)],
            ["peak pressure [MPa]", _f(knee["peak_pressure_MPa"]["medial"], 1),
             _f(knee["peak_pressure_MPa"]["lateral"], 1), "", _f(knee["peak_pressure_MPa"]["patellofemoral"], 1)]]),
            ""]
        measured = s.get("knee_forces_vs_measured") or {}
        if "skipped" in measured:
            parts += [f"Not compared with the measured knee forces: {measured['skipped']}.", ""]
        elif measured:
            parts += ["Against the measured knee forces:", "",
                      _table(["", "RMSE [N]", "RMSE [BW]", "ρ²", "R²", "peak [N]", "measured peak [N]"],
                             [[k, _f(v["rmse_N"], 0), _f(v["rmse_BW"]), _f(v["pearson_rho2"]), _f(v["r_squared"]),
                               _f(v["peak_N"], 0), _f(v["measured_peak_N"], 0)] for k, v in measured.items()]), ""]
    grf = s.get("ground_reaction_vs_measured")
    if grf and "force_rmse_BW_stance" in grf:
        cop = grf.get("cop_path_error_m", {})
        parts += ["## Ground reaction (predicted by shoe contact vs measured)", "",
                  _table(["", "x", "y", "z"],
                         [["stance RMSE [BW]"] + [_f(grf["force_rmse_BW_stance"][k], 3) for k in "xyz"],
                          ["stance RMSE [N]"] + [_f(grf["force_rmse_N_stance"][k], 1) for k in "xyz"],
                          ["window RMSE [BW]"] + [_f(grf["force_rmse_BW_window"][k], 3) for k in "xyz"]]), "",
                  f"Free moment RMSE in stance {_f(grf['free_moment_rmse_Nm_stance'], 2)} N m; CoP path error "
                  f"(both loads > {cop.get('load_threshold_BW', 0.1):.1f} BW) RMS {_f(1e3 * cop['rms'], 1) if cop else '–'}"
                  f" mm, max {_f(1e3 * cop['max'], 1) if cop else '–'} mm.", ""]
        dev = s.get("prescribed_deviation_deg_or_mm") or {}
        if dev:
            parts += ["Prescribed coordinates vs the trial (max; deg, mm for translations): "
                      + ", ".join(f"{c} {_f(v['max'], 1)}" for c, v in dev.items()) + ".", ""]
    parts += ["## Plots", ""] + [f"![{Path(p).stem}]({p})" for p in images] + [""]
    return "\n".join(parts)
