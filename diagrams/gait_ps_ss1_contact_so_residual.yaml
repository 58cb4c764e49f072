# = gait_ps_ss1_contact_so_nopassive_frontal.yaml (force-driven minimum-effort SO on the 35-muscle PS contact knee,
# hip adduction muscle-driven, passive fiber force excluded, a >= 0.01) plus residual iterations on knee flexion
# (controller.so.residual_*, drake_limb/simulation/simulate.py): the SO balances the rigid-knee inverse dynamics, but
# the contact knee's own force has a moment about the implant's flexion axis, which the PD holding the flexion
# carried (RMS 12 N m). Each rerun adds half (residual_relaxation 0.5) of the previous run's PD moment to the SO's
# knee target, so the muscles carry it; the whole PD moment (1.0) made the knee target oscillate frame to frame in
# terminal swing. Up to 8 reruns, stopping when the knee residual stops falling and keeping the best run
# (12.1 -> 4.4 -> 2.7 -> 2.1 -> 1.9 -> 1.75 -> 1.71 -> 1.73 N m: the 7th run). Only the knee: feeding back the
# hip's residual made it grow. Eight runs in one command (~7 min). Nothing here is fitted to eTibia
# (benchmarks/RESULTS.md "SO residual iterations", "Under-relaxed residual iterations").
name: gait_ps_ss1_contact_so_residual
model: ../models/gc5_ps_left_contact_frontal/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: force_driven
  so: {reserve_weight: 1000.0, passive: exclude, residual_iterations: 8, residual_coordinates: [knee_angle_l],
       residual_relaxation: 0.5}
  activation_bounds: [0.01, 1.0]
  prescribe_gains: [2.0e4, 2.0e2]     # PD on hip flexion, knee, ankle, hip adduction [N m/rad, N m s/rad]
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
