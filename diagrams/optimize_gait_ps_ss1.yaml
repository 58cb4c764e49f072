# Direct collocation on PS ss1 compared with strategy A (gait_ps_ss1.yaml repeated below: its run
# is the warm start and the comparison), same model, trial and tendon model.
# Strategy A on Grand Challenge patient PS, trial ss1 (instrumented left knee), one left gait cycle.
# Data read from the workspace's shared Grand Challenge folder (see models/gc5_ps_left/limb.yaml).
name: optimize_gait_ps_ss1
model: ../models/gc5_ps_left/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: pid_recruitment
  mode: moment
  recruitment: pcsa
  feedforward: inverse_dynamics
  activation_bounds: [0.02, 1.0]
  reserve_limit: 200.0
  gains:
    hip_flexion_l: [3000.0, 6000.0, 60.0]
    knee_angle_l: [1500.0, 3000.0, 24.0]
    ankle_angle_l: [600.0, 1200.0, 3.0]
muscles: {activation_time_constant: 0.010, deactivation_time_constant: 0.040, tendon: rigid}  # as the collocation
simulation: {time_step: 0.002, log_period: 0.005, divergence_deg: 20.0}
output: {plots: true, sto: true, csv: true}
validation:
  emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d
  emg_map: grand_challenge_ps_gc5_left
  emg_time_offset: 5.141666666666667   # = 617/120 s: the IK/GRF files start at c3d frame 618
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
