"""Strategy D step 1: EMG-assisted static optimization along the PS trial."""

from pathlib import Path

import numpy as np
import pytest

from drake_limb.emg.muscle_signals import emg_excitations
from drake_limb.simulation.emg_assisted_so import run_emg_assisted_so
from drake_limb.errors import InputError
from drake_limb.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "diagrams/gait_ps_ss1_d.yaml"
SHARED = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese"


@pytest.mark.skipif(not SHARED.exists(), reason="shared Grand Challenge data not beside the repo")
@pytest.mark.filterwarnings("ignore")
def test_activations_stay_within_the_emg_band_and_moments_balance():
    scenario = load_scenario(SCENARIO, {"trial.end": 0.4})
    log = run_emg_assisted_so(scenario)
    assert log.extra["static_optimization"]["failed_frames"] == 0
    u = emg_excitations(log.time, log.muscles, scenario.path("controller.emg.file"),
                        scenario.get("controller.emg.map"), time_offset=scenario.number("controller.emg.time_offset"))
    has = np.isfinite(u).all(axis=0)
    a = log.activation[:, has]
    lo = np.maximum(u[:, has] - 0.1, 0.02)
    hi = np.minimum(u[:, has] + 0.1, 1.0)
    ok = lo <= hi  # where the band is empty the bounds collapse to the nearest limit (documented)
    assert np.all((a >= lo - 1e-9) | ~ok) and np.all((a <= hi + 1e-9) | ~ok)
    assert np.all(log.activation[:, ~has] >= 0.02 - 1e-9)


def _reserve_rms(log):
    return np.sqrt(np.mean(log.reserve_moment ** 2, axis=0))


@pytest.mark.skipif(not SHARED.exists(), reason="shared Grand Challenge data not beside the repo")
@pytest.mark.filterwarnings("ignore")
def test_calibrated_normalization_scales_the_bands_and_needs_fewer_reserves():
    from drake_limb.emg.muscle_signals import emg_channel_envelopes

    over = {"trial.end": 0.4}
    peak = run_emg_assisted_so(load_scenario(SCENARIO, over))
    scenario = load_scenario(ROOT / "diagrams/gait_ps_ss1_d_calibrated.yaml",
                             {**over, "controller.emg.calibration_window": [0.0, 0.2]})
    log = run_emg_assisted_so(scenario)
    info = log.extra["static_optimization"]
    assert info["emg_normalization"] == "calibrated" and info["failed_frames"] == 0
    assert info["emg_calibration"]["frames"] == int(np.sum(log.time <= 0.2 + 1e-9))
    gains = info["emg_calibration"]["gains"]
    emg = emg_channel_envelopes(log.time, log.muscles, scenario.path("controller.emg.file"),
                                scenario.get("controller.emg.map"),
                                time_offset=scenario.number("controller.emg.time_offset"))
    u = emg.excitations([gains[c] for c in emg.labels])
    has = emg.has_emg
    lo = np.maximum(u[:, has] - 0.1, 0.02)
    hi = np.minimum(u[:, has] + 0.1, 1.0)
    a = log.activation[:, has]
    assert np.all(a >= lo - 1e-9) and np.all(a <= hi + 1e-9)  # the bands follow the calibrated envelopes
    # The trial-peak bands force co-contraction the moments do not need; the calibrated ones much less.
    assert _reserve_rms(log).sum() < 0.5 * _reserve_rms(peak).sum(), (_reserve_rms(log), _reserve_rms(peak))


@pytest.mark.skipif(not SHARED.exists(), reason="shared Grand Challenge data not beside the repo")
def test_calibrated_normalization_needs_a_window():
    with pytest.raises(InputError, match="calibration_window"):
        load_scenario(ROOT / "diagrams/gait_ps_ss1_d_calibrated.yaml", {"controller.emg.calibration_window": None})
    with pytest.raises(InputError, match="normalization"):
        load_scenario(SCENARIO, {"controller.emg.normalization": "mvc"})
    with pytest.raises(InputError, match="strategy D only"):
        load_scenario(ROOT / "diagrams/gait_ps_ss1_contact_b.yaml",
                      {"controller.emg.normalization": "calibrated", "controller.emg.calibration_window": [0, 0.5]})
