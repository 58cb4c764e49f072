"""Strategy D's static optimization options (controllers/force_table.py): no EMG (plain SO), the activation
bounds, the cost exponent Σ a^p and the passive fiber force left out — real PS trial frames on the hinge knee."""

from pathlib import Path

import numpy as np
import pytest

from drake_limb.errors import InputError
from drake_limb.optimization.static_optimization import static_optimization
from drake_limb.scenario import load_scenario
from drake_limb.simulation.emg_assisted_so import run_emg_assisted_so

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "diagrams/gait_ps_ss1_d.yaml"
SHARED = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese"
needs_data = pytest.mark.skipif(not SHARED.exists(), reason="shared Grand Challenge data not beside the repo")
# Early swing of PS ss1 (knee flexing towards 60°): the quadriceps are stretched, their passive force is large.
SWING = {"trial.start": 0.70, "trial.end": 0.80, "controller.emg.file": None}
KNEE_MUSCLES = ("recfem_l", "vasmed_l", "vasint_l", "vaslat_l", "semimem_l", "semiten_l", "bflh_l", "bfsh_l",
                "gasmed_l", "gaslat_l")


_RUNS: dict = {}


def _so(overrides: dict):
    key = repr(sorted(overrides.items()))
    if key not in _RUNS:  # the plain-SO base run is shared by two tests
        _RUNS[key] = run_emg_assisted_so(load_scenario(SCENARIO, {**SWING, **overrides}))
    return _RUNS[key]


@needs_data
@pytest.mark.filterwarnings("ignore")
def test_plain_so_bounds_and_passive_exclusion_on_swing_frames():
    base = _so({})
    low = _so({"controller.activation_bounds": [0.0, 1.0]})
    nopass = _so({"controller.activation_bounds": [0.0, 1.0], "controller.so.passive": "exclude"})
    for log in (base, low, nopass):
        assert log.extra["static_optimization"]["failed_frames"] == 0
        assert np.abs(log.reserve_moment).max() < 5.0  # the muscles balance the ID moments
    assert base.activation.min() >= 0.02 - 1e-9  # the default bound
    assert low.activation.min() >= -1e-12 and low.activation.min() < 0.02 - 1e-6  # a = 0 now reachable
    idx = [low.muscles.index(m) for m in KNEE_MUSCLES]
    off = low.activation < 1e-9
    # With the passive force, a switched-off stretched quadriceps still pulls; without it a switched-off muscle
    # carries nothing, and the knee muscles' total force in swing drops.
    assert (low.tendon_force[off] > 50.0).any()
    off = nopass.activation < 1e-9
    assert off.any() and np.all(np.abs(nopass.tendon_force[off]) < 1e-9)
    assert nopass.tendon_force[:, idx].sum(axis=1).mean() < 0.8 * low.tendon_force[:, idx].sum(axis=1).mean()


@needs_data
@pytest.mark.filterwarnings("ignore")
def test_exponent_three_changes_the_sharing_and_still_balances():
    p2, p3 = _so({}), _so({"controller.so.exponent": 3.0})
    assert p3.extra["static_optimization"]["failed_frames"] == 0
    assert np.abs(p3.reserve_moment).max() < 5.0
    assert np.abs(p3.activation - p2.activation).max() > 0.01  # Σa³ spreads the load differently


def test_power_cost_solution_is_optimal_for_its_own_cost():
    """Random frames: the Σa³ solution has the lower Σa³ and the Σa² solution the lower Σa², both exact."""
    rng = np.random.default_rng(3)
    T, n, k = 6, 12, 3
    R = rng.normal(0.0, 0.03, (T, n, k))
    Fa = rng.uniform(300.0, 3000.0, (T, n))
    Fp = rng.uniform(0.0, 40.0, (T, n))
    tau = rng.normal(0.0, 10.0, (T, k))
    r2 = static_optimization(R, Fa, Fp, tau, 0.0, 1.0, reserve_weight=None)
    r3 = static_optimization(R, Fa, Fp, tau, 0.0, 1.0, reserve_weight=None, exponent=3.0)
    assert r2.success.all() and r3.success.all()
    assert np.abs(r3.residual).max() < 1e-6
    assert np.all(np.sum(r3.activations ** 3, axis=1) <= np.sum(r2.activations ** 3, axis=1) + 1e-10)
    assert np.all(np.sum(r2.activations ** 2, axis=1) <= np.sum(r3.activations ** 2, axis=1) + 1e-10)
    assert np.abs(r3.activations - r2.activations).max() > 1e-3
    r2s = static_optimization(R, Fa, Fp, tau, 0.0, 1.0, reserve_weight=None, exponent=2.0000001)  # SLSQP path
    np.testing.assert_allclose(r2s.activations, r2.activations, atol=1e-5)


@needs_data
def test_bad_so_options_raise():
    with pytest.raises(InputError, match="exponent"):
        load_scenario(SCENARIO, {"controller.so.exponent": 1.0})
    with pytest.raises(InputError, match="passive"):
        load_scenario(SCENARIO, {"controller.so.passive": "sometimes"})
