"""Comparisons of a run with independent references (e.g. OpenSim static optimization muscle forces)."""

from __future__ import annotations

import numpy as np

from drake_limb.io.storage import read_storage
from drake_limb.simulation.metrics import pearson, rmse


def compare_muscle_forces(time: np.ndarray, muscles: list[str], forces: np.ndarray, reference_file) -> dict:
    """Per muscle: RMS difference [N], Pearson ρ and both peaks, over the overlap of the two time ranges.

    The reference (an OpenSim ``.sto`` with one column per muscle, e.g. StaticOptimization_force.sto) is linearly
    interpolated to the run's samples. Muscles missing in the reference are listed under ``missing``.
    """
    ref = read_storage(reference_file)
    inside = (time >= ref.time[0]) & (time <= ref.time[-1])
    out, missing = {}, []
    for i, m in enumerate(muscles):
        if not ref.has(m):
            missing.append(m)
            continue
        r = np.interp(time[inside], ref.time, ref.column(m))
        f = forces[inside, i]
        out[m] = {"rms_difference_N": rmse(f, r), "pearson_rho": pearson(f, r) if np.std(r) > 0 else None,
                  "peak_N": float(f.max()), "reference_peak_N": float(r.max())}
    rhos = [v["pearson_rho"] for v in out.values() if v["pearson_rho"] is not None]
    return {"reference": str(reference_file), "window_s": [float(time[inside][0]), float(time[inside][-1])],
            "muscles": out, "missing": missing, "median_pearson_rho": float(np.median(rhos)) if rhos else None}


def reserve_by_phase(time: np.ndarray, reserve: np.ndarray, tracked: list[str], events: dict) -> dict:
    """RMS and peak reserve moment per coordinate within the phases split at the event times (sorted)."""
    bounds = [("start", float(time[0]))] + sorted(((k, float(v)) for k, v in events.items()), key=lambda kv: kv[1])
    bounds.append(("end", float(time[-1])))
    phases = {}
    for (n0, t0), (n1, t1) in zip(bounds[:-1], bounds[1:]):
        sel = (time >= t0) & (time <= t1)
        if not sel.any():
            continue
        phases[f"{n0}-{n1}"] = {c: {"rms": float(np.sqrt(np.mean(reserve[sel, j] ** 2))),
                                    "peak": float(np.max(np.abs(reserve[sel, j])))}
                                for j, c in enumerate(tracked)}
    return phases


def compare_activations_with_emg(time: np.ndarray, muscles: list[str], activation: np.ndarray, emg_file,
                                 emg_map, *, time_offset: float = 0.0, highpass_hz: float = 30.0,
                                 lowpass_hz: float = 4.0) -> dict:
    """Per muscle with EMG: Pearson ρ and RMS difference between the model's activation and the processed EMG
    (Razu & Guess 2018 linear envelope, normalized to the trial's peak: METHODS §3) on the run's time base.

    emg_file: a ``.c3d`` (analog channels) or ``.sto``/``.mot``/``.csv`` table; emg_map: a table in
    ``models/emg_maps/`` (name or path) mapping channels to muscles. Shape only: an envelope normalized to its own
    peak is not an activation level, so ρ is the meaningful number; the RMS difference is given for completeness.
    """
    from drake_limb.emg.muscle_signals import emg_excitations

    u = emg_excitations(time, muscles, emg_file, emg_map, time_offset=time_offset, highpass_hz=highpass_hz,
                        lowpass_hz=lowpass_hz)
    out = {}
    for i, m in enumerate(muscles):
        if np.all(np.isfinite(u[:, i])):
            a = activation[:, i]
            out[m] = {"pearson_rho": pearson(a, u[:, i]), "rms_difference": rmse(a, u[:, i])}
    rhos = [v["pearson_rho"] for v in out.values()]
    return {"emg": str(emg_file), "map": str(emg_map), "muscles": out, "without_emg": [m for m in muscles if m not in out],
            "median_pearson_rho": float(np.median(rhos)) if rhos else None}


def compare_ground_reaction(time: np.ndarray, predicted: np.ndarray, measured: np.ndarray, body_weight: float, *,
                            vertical_axis: int = 1, contact_N: float = 20.0, cop_load_BW: float = 0.1) -> dict:
    """Predicted (shoe contact) against measured GRF rows (T, 9: force, CoP, free moment), on the run's samples.

    RMSE per component [N and BW] over the stance (either vertical force > ``contact_N``, the scenario's toe-off
    threshold) and over the whole window; free-moment RMSE [N m] (vertical component); CoP path error during
    stance: the horizontal distance between the CoPs where both vertical forces exceed ``cop_load_BW`` body weights
    (the CoP is ill-defined at small loads) — RMS, mean and max [m] — and the RMSE per horizontal axis.
    """
    p, m = np.nan_to_num(np.asarray(predicted, dtype=float)), np.asarray(measured, dtype=float)
    v = vertical_axis
    stance = (p[:, v] > contact_N) | (m[:, v] > contact_N)
    names = ("x", "y", "z")
    out = {"body_weight_N": body_weight, "stance_samples": int(stance.sum()), "contact_threshold_N": contact_N}
    for label, sel in (("stance", stance), ("window", np.ones(len(time), bool))):
        if not sel.any():
            continue
        out[f"force_rmse_N_{label}"] = {names[i]: rmse(p[sel, i], m[sel, i]) for i in range(3)}
        out[f"force_rmse_BW_{label}"] = {names[i]: rmse(p[sel, i], m[sel, i]) / body_weight for i in range(3)}
        out[f"free_moment_rmse_Nm_{label}"] = rmse(p[sel, 6 + v], m[sel, 6 + v])
    if stance.any():
        out["force_pearson_rho_stance"] = {names[i]: pearson(p[stance, i], m[stance, i])
                                           for i in range(3) if np.std(m[stance, i]) > 0 and np.std(p[stance, i]) > 0}
        out["peak_vertical_N"] = {"predicted": float(p[:, v].max()), "measured": float(m[:, v].max())}
    loaded = (p[:, v] > cop_load_BW * body_weight) & (m[:, v] > cop_load_BW * body_weight)
    cop_p, cop_m = np.asarray(predicted, dtype=float)[:, 3:6], m[:, 3:6]
    loaded &= np.all(np.isfinite(cop_p), axis=1)
    if loaded.any():
        horizontal = [i for i in range(3) if i != v]
        d = np.linalg.norm(cop_p[loaded][:, horizontal] - cop_m[loaded][:, horizontal], axis=1)
        out["cop_path_error_m"] = {"rms": float(np.sqrt(np.mean(d ** 2))), "mean": float(d.mean()),
                                   "max": float(d.max()), "samples": int(loaded.sum()),
                                   "load_threshold_BW": cop_load_BW,
                                   **{f"rmse_{names[i]}": rmse(cop_p[loaded, i], cop_m[loaded, i]) for i in horizontal}}
    in_contact = p[:, v] > contact_N
    measured_contact = m[:, v] > contact_N
    if in_contact.any() and measured_contact.any():
        out["contact_times_s"] = {"predicted": [float(time[in_contact][0]), float(time[in_contact][-1])],
                                  "measured": [float(time[measured_contact][0]), float(time[measured_contact][-1])]}
    return out
