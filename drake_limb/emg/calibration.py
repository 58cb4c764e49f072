"""EMG-to-activation gains when no maximal-voluntary-contraction (MVC) trial exists (strategy D, METHODS §5).

Normalising each envelope to its own peak in the trial (``processing.normalize`` with maximum=None) says every
muscle reaches full activation at its EMG peak during walking; for gait that is wrong by a factor of 2–10 (peak
walking EMG is ~10–50 % of MVC for most leg muscles) and, with the ±0.1 bounds of the EMG-assisted static
optimization, forces co-contraction the inverse dynamics does not need. EMG-driven models calibrate the
EMG-to-activation scale instead (Lloyd & Besier 2003, J Biomech 36:765; Sartori et al. 2012, PLoS ONE 7:e52618:
per-channel gains, fitted on a calibration set of trials, then assessed on others). Here, per channel c, a gain
g_c ≥ 0 (the channel's maximum becomes peak_c / g_c) chosen so that the scaled envelopes best agree, in least
squares, with an unconstrained minimum-effort static optimization (Σa², bounds [0.02, 1], no EMG) on the frames of
a CALIBRATION window of the trial:

    g = argmin_{g ≥ 0}  Σ_{t ∈ cal} Σ_{m with EMG} ( Σ_c W_mc g_c ẽ_c(t) − a_m^SO(t) )²            (NNLS)

ẽ_c: the envelope normalised to the trial's peak; W: the muscle → channel table (row m averages the muscle's
channels, ``mapping``), so a channel that drives several units (gmax → glmax1..3) gets one gain fitted to all of
them and a unit averaging two channels (vasint = mean(VM, VL)) constrains both. The EMG keeps the timing and the
relative amplitude within a channel (the bounds follow its shape); the SO supplies only one scale per channel,
from the calibration frames alone. The result reports the fit on the calibration frames and on the held-out
frames separately (RMSE and Pearson ρ of the scaled EMG vs the SO, per muscle).

Bad input raises InputError: no frames in the calibration window; a channel whose envelope inside the window
never exceeds ``min_signal`` of its trial peak (its gain would be unidentifiable: there is no signal to scale).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls

from drake_limb.errors import InputError

DEFAULT_MIN_SIGNAL = 0.05  # of the channel's trial peak, inside the calibration window


@dataclass(frozen=True)
class ChannelEnvelopes:
    """Channel envelopes on a time base and the muscle → channel averaging matrix.

    time (T,); labels (C,); envelopes (T, C), each normalised to its peak in the trial; muscles (n,);
    weights (n, C): row m = 1/|C_m| on the muscle's channels (all zero for a muscle without EMG).
    """

    time: np.ndarray
    labels: tuple[str, ...]
    envelopes: np.ndarray
    muscles: tuple[str, ...]
    weights: np.ndarray

    @property
    def has_emg(self) -> np.ndarray:
        """(n,) mask of the muscles with at least one channel."""
        return self.weights.sum(axis=1) > 0

    def excitations(self, gains=None) -> np.ndarray:
        """(T, n) u_m(t) = Σ_c W_mc g_c ẽ_c(t) (g = 1: normalised to the trial's peak); NaN for no EMG."""
        g = np.ones(len(self.labels)) if gains is None else np.asarray(gains, dtype=float)
        u = (self.envelopes * g) @ self.weights.T
        u[:, ~self.has_emg] = np.nan
        return u


def averaging_weights(table: dict, muscles: Sequence[str], labels: Sequence[str]) -> np.ndarray:
    """(n, C) W with W_mc = 1/|C_m| for c in the muscle's channels ``table[m]`` (``EmgMap.muscles``)."""
    col = {c: j for j, c in enumerate(labels)}
    W = np.zeros((len(muscles), len(labels)))
    for i, m in enumerate(muscles):
        chans = table.get(m, ())
        for c in chans:
            if c not in col:
                raise InputError(f"EMG calibration: muscle {m!r} uses channel {c!r}, not among the envelopes "
                                 f"{list(labels)}.")
            W[i, col[c]] = 1.0 / len(chans)
    return W


@dataclass(frozen=True)
class EmgCalibration:
    """gains (C,) per channel (``labels``); maxima (C,) = trial peak / gain in units of the trial peak (1 / g);
    window [t0, t1] [s]; calibration (T,) mask of the calibration frames; per muscle with EMG (n,), NaN otherwise:
    rmse_calibration, rmse_held_out (scaled EMG vs the reference activations), rho_calibration, rho_held_out."""

    labels: tuple[str, ...]
    gains: np.ndarray
    window: tuple[float, float]
    calibration: np.ndarray
    rmse_calibration: np.ndarray
    rmse_held_out: np.ndarray
    rho_calibration: np.ndarray
    rho_held_out: np.ndarray

    @property
    def maxima(self) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return 1.0 / self.gains

    def summary(self) -> dict:
        """Plain-data summary (for logs / JSON)."""
        return {"window_s": list(self.window), "frames": int(self.calibration.sum()),
                "gains": {c: float(g) for c, g in zip(self.labels, self.gains)}}


def _rho(x, y):
    if len(x) < 2 or np.std(x) == 0 or np.std(y) == 0:
        return np.nan
    return float(np.corrcoef(x, y)[0, 1])


def calibrate_gains(emg: ChannelEnvelopes, reference: np.ndarray, window: Sequence[float], *,
                    reference_time=None, min_signal: float = DEFAULT_MIN_SIGNAL) -> EmgCalibration:
    """Per-channel gains g ≥ 0 (module docstring) fitting ``emg.excitations(g)`` to ``reference`` (T_ref, n)
    activations on the frames of ``emg.time`` inside ``window`` = [t0, t1] [s].

    reference: the minimum-effort SO activations at ``reference_time`` (default ``emg.time``; the rows must be
    frames of ``emg.time``, e.g. the calibration frames only).
    """
    t = np.asarray(emg.time, dtype=float)
    try:
        t0, t1 = (float(w) for w in window)
    except (TypeError, ValueError):
        raise InputError(f"EMG calibration window must be [t0, t1] in seconds, got {window!r}.") from None
    if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
        raise InputError(f"EMG calibration window [{t0:g}, {t1:g}] s must have t1 > t0.")
    cal = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if not cal.any():
        raise InputError(f"EMG calibration window [{t0:g}, {t1:g}] s holds no frames of the trial "
                         f"[{t[0]:g}, {t[-1]:g}] s; choose a window inside the trial "
                         f"(controller.emg.calibration_window).")
    ref = np.asarray(reference, dtype=float)
    rt = t if reference_time is None else np.asarray(reference_time, dtype=float)
    if ref.shape != (len(rt), len(emg.muscles)):
        raise InputError(f"EMG calibration: reference activations {ref.shape} must be (frames={len(rt)}, "
                         f"muscles={len(emg.muscles)}).")
    idx = np.searchsorted(t, rt)
    idx = np.clip(idx, 0, len(t) - 1)
    if not np.allclose(t[idx], rt, atol=1e-9):
        raise InputError("EMG calibration: the reference activations' times are not frames of the EMG time base.")
    rows = cal[idx]
    if not rows.any():
        raise InputError(f"EMG calibration: no reference frame lies in the window [{t0:g}, {t1:g}] s.")
    used = emg.weights.sum(axis=0) > 0
    inside = emg.envelopes[cal]
    for j in np.flatnonzero(used):
        peak = float(np.max(inside[:, j]))
        if not (np.isfinite(peak) and peak > min_signal):
            raise InputError(f"EMG channel {emg.labels[j]!r} has no signal in the calibration window "
                             f"[{t0:g}, {t1:g}] s (envelope ≤ {peak:.3g} of its trial peak, limit {min_signal:g}): "
                             f"its gain cannot be calibrated there; choose a window where the muscle is active.")
    has = emg.has_emg
    E = emg.envelopes[idx[rows]]  # (Tc, C)
    A = ref[rows][:, has]  # (Tc, m)
    W = emg.weights[has]  # (m, C)
    # Row (t, m) of the design matrix: W_m· ⊙ ẽ(t) → Σ_c W_mc ẽ_c(t) g_c.
    design = (E[:, None, :] * W[None, :, :]).reshape(-1, E.shape[1])
    g = np.zeros(E.shape[1])
    if used.any():
        g[used], _ = nnls(design[:, used], A.reshape(-1))
    scaled = emg.excitations(g)[idx]
    n = len(emg.muscles)
    out = {k: np.full(n, np.nan) for k in ("rc", "rh", "pc", "ph")}
    for i in np.flatnonzero(has):
        for part, (kr, kp) in ((rows, ("rc", "pc")), (~rows, ("rh", "ph"))):
            if part.any():
                d = scaled[part, i] - ref[part, i]
                out[kr][i] = float(np.sqrt(np.mean(d * d)))
                out[kp][i] = _rho(scaled[part, i], ref[part, i])
    return EmgCalibration(labels=emg.labels, gains=g, window=(t0, t1), calibration=cal,
                          rmse_calibration=out["rc"], rmse_held_out=out["rh"], rho_calibration=out["pc"],
                          rho_held_out=out["ph"])
