"""EMG-to-activation gain calibration (drake_limb/emg/calibration.py): synthetic known gains, bad input, and the
real PS envelopes."""

from pathlib import Path

import numpy as np
import pytest

from drake_limb.emg.calibration import ChannelEnvelopes, averaging_weights, calibrate_gains
from drake_limb.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
PS = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese"
MUSCLES = ("m_shared_a", "m_shared_b", "m_avg", "m_none")
TABLE = {"m_shared_a": ("c0",), "m_shared_b": ("c0",), "m_avg": ("c1", "c2"), "m_none": ()}
LABELS = ("c0", "c1", "c2")


def _synthetic(T=201):
    t = np.linspace(0.0, 1.0, T)
    # Three channel envelopes, each normalised to its own trial peak, with different shapes.
    e = np.column_stack([np.exp(-((t - 0.2) / 0.08) ** 2) + 0.05,
                         0.5 + 0.5 * np.sin(2 * np.pi * t) ** 2,
                         np.clip(t, 0.1, None)])
    e /= e.max(axis=0)
    return ChannelEnvelopes(time=t, labels=LABELS, envelopes=e, muscles=MUSCLES,
                            weights=averaging_weights(TABLE, MUSCLES, LABELS))


def test_averaging_weights_follow_the_table():
    W = averaging_weights(TABLE, MUSCLES, LABELS)
    np.testing.assert_array_equal(W, [[1, 0, 0], [1, 0, 0], [0, 0.5, 0.5], [0, 0, 0]])
    emg = _synthetic()
    u = emg.excitations()
    assert np.isnan(u[:, 3]).all()
    np.testing.assert_allclose(u[:, 2], emg.envelopes[:, 1:].mean(axis=1))


def test_calibration_recovers_known_gains_from_the_window_only():
    emg = _synthetic()
    g_true = np.array([0.3, 0.12, 0.6])
    reference = emg.excitations(g_true)
    reference[:, 3] = 0.02  # the muscle without EMG plays no part
    rng = np.random.default_rng(0)
    held = emg.time > 0.5
    reference[held] = rng.uniform(0.0, 1.0, (held.sum(), len(MUSCLES)))  # garbage outside the window
    cal = calibrate_gains(emg, reference, [0.0, 0.5])
    np.testing.assert_allclose(cal.gains, g_true, rtol=1e-9)
    np.testing.assert_allclose(cal.maxima, 1 / g_true, rtol=1e-9)
    assert cal.calibration.sum() == (emg.time <= 0.5).sum()
    assert np.nanmax(cal.rmse_calibration) < 1e-9
    assert np.nanmin(cal.rmse_held_out) > 0.1  # the held-out frames are reported separately (and here disagree)
    assert np.isnan(cal.rmse_calibration[3])
    # Noise on the calibration frames: the least-squares gains stay close.
    noisy = emg.excitations(g_true) + rng.normal(0.0, 0.01, reference.shape)
    np.testing.assert_allclose(calibrate_gains(emg, noisy, [0.0, 0.5]).gains, g_true, rtol=0.05)


def test_reference_on_the_window_frames_only():
    emg = _synthetic()
    g_true = np.array([0.2, 0.4, 0.1])
    rows = (emg.time >= 0.25) & (emg.time <= 0.75)
    cal = calibrate_gains(emg, emg.excitations(g_true)[rows], [0.25, 0.75], reference_time=emg.time[rows])
    np.testing.assert_allclose(cal.gains, g_true, rtol=1e-9)


def test_empty_window_and_channel_without_signal_are_input_errors():
    emg = _synthetic()
    ref = emg.excitations([0.3, 0.1, 0.5])
    with pytest.raises(InputError, match="holds no frames"):
        calibrate_gains(emg, ref, [2.0, 3.0])
    with pytest.raises(InputError, match="t1 > t0"):
        calibrate_gains(emg, ref, [0.5, 0.5])
    quiet = emg.envelopes.copy()
    quiet[emg.time > 0.4, 0] = 0.01  # channel c0 silent after its burst at 0.2 s
    emg_quiet = ChannelEnvelopes(emg.time, emg.labels, quiet, emg.muscles, emg.weights)
    with pytest.raises(InputError, match="'c0' has no signal in the calibration window"):
        calibrate_gains(emg_quiet, ref, [0.5, 0.9])
    calibrate_gains(emg_quiet, ref, [0.0, 0.6])  # the burst is inside: fine
    with pytest.raises(InputError, match="uses channel 'c9'"):
        averaging_weights({"m_avg": ("c9",)}, MUSCLES, LABELS)


@pytest.mark.skipif(not PS.exists(), reason="shared Grand Challenge data not beside the repo")
def test_ps_channel_envelopes_reproduce_the_trial_peak_excitations():
    from drake_limb.emg.muscle_signals import emg_channel_envelopes, emg_excitations
    from drake_limb.scenario import load_scenario

    s = load_scenario(ROOT / "diagrams/gait_ps_ss1_d.yaml")
    muscles = ["glmax1_l", "glmax2_l", "glmax3_l", "iliacus_l", "psoas_l", "recfem_l", "semimem_l", "semiten_l",
               "bflh_l", "bfsh_l", "vasmed_l", "vasint_l", "vaslat_l", "gasmed_l", "gaslat_l", "soleus_l",
               "tibant_l", "edl_l", "ehl_l"]
    times = np.arange(0.0, 1.09, 0.005)
    args = (times, muscles, s.path("controller.emg.file"), s.get("controller.emg.map"))
    off = s.number("controller.emg.time_offset")
    emg = emg_channel_envelopes(*args, time_offset=off)
    np.testing.assert_allclose(emg.excitations(), emg_excitations(*args, time_offset=off), equal_nan=True)
    assert sorted(np.array(muscles)[~emg.has_emg]) == ["edl_l", "ehl_l", "iliacus_l", "psoas_l"]
    late = emg_channel_envelopes(*args, time_offset=off, delay=0.05)  # electromechanical delay: shifted later
    np.testing.assert_allclose(late.envelopes[10:], emg.envelopes[:-10], rtol=1e-9, atol=1e-12)
    b_late = emg_excitations(*args, time_offset=off, delay=0.05)  # strategy B's feedforward, same shift
    np.testing.assert_allclose(b_late[10:], emg_excitations(*args, time_offset=off)[:-10], rtol=1e-9, atol=1e-12,
                               equal_nan=True)


def test_electromechanical_delay_field_must_not_be_negative():
    from drake_limb.scenario import load_scenario

    with pytest.raises(InputError, match=r"controller\.emg\.delay_s"):
        load_scenario(ROOT / "diagrams/gait_subject01.yaml", {"controller.emg.delay_s": -0.02})
