"""Per-frame EMG-assisted static optimization against hand-solved cases and a general solver."""

import numpy as np
import pytest
from scipy.optimize import minimize

from drake_limb.errors import InputError
from drake_limb.optimization.static_optimization import emg_bounds, static_optimization, static_optimization_frame

# One joint, two muscles: moment arms r [m], tendon force per unit activation F [N].
r = np.array([0.05, 0.03])
F = np.array([1000.0, 2000.0])
R = r[:, None]


def test_two_muscles_closed_form():
    """min a1² + a2² s.t. r1 F1 a1 + r2 F2 a2 = τ  →  a_i = τ r_i F_i / Σ_j (r_j F_j)²  (Lagrange)."""
    tau = 20.0
    expected = tau * r * F / np.sum((r * F) ** 2)  # [0.1639, 0.1967]: inside [0.02, 1]
    for weight in (None, 1e3):
        fr = static_optimization_frame(R, F, np.zeros(2), [tau], 0.02, 1.0, reserve_weight=weight)
        assert fr.success
        np.testing.assert_allclose(fr.activations, expected, rtol=1e-4 if weight else 1e-10)
        np.testing.assert_allclose(fr.muscle_moments + fr.reserves, [tau], atol=1e-8)
    exact = static_optimization_frame(R, F, np.zeros(2), [tau], reserve_weight=None)
    assert exact.cost == pytest.approx(np.sum(expected ** 2), rel=1e-12)


def test_passive_force_is_subtracted_from_the_moment():
    Fp = np.array([100.0, 50.0])  # passive moment 0.05*100 + 0.03*50 = 6.5 N m
    fr = static_optimization_frame(R, F, Fp, [20.0], reserve_weight=None)
    np.testing.assert_allclose(fr.activations, (20.0 - 6.5) * r * F / np.sum((r * F) ** 2), rtol=1e-10)
    np.testing.assert_allclose(fr.muscle_forces, F * fr.activations + Fp)


def test_active_upper_bound_the_other_muscle_takes_the_rest():
    """Cap muscle 2 at 0.1 (unconstrained it wants 0.197): a2 = 0.1, a1 = (τ − r2 F2 0.1) / (r1 F1) = 0.28."""
    fr = static_optimization_frame(R, F, np.zeros(2), [20.0], [0.02, 0.02], [1.0, 0.1], reserve_weight=None)
    np.testing.assert_allclose(fr.activations, [(20.0 - 0.03 * 2000 * 0.1) / 50.0, 0.1], rtol=1e-10)


def test_emg_lower_bound_active():
    """EMG 0.6 on muscle 1 → a1 ∈ [0.5, 0.7]; unconstrained a1 = 0.328 < 0.5, so a1 = 0.5 and
    a2 = (40 − 50·0.5) / 60 = 0.25 (muscle 2 has no EMG: [0.02, 1])."""
    lower, upper = emg_bounds(np.array([0.6, np.nan]))
    np.testing.assert_allclose(lower, [0.5, 0.02])
    np.testing.assert_allclose(upper, [0.7, 1.0])
    fr = static_optimization_frame(R, F, np.zeros(2), [40.0], lower, upper, reserve_weight=None)
    np.testing.assert_allclose(fr.activations, [0.5, 0.25], rtol=1e-10)


def test_emg_bounds_intersection_and_collapse():
    lo, hi = emg_bounds(np.array([[0.05, 0.95, 0.5]]))
    np.testing.assert_allclose(lo, [[0.02, 0.85, 0.4]])
    np.testing.assert_allclose(hi, [[0.15, 1.0, 0.6]])
    with pytest.warns(UserWarning, match=r"vas_lat_r \(1 frames"):
        lo, hi = emg_bounds(np.array([1.3, 0.2]), muscles=["vas_lat_r", "rect_fem_r"])
    assert lo[0] == hi[0] == 1.0


def test_infeasible_frame_uses_reserves_and_is_reported():
    tau = np.array([[20.0], [150.0]])  # muscles give at most 0.05*1000 + 0.03*2000 = 110 N m
    with pytest.warns(UserWarning, match=r"reserve torques.*knee_angle_r in 1 frames \(worst 40 N·m at t = 0\.01"):
        res = static_optimization(R, F, np.zeros(2), tau, time=[0.0, 0.01], coordinates=["knee_angle_r"])
    np.testing.assert_array_equal(res.reserve_frames, [1])
    np.testing.assert_allclose(res.activations[1], [1.0, 1.0])
    assert res.reserves[1, 0] == pytest.approx(40.0, abs=1e-6) and res.success.all()
    fr = static_optimization_frame(R, F, np.zeros(2), [150.0], reserve_weight=None)
    assert not fr.success and "cannot produce" in fr.message
    np.testing.assert_allclose(fr.activations, [1.0, 1.0])  # closest the muscles can get


def _random_frames(T=40, n=19, k=3, seed=0):
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 1, T)
    R = rng.normal(0, 0.03, (n, k))[None] * (1 + 0.2 * np.sin(6 * s))[:, None, None]
    Fa = rng.uniform(300, 3000, n)
    Fp = rng.uniform(0, 50, n)
    tau = 30 * np.sin(2 * np.pi * s[:, None] * np.arange(1, k + 1))
    emg = np.where(rng.random(n) < 0.6, rng.uniform(0, 0.5, (T, n)), np.nan)
    return R, Fa, Fp, tau, emg


def test_many_muscles_match_slsqp_and_respect_emg_bounds():
    R3, Fa, Fp, tau, emg = _random_frames()
    lower, upper = emg_bounds(emg)
    res = static_optimization(R3, Fa, Fp, tau, lower, upper, reserve_report=1e9)
    assert res.success.all()
    assert np.all(res.activations >= lower - 1e-12) and np.all(res.activations <= upper + 1e-12)
    has = np.isfinite(emg)
    assert np.all(np.abs(res.activations - emg)[has] <= 0.1 + 1e-12)
    n, k = Fa.size, tau.shape[1]
    for t in (0, 13, 27):
        B = R3[t].T * Fa
        A = np.hstack([B, np.eye(k)])
        b = tau[t] - R3[t].T @ Fp
        c = np.r_[np.ones(n), 1e3 * np.ones(k)]
        ref = minimize(lambda x: c @ (x * x), np.r_[0.5 * (lower[t] + upper[t]), np.zeros(k)],
                       jac=lambda x: 2 * c * x, method="SLSQP",
                       bounds=list(zip(lower[t], upper[t])) + [(None, None)] * k,
                       constraints=[{"type": "eq", "fun": lambda x: A @ x - b, "jac": lambda x: A}],
                       options={"ftol": 1e-15, "maxiter": 1000})
        assert res.cost[t] <= ref.fun + 1e-9
        np.testing.assert_allclose(res.activations[t], ref.x[:n], atol=1e-5)
        cold = static_optimization_frame(R3[t], Fa, Fp, tau[t], lower[t], upper[t])
        np.testing.assert_allclose(res.activations[t], cold.activations, atol=1e-9)  # warm start = cold start
    np.testing.assert_allclose(res.muscle_moments + res.reserves, tau, atol=1e-6)


def test_bad_input_is_an_error():
    with pytest.raises(InputError, match="lower bound"):
        static_optimization_frame(R, F, np.zeros(2), [1.0], [0.5, 0.02], [0.4, 1.0])
    with pytest.raises(InputError, match="NaN"):
        static_optimization_frame(R, [np.nan, 1.0], np.zeros(2), [1.0])
    with pytest.raises(InputError, match="R must be"):
        static_optimization(np.zeros((3, 2, 1)), F, np.zeros(2), np.zeros((4, 1)))


def test_activation_dynamics_bounds_each_frame_by_what_the_previous_can_reach():
    """An agonist (+r) and an antagonist (−r): τ drops from 20 N m to 0 in one 5 ms frame. Without activation
    dynamics the agonist switches off at once; with it (τ_deact = 40 ms) it can only decay as
    a_t = a_t−1 exp(−Δt/τ(0, a_t−1)) (``activation_step``), so the antagonist co-contracts to hold τ = 0."""
    from drake_limb.muscles.activation import activation_step
    from drake_limb.optimization.static_optimization import reachable_bounds

    Rm = np.array([[0.05], [-0.04]])
    Fa = np.array([1000.0, 1000.0])
    time = np.arange(6) * 0.005
    tau = np.array([[20.0], [0.0], [0.0], [0.0], [0.0], [0.0]])
    free = static_optimization(Rm, Fa, np.zeros(2), tau, 0.01, 1.0, reserve_weight=None, time=time)
    held = static_optimization(Rm, Fa, np.zeros(2), tau, 0.01, 1.0, reserve_weight=None, time=time,
                               activation_dynamics=(0.010, 0.040))
    assert free.activations[1, 0] < 0.02 and held.activations[0, 0] == pytest.approx(free.activations[0, 0])
    a = held.activations[0, 0]
    for t in range(1, 6):  # the agonist at its fastest decay; the antagonist balances it
        a = float(activation_step(0.0, a, 0.005, 0.010, 0.040))
        assert held.activations[t, 0] == pytest.approx(a, rel=1e-9)
        assert held.muscle_moments[t, 0] == pytest.approx(0.0, abs=1e-6)
    assert held.activations[1, 1] > 0.3  # (from 40 N m the antagonist could not rise fast enough: infeasible)
    # a band wholly out of reach: the reachable end nearest to it (no empty interval)
    lo, hi = reachable_bounds(np.array([0.9, 0.05]), 0.005, np.array([0.0, 0.65]), np.array([0.1, 0.7]),
                              0.010, 0.040)
    fall = activation_step(0.0, 0.9, 0.005, 0.010, 0.040)
    rise = activation_step(1.0, 0.05, 0.005, 0.010, 0.040)
    np.testing.assert_allclose([lo[0], hi[0], lo[1], hi[1]], [fall, fall, rise, rise])
    with pytest.raises(InputError, match="needs the frames' times"):
        static_optimization(Rm, Fa, np.zeros(2), tau, activation_dynamics=(0.01, 0.04))
