# Variant of gait_ps_ss1_contact_b.yaml (issue #5, b_trim): the hinge knee's trim gains 1e9 / 1e6 made stable on the
# free patella by a LINEARLY IMPLICIT trim (controller.trim.integration: implicit; controllers/emg_trim.py): the
# trim force is the backward-Euler spring-damper's, solved with the plant's mass matrix, (I + h D R M^-1 R^T) dF =
# K (e + h e') + C e', D = diag(hK + C), the muscles at their bounds held (active set). With the explicit trim these
# gains diverge at 1 ms (see gait_ps_ss1_contact_b.yaml). Measured 2026-12-13 over the whole cycle: runs to the end,
# tracking 1.09 / 2.98 / 1.16 deg, but the tibiofemoral force is worse than the committed 3e8 / 1e5 explicit trim
# (total RMSE 3.32 vs 1.35 BW vs eTibia; peak 8.0 vs 5.7 BW): benchmarks/RESULTS.md (benchmarks/strategy_b_trim.py).
name: gait_ps_ss1_contact_b_implicit
model: ../models/gc5_ps_left_contact/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: emg_trim
  emg: {file: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
    map: grand_challenge_ps_gc5_left, time_offset: 5.141666666666667}
  trim: {stiffness: 1000000000.0, damping: 1000000.0, integration: implicit}
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d
  emg_map: grand_challenge_ps_gc5_left
  emg_time_offset: 5.141666666666667
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
