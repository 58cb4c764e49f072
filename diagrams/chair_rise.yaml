# Strategy A (PID + ID feedforward + group recruitment) tracking the predicted chair rise of
# diagrams/chair_rise_predict.yaml (no licensed chair-rise recording exists): OpenSim Moco's squat-to-stand model,
# foot welded to ground, zero ground force. Regenerate the trial with
# `python benchmarks/bench_chair_rise.py` (or drake_limb.optimization.predictive.predict).
name: chair_rise
model: ../models/moco_squat_to_stand/limb_bilateral.yaml
trial:
  coordinates: ../results/chair_rise/chair_rise_predicted.mot
  grf: ../results/chair_rise/chair_rise_zero_grf.mot
  grf_body: calcn_r
  filter_hz: null            # optimal (smooth) motion, resampled at 200 Hz: not filtered
controller:
  kind: pid_recruitment
  mode: moment
  recruitment: pcsa
  feedforward: inverse_dynamics
  activation_bounds: [0.02, 1.0]
  reserve_limit: 200.0       # N m
  gains:                     # [kp N m/rad, ki N m/(rad s), kd N m s/rad]
    hip_flexion_r: [2500.0, 5000.0, 50.0]
    knee_angle_r: [2500.0, 5000.0, 50.0]
    ankle_angle_r: [1000.0, 2000.0, 10.0]
muscles:
  activation_time_constant: 0.010
  deactivation_time_constant: 0.040
  tendon: rigid              # as the collocation
simulation:
  time_step: 0.001
  log_period: 0.005
  divergence_deg: 20.0
output: {plots: false, sto: true, csv: false}
