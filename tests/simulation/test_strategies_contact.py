"""Strategies B and D (muscle-force-driven mode) on PS's contact knee: short real runs (≤ 0.05 s of the trial)."""

from pathlib import Path

import numpy as np
import pytest

from drake_limb.diagrams import MakeLimbDiagram
from drake_limb.muscles.paths import MusclePaths
from drake_limb.scenario import load_scenario
from drake_limb.simulation.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese"
needs_data = pytest.mark.skipif(not SHARED.exists(), reason="shared Grand Challenge data not beside the repo")


def _window(name: str, seconds: float = 0.05):
    from drake_limb.diagrams import load_model_and_trial

    _, trial = load_model_and_trial(load_scenario(ROOT / "diagrams" / name))
    return load_scenario(ROOT / "diagrams" / name, {"trial.end": trial.start + seconds})


def _knee_forces(log):
    med, lat = log.knee["medial_force"], log.knee["lateral_force"]
    return np.linalg.norm(med, axis=1), np.linalg.norm(lat, axis=1)


@needs_data
@pytest.mark.filterwarnings("ignore")
def test_force_driven_mode_applies_the_table_forces_along_the_real_paths():
    scenario = _window("gait_ps_ss1_contact_d.yaml")
    d = MakeLimbDiagram(scenario)
    log = simulate(scenario, diagram=d)
    # Knee flexion (and hip, ankle) prescribed by PD: they follow the trial.
    assert max(log.tracking_rmse_deg().values()) < 1.0, log.tracking_rmse_deg()
    # The other knee DOFs are free: the tibiofemoral contact carries load in both compartments (early stance).
    medial, lateral = _knee_forces(log)
    assert np.all(np.isfinite(medial)) and np.all(np.isfinite(lateral))
    assert medial[-1] > 50.0 and lateral[-1] > 50.0
    # The generalized force into the plant is the ligaments' plus Σ r_m(q) F_m(t) with F the static-optimization
    # table (not the muscles' own Hill force), r from the muscle paths at the plant's current (simulated) state.
    context = d.diagram.CreateDefaultContext()
    context.SetTime(log.time[-1])
    plant = d.limb.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    nq = plant.num_positions()
    plant.SetPositions(plant_context, log.plant_state[-1, :nq])
    plant.SetVelocities(plant_context, log.plant_state[-1, nq:])
    F = d.diagram.GetSubsystemByName("so_muscle_force").get_output_port().Eval(
        d.diagram.GetSubsystemByName("so_muscle_force").GetMyContextFromRoot(context))
    np.testing.assert_allclose(F, log.tendon_force[-1], rtol=1e-6, atol=1e-6)  # the logged force is the table's
    assert F.max() > 100.0  # a real load (the EMG band keeps activations ≥ EMG − 0.1)
    paths = MusclePaths(plant, d.model.description.muscles, d.limb.coupled_offsets)
    R = paths.evaluate(log.plant_state[-1, :nq], log.plant_state[-1, nq:]).moment_arms
    adder = d.diagram.GetSubsystemByName("applied_generalized_forces")
    total = adder.get_output_port().Eval(adder.GetMyContextFromRoot(context))
    ligaments = d.diagram.GetSubsystemByName("ligaments")
    tau_lig = ligaments.GetOutputPort("generalized_force").Eval(ligaments.GetMyContextFromRoot(context))
    np.testing.assert_allclose(total - tau_lig, R.T @ F, rtol=1e-9, atol=1e-6)
    # The quadriceps pull on the free patella: their force reaches the patellofemoral DOFs, not the flexion directly.
    assert np.abs((R.T @ F)[[d.limb.v_index(c) for c in ("pf_tx_l", "pf_ty_l")]]).max() > 10.0


@needs_data
@pytest.mark.filterwarnings("ignore")
def test_strategy_b_on_the_contact_knee_tracks_with_the_patella_following_its_track():
    scenario = _window("gait_ps_ss1_contact_b.yaml")
    d = MakeLimbDiagram(scenario)
    # The IK reference lengths start at the plant's own start (no trim at t0), and the quadriceps' references
    # change with the knee angle (with the free patella held at its first-frame pose they would not).
    context = d.diagram.CreateDefaultContext()
    plant = d.limb.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, d.q0)
    plant.SetVelocities(plant_context, d.v0)
    trim = d.controller
    tc = trim.GetMyContextFromRoot(context)
    n = len(d.model.description.muscles)
    length = trim.GetInputPort("musculotendon_length").Eval(tc)
    np.testing.assert_allclose(length, trim.GetInputPort("reference_length").Eval(tc)[:n], atol=1e-9)
    reference = d.diagram.GetSubsystemByName("ik_musculotendon_lengths").get_output_port()
    names = [m.name for m in d.model.description.muscles]
    vaslat = names.index("vaslat_l")
    src = d.diagram.GetSubsystemByName("ik_musculotendon_lengths")
    sc = src.GetMyMutableContextFromRoot(context)
    l0 = reference.Eval(sc)[vaslat]
    context.SetTime(d.times[-1])
    l1 = reference.Eval(sc)[vaslat]
    knee = d.limb.q_index("knee_angle_l")
    dtheta = d.trial.q([d.times[-1]])[0][d.trial.index("knee_angle_l")] - d.q0[knee]
    assert abs(dtheta) > np.radians(0.5)
    assert abs(l1 - l0) > 0.005 * abs(dtheta)  # > 5 mm/rad: a quadriceps moment arm's order (~4 cm)
    log = simulate(scenario, diagram=d)
    assert max(log.tracking_rmse_deg().values()) < 2.0, log.tracking_rmse_deg()
    medial, lateral = _knee_forces(log)
    assert np.all(np.isfinite(medial)) and np.all(np.isfinite(lateral))
    assert medial[-1] > 50.0 and lateral[-1] > 50.0
    # Muscles with EMG are driven by it: some carry force beyond passive (feedforward + trim, no push).
    assert log.tendon_force.min() >= 0.0 and log.tendon_force.max() > 100.0


def _table(d, name, times):
    source = d.diagram.GetSubsystemByName(name)
    context = d.diagram.CreateDefaultContext()
    out = []
    for t in times:
        context.SetTime(t)
        out.append(source.get_output_port().Eval(source.GetMyContextFromRoot(context)).copy())
    return np.array(out)


@needs_data
@pytest.mark.filterwarnings("ignore")
def test_force_driven_mode_with_calibrated_emg_gains_balances_the_moments_with_small_reserves():
    """The contact-knee SO table with calibrated EMG gains (window inside the run; diagram built, not simulated):
    its muscles carry the inverse-dynamics moments nearly without reserves (with trial-peak bands the same frames
    need reserves of the order of the moments themselves: benchmarks/strategy_d_normalization.py)."""
    cal = load_scenario(ROOT / "diagrams/gait_ps_ss1_contact_d_calibrated.yaml",
                        {"trial.end": 0.1, "controller.emg.calibration_window": [0.0, 0.1]})  # PS ss1 starts at 0
    t = np.linspace(0.0, 0.1, 5)
    d = MakeLimbDiagram(cal)
    reserves, moments = _table(d, "so_reserve_moments", t), _table(d, "inverse_dynamics_moments", t)
    activation = _table(d, "so_activation", t)
    assert np.abs(moments).sum() > 100.0  # early stance: real moments to balance
    assert np.abs(reserves).sum() < 0.02 * np.abs(moments).sum(), (reserves, moments)
    assert np.all(activation >= 0.02 - 1e-9) and np.all(activation <= 1.0 + 1e-9)


@needs_data
@pytest.mark.filterwarnings("ignore")
def test_residual_iterations_move_the_pd_hold_into_the_muscles():
    """``controller.so.residual_iterations``: each rerun adds the previous run's PD moments to the SO's target, so
    the PD hold of the tracked coordinates shrinks (hinge GC5 leg, 0.3 s from heel strike, force-driven SO); the
    runs' RMS are in ``extra``, and the target the muscles balance is τ_ID plus that correction."""
    base = {"model": str(ROOT / "models/gc5_ps_left/limb.yaml"), "trial.end": 0.3}
    once = simulate(load_scenario(ROOT / "diagrams/gait_ps_ss1_contact_so_nopassive.yaml", base))
    twice = simulate(load_scenario(ROOT / "diagrams/gait_ps_ss1_contact_so_nopassive.yaml",
                                   {**base, "controller.so.residual_iterations": 1}))
    runs = twice.extra["so_residual_rms_Nm"]
    knee = [r["knee_angle_l"] for r in runs]
    assert len(runs) == 2 and knee[1] < 0.6 * knee[0], runs
    pd = once.prescribed_actuation[:, once.prescribed.index("knee_angle_l")]
    assert knee[0] == pytest.approx(float(np.sqrt(np.mean(pd ** 2))), rel=1e-9)  # the first run is the plain one
    k = once.tracked.index("knee_angle_l")
    assert np.sqrt(np.mean((twice.moment_command[:, k] - once.moment_command[:, k] - pd) ** 2)) < 0.05 * knee[0]
    half = simulate(load_scenario(ROOT / "diagrams/gait_ps_ss1_contact_so_nopassive.yaml",
                                  {**base, "controller.so.residual_iterations": 1,
                                   "controller.so.residual_relaxation": 0.5}))  # α: half the residual per rerun
    step = half.moment_command[:, k] - once.moment_command[:, k]
    assert np.sqrt(np.mean((step - 0.5 * pd) ** 2)) < 0.05 * knee[0]
    assert knee[1] < half.extra["so_residual_rms_Nm"][1]["knee_angle_l"] < knee[0]
    assert twice.extra["so_residual_run"] == half.extra["so_residual_run"] == 1


@needs_data
def test_residual_iterations_return_the_best_run():
    """N is an upper bound: the iteration stops at the first run whose fed-back residual is not below the best so
    far, and returns the best run (hinge GC5 leg, 0.2 s, knee flexion fed back, up to 6 reruns: here it keeps
    falling, 4.0 -> 0.015 N m; the early stop itself happens on the contact knee, benchmarks/RESULTS.md)."""
    log = simulate(load_scenario(ROOT / "diagrams/gait_ps_ss1_contact_so_nopassive.yaml",
                                 {"model": str(ROOT / "models/gc5_ps_left/limb.yaml"), "trial.end": 0.2,
                                  "controller.so.residual_iterations": 6,
                                  "controller.so.residual_coordinates": ["knee_angle_l"]}))
    knee = [r["knee_angle_l"] for r in log.extra["so_residual_rms_Nm"]]
    best = log.extra["so_residual_run"]
    assert best == int(np.argmin(knee)) and all(np.diff(knee[:best + 1]) < 0), knee
    assert len(knee) == 7 or knee[-1] >= knee[best], knee
    pd = log.prescribed_actuation[:, log.prescribed.index("knee_angle_l")]
    assert float(np.sqrt(np.mean(pd ** 2))) == pytest.approx(knee[best], rel=1e-9)  # the returned run is the best
    from drake_limb.simulation.report import run_report

    report = run_report(log.summary(), [])  # the history in report.md, the kept run marked
    assert "## Residual iterations" in report and f"| {best + 1} (kept) |" in report


@needs_data
def test_residual_options_are_checked():
    from drake_limb.errors import InputError

    path = ROOT / "diagrams/gait_ps_ss1_contact_so_nopassive.yaml"
    with pytest.raises(InputError, match="residual_iterations must be an integer"):
        load_scenario(path, {"controller.so.residual_iterations": -1})
    with pytest.raises(InputError, match="needs controller.kind: force_driven"):
        load_scenario(ROOT / "diagrams/gait_subject01.yaml", {"controller.so.residual_iterations": 1})
    with pytest.raises(InputError, match="residual_coordinates must be a list"):
        load_scenario(path, {"controller.so.residual_coordinates": "knee_angle_l"})
    for alpha in (0.0, 1.5):
        with pytest.raises(InputError, match="residual_relaxation must be in"):
            load_scenario(path, {"controller.so.residual_relaxation": alpha})
    with pytest.raises(InputError, match="activation_dynamics must be true or false"):
        load_scenario(path, {"controller.so.activation_dynamics": "yes"})
