# Direct collocation (METHODS §6) of the default gait job (gait_subject01.yaml, strategy A, repeated below so
# the strategy-A comparison and warm start run the same model and trial) plus an optimization block.
name: optimize_gait_subject01
model: ../models/gait2392_subject01/limb.yaml
subject: {mass: 72.6}
trial:
  coordinates: ../data/subject01_walk/subject01_walk1_ik.mot
  grf: ../data/subject01_walk/subject01_walk_grf.mot
  grf_body: calcn
  grf_columns: {force: ground_force_v, point: ground_force_p, torque: ground_torque_}
  start: 0.618
  end: 1.853
  filter_hz: 6.0
  events: {toe_off: 1.410}  # right toe-off (vertical GRF < 20 N); reserves are reported per phase
controller:
  kind: pid_recruitment
  mode: moment              # PID -> joint moment + inverse-dynamics feedforward; "activation": Navacchia's form
  recruitment: pcsa         # or "equal"
  feedforward: inverse_dynamics
  activation_bounds: [0.02, 1.0]
  reserve_limit: 200.0      # N m; reserve moment where saturated muscles fall short (reported in summary.json)
  gains:                    # [kp N m/rad, ki N m/(rad s), kd N m s/rad]
    hip_flexion_r: [3000.0, 6000.0, 60.0]
    knee_angle_r: [1500.0, 3000.0, 24.0]
    ankle_angle_r: [600.0, 1200.0, 3.0]
muscles:
  activation_time_constant: 0.010
  deactivation_time_constant: 0.040
  tendon: elastic           # "rigid" or "elastic" (implicit fiber-tendon step; gait2392 tendons need it)
simulation:
  time_step: 0.002          # s; 1 ms gives the same forces within 1 % and 10x smaller RMSE at 1.8x the cost
  log_period: 0.005         # s, results sampled at 200 Hz
  divergence_deg: 20.0
output: {plots: true, sto: true, csv: true}
validation:
  muscle_forces: ../data/subject01_walk/subject01_StaticOptimization_force.sto   # OpenSim SO, same trial (gait2392)
optimization:
  # 0.75-1.10 s: mid-stance, after the loading response (heel strike 0.618 s) and before push-off (toe-off 1.410 s).
  # 0.35 s keeps the problem tractable (21 knots, ~1050 variables) and stays where the muscles meet the ID moments.
  window: [0.75, 1.10]
  knots: 21                 # h = 17.5 ms; 36 knots needed > 500 SNOPT major iterations (102 s)
  weights: {activation: 1.0, tracking: 1000.0, reserve: 1.0, excitation: 0.001}
  # a^2, (q - q_ref)^2 [1/rad^2], r^2 [1/(N m)^2], (u - a)^2 (removes the trapezoid's excitation ringing)
  reserve_limit: 200.0      # N m
  solver: snopt             # or ipopt
  tolerance: 1.0e-4
  max_iterations: 1000
  torque_scale: 10.0        # N m: the dynamics residual enters the NLP divided by this
  warm_start: strategy_a
  tendon: rigid             # the collocation's stated simplification beside the elastic strategy A; the elastic
                            # collocation (same muscles.tendon as the simulation): optimize_gait_subject01_elastic.yaml
