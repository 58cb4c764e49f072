"""Strategy D, step 1: per-frame EMG-assisted static optimization along a trial (METHODS §5; Sci Rep 2020).

At every logged frame of the trial window: inverse-dynamics moments τ_ID of the tracked coordinates from the plant
(gravity, inertia, measured ground force), moment arms and rigid-tendon forces from the muscle paths at the
trial's kinematics, and the activations minimizing Σ a² with Rᵀ(F_active ⊙ a + F_passive) + r = τ_ID, bounded by
[EMG − w, EMG + w] ∩ [0.02, 1] for muscles with EMG (w = ``controller.so.bound_width``, 0.1) and [0.02, 1]
otherwise (EMG normalised to the trial's peak, or with per-channel gains calibrated against a minimum-effort SO on
``controller.emg.calibration_window``: ``controller.emg.normalization``), with heavily weighted reserves r (``drake_limb.optimization.static_optimization``). The result is a
``SimulationLog`` whose motion is the trial's, so it is written, summarized and compared like a simulation.
The per-frame maths is ``drake_limb.controllers.force_table.emg_assisted_forces``; step 2 (the forces driving the
contact knee with flexion prescribed, controller kind ``force_driven``) is wired in ``drake_limb.diagrams``
(diagrams/gait_ps_ss1_contact_d.yaml).
"""

from __future__ import annotations

import time as wall

import numpy as np

from drake_limb.diagrams import emg_so_inputs, load_model_and_trial
from drake_limb.controllers.force_table import emg_assisted_forces
from drake_limb.muscles.contraction import MuscleArrays
from drake_limb.muscles.paths import MusclePaths
from drake_limb.plant.inverse_dynamics import inverse_dynamics, plant_positions, plant_velocities
from drake_limb.plant.limb_plant import ContinuousLimbPlant
from drake_limb.scenario import Scenario
from drake_limb.simulation.simulate import SimulationLog


def run_emg_assisted_so(scenario: Scenario) -> SimulationLog:
    start_wall = wall.perf_counter()
    model, trial = load_model_and_trial(scenario)
    description = model.description
    limb = ContinuousLimbPlant(model)
    paths = MusclePaths(limb.plant, description.muscles, limb.coupled_offsets)
    arrays = MuscleArrays.from_muscles(description.muscles)
    period = scenario.number("simulation.log_period", positive=True)
    times = np.arange(trial.start, trial.end + 0.5 * period, period)
    q = plant_positions(limb, trial, trial.q(times))
    v = plant_velocities(limb, trial, trial.q(times, 1))
    tau = inverse_dynamics(limb, trial, times, scenario.get("trial.grf_body"))
    tracked = model.tracked_coordinates
    vi = [limb.v_index(c) for c in tracked]
    names = [m.name for m in description.muscles]
    d = emg_assisted_forces(paths, arrays, q, v, tau[:, vi], vi, **emg_so_inputs(scenario, times, names),
                            bound_width=scenario.number("controller.so.bound_width"),
                            reserve_weight=scenario.number("controller.so.reserve_weight", positive=True),
                            time=times, muscles=names, coordinates=tracked)
    so = d.result
    coords = limb.coordinates
    pv = [limb.v_index(c) for c in limb.prescribed]
    return SimulationLog(
        scenario=scenario.name, time=times, coordinates=coords,
        q=np.stack([q[:, limb.q_index(c)] for c in coords], axis=1), q_reference=trial.q(times),
        plant_state=np.hstack([q, v]), tracked=tracked, muscles=names, activation=so.activations,
        excitation=so.activations, tendon_force=so.muscle_forces, norm_fiber_length=d.norm_fiber_length,
        moment_command=tau[:, vi], reserve_moment=so.reserves, prescribed=list(limb.prescribed),
        prescribed_actuation=tau[:, pv], grf=trial.grf_at(times), pcsa=model.pcsa(),
        body_weight=model.mass * 9.80665, wall_time=wall.perf_counter() - start_wall,
        extra={"static_optimization": {"frames": int(len(times)), "failed_frames": int((~so.success).sum()),
                                       "frames_with_reserves": int(len(so.reserve_frames)),
                                       "emg_normalization": scenario.get("controller.emg.normalization"),
                                       **({"emg_calibration": d.calibration.summary()} if d.calibration else {})}})
