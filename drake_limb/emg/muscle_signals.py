"""EMG turned into per-muscle signals on a simulation's time base (read → process → map to muscles).

* ``emg_excitations``: the Razu & Guess 2018 linear envelope (high-pass 30 Hz, rectify, low-pass 4 Hz, normalized
  to the trial's peak) — strategy B's feedforward and the comparison of activations with EMG.
* ``emg_channel_envelopes``: the same envelopes per channel with the muscle → channel averaging matrix, for the
  EMG-to-activation gain calibration of strategy D (``drake_limb.emg.calibration``) when no MVC trial exists.
* ``emg_rms_activations``: E_RMS(t) = sqrt(1/T ∫_{t−T/2}^{t+T/2} EMG² dt) of the high-passed (30 Hz) signal,
  A = E_RMS / max E_RMS per channel, shifted later by the electromechanical delay (20 ms) — strategy C's
  predefined activations (METHODS §4).
Muscles map to channels by a table of ``models/emg_maps/`` (mean of the muscle's channels).
"""

from __future__ import annotations

import numpy as np

from drake_limb.emg.calibration import ChannelEnvelopes, averaging_weights
from drake_limb.emg.io import read_c3d_analogs, read_emg_table
from drake_limb.emg.mapping import load_emg_map, muscle_excitations
from drake_limb.emg.processing import check_channels, highpass, process_emg, resample, rms_activation, shift_delay


def _read_emg(emg_file, emg_map, time_offset):
    table = load_emg_map(emg_map)
    channels = sorted({c for chans in table.muscles.values() for c in chans})
    path = str(emg_file)
    rec = (read_c3d_analogs(path, channels, time_offset=time_offset) if path.lower().endswith(".c3d")
           else read_emg_table(path, channels))
    return table, rec


def emg_excitations(times: np.ndarray, muscles: list[str], emg_file, emg_map, *, time_offset: float = 0.0,
                    highpass_hz: float = 30.0, lowpass_hz: float = 4.0, delay: float = 0.0) -> np.ndarray:
    """(len(times), n) excitations from the EMG linear envelope (Razu & Guess 2018: high-pass 30 Hz, rectify,
    low-pass 4 Hz, normalized to the trial's peak), mapped to muscles; NaN columns for muscles without EMG.
    ``delay`` [s] shifts the envelopes later (electromechanical delay). Times outside the recording take its
    first/last value."""

    table, rec = _read_emg(emg_file, emg_map, time_offset)
    env = process_emg(rec, highpass_hz=highpass_hz, lowpass_hz=lowpass_hz, delay=delay,
                      time=np.clip(times, rec.time[0], rec.time[-1]))
    return muscle_excitations(env, table, muscles)


def emg_channel_envelopes(times: np.ndarray, muscles: list[str], emg_file, emg_map, *, time_offset: float = 0.0,
                          highpass_hz: float = 30.0, lowpass_hz: float = 4.0, delay: float = 0.0) -> ChannelEnvelopes:
    """The linear envelopes of ``emg_excitations`` per channel (normalised to the trial's peak) on ``times`` and
    the averaging matrix of the table: ``.excitations()`` equals ``emg_excitations(...)``; ``.excitations(g)``
    scales channel c by g_c (``drake_limb.emg.calibration.calibrate_gains``). ``delay`` [s] shifts the envelopes
    later (electromechanical delay, ``processing.shift_delay``; 0 = as ``emg_excitations``)."""

    table, rec = _read_emg(emg_file, emg_map, time_offset)
    env = process_emg(rec, highpass_hz=highpass_hz, lowpass_hz=lowpass_hz, delay=delay,
                      time=np.clip(times, rec.time[0], rec.time[-1]))
    muscle_excitations(env, table, muscles)  # the table's checks (unknown muscles, missing channels)
    labels = tuple(env.labels)
    return ChannelEnvelopes(time=np.asarray(times, dtype=float), labels=labels,
                            envelopes=np.asarray(env.data, dtype=float), muscles=tuple(muscles),
                            weights=averaging_weights(table.muscles, muscles, labels))


def emg_rms_activations(times: np.ndarray, muscles: list[str], emg_file, emg_map, *, time_offset: float = 0.0,
                        window: float = 0.1, delay: float = 0.020, highpass_hz: float = 30.0,
                        a_min: float = 0.02) -> np.ndarray:
    """A0 (len(times), n) from the moving RMS of the EMG (module docstring)."""

    table, rec = _read_emg(emg_file, emg_map, time_offset)
    check_channels(rec.data, rec.rate, rec.labels, rec.time, source=rec.source or None)
    a = rms_activation(highpass(rec.data, rec.rate, highpass_hz), rec.rate, window, rec.labels)
    a = shift_delay(a, rec.rate, delay)
    inside = np.clip(times, rec.time[0], rec.time[-1])
    u = muscle_excitations(resample(rec.time, a, inside, rec.labels), table, muscles, labels=rec.labels)
    return np.clip(np.nan_to_num(u, nan=a_min), a_min, 1.0)
