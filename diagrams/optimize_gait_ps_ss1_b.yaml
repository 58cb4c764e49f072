# Direct collocation on PS ss1 compared with strategy B (gait_ps_ss1_b.yaml repeated below: its run
# is the warm start and the comparison), same model, trial and tendon model.
# Strategy B (EMG-driven feedforward with feedback trim on musculotendon length, Razu & Guess 2018; METHODS §3) on
# Grand Challenge patient PS, trial ss1, left leg: EMG envelope -> activation dynamics -> Hill force (inextensible
# tendon), plus a PCSA-scaled trim force per muscle on the length error against the IK lengths. Muscles without EMG
# carry passive force only (plus trim). No reserves.
# Trim gains [N/m and N s/m per m^2 of PCSA]: 1e9 / 1e6 with a 1 ms step (stiffer or with 2 ms it diverges;
# softer tracks worse: 3e8 gave ~1 deg over 0-0.5 s).
name: optimize_gait_ps_ss1_b
model: ../models/gc5_ps_left/limb.yaml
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
  trim: {stiffness: 1000000000.0, damping: 1000000.0}
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0}
output: {plots: true, sto: true, csv: true}
validation: {emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
  emg_map: grand_challenge_ps_gc5_left, emg_time_offset: 5.141666666666667}
optimization:
  # 0.15-0.50 s: stance of the left leg after the loading response (PS ss1 starts at heel strike), 21 knots.
  window: [0.15, 0.50]
  knots: 21
  weights: {activation: 1.0, tracking: 1000.0, reserve: 1.0, excitation: 0.001}
  reserve_limit: 200.0
  solver: snopt
  tolerance: 1.0e-4
  max_iterations: 1000
  torque_scale: 10.0
  warm_start: strategy_a
