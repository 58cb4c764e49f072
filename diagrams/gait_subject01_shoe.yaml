# Strategy A with the ground reaction PREDICTED by shoe-floor contact (METHODS §3), not applied; the measured GRF
# is only compared (summary.json: ground_reaction_vs_measured; grf_comparison.png). Otherwise the default job:
# strategy A (PID tracking with PCSA group recruitment) of the OpenSim subject01 walking trial,
# one whole right gait cycle, heel strike (0.618 s) to the next heel strike (1.853 s); toe-off at 1.410 s.
name: gait_subject01_shoe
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
  # Gains: the default job's divided by 4. In stance the leg is a closed chain (pelvis prescribed, foot on the
  # ground) and the PID's endpoint stiffness (~kp / r^2, r the knee's small lever arm near extension) turns sub-mm
  # inconsistencies between the IK foot height and the ground into hundreds of N. Chosen on subject01 by its stance
  # GRF RMSE (stated: a choice made on the GRF; vertical 0.25 BW with the default gains, 0.17 BW with these, tracking
  # RMSE ~1 deg) before the ground block's compliance below; re-checked with it on subject01: default gains
  # vertical/AP 0.060/0.044 BW, these 0.051/0.016 BW. PS ss1 is held out.
  gains:                    # [kp N m/rad, ki N m/(rad s), kd N m s/rad]
    hip_flexion_r: [750.0, 1500.0, 15.0]
    knee_angle_r: [375.0, 750.0, 6.0]
    ankle_angle_r: [150.0, 300.0, 0.75]
muscles:
  activation_time_constant: 0.010
  deactivation_time_constant: 0.040
  tendon: elastic           # "rigid" or "elastic" (implicit fiber-tendon step; gait2392 tendons need it)
simulation:
  time_step: 0.002          # s; 1 ms gives the same forces within 1 % and 10x smaller RMSE at 1.8x the cost
  log_period: 0.005         # s, results sampled at 200 Hz
  divergence_deg: 20.0
output: {plots: true, sto: true, csv: true}
ground:
  mode: contact             # "applied": the measured GRF on trial.grf_body (the default job)
  shoe: ../models/shoes/gait2392_subject01_right.yaml
  # The trial's world follows the subject: in stance the foot moves backwards at 1.127 m/s (the calcn origin's
  # x speed over foot-flat, |pitch| <= 1 deg, 0.773-0.948 s, in the IK kinematics), as on a treadmill, and the GRF
  # file's CoP moves with it. So the ground is one belt at that speed; its surface is the GRF file's CoP height.
  plates:
    - {name: belt, surface_center: [1.0, -0.0075, 0.1], size: [6.0, 0.05, 1.0], velocity: [-1.127, 0.0, 0.0]}
  friction: 0.8
  start_tolerance: 0.01     # m: at heel strike the shoe must touch the belt within this
  # Contact-mode compliance of the prescribed coordinates (drake_limb/diagrams.py: scaled_prescribed_gains,
  # prescribed_feedforward). With the pelvis prescribed and the foot on the floor the leg is a closed chain: each
  # prescribed coordinate's ID moment is fed forward (else a PD carries it only through a tracking error), and
  # - pelvis_ty x 0.01 (2e4 N/m): the pelvis is held up/down by its ID force (the rest of the body's weight and
  #   inertia) instead of a 2e6 N/m spring, so a mm of mismatch between the IK foot height and the floor is a few mm
  #   of pelvis height (max 3.8 mm on subject01, 7.5 mm on PS) instead of hundreds of N of vertical force. Chosen on
  #   subject01 by a kinematic criterion: the softest of x0.1/0.01/0.001 keeping the pelvis within 5 mm of the IK
  #   (x0.001: 11 mm). PS is held out.
  # - hip_adduction/hip_rotation/subtalar/mtp x 0.1: these follow the IK stiffly but cannot all be consistent with
  #   the sole's grip (and the IK's mtp is locked at 0, so the toes would dig in at heel-off); x0.1 lets them yield
  #   (<1 deg at the hip, ~2-5 deg at subtalar/mtp). Chosen on subject01 (x0.01 diverged in swing there).
  prescribed_feedforward: inverse_dynamics
  prescribed_gains_scale: {pelvis_ty: 0.01, hip_adduction_r: 0.1, hip_rotation_r: 0.1, subtalar_angle_r: 0.1,
                           mtp_angle_r: 0.1}

validation:
  muscle_forces: ../data/subject01_walk/subject01_StaticOptimization_force.sto   # OpenSim SO, same trial (gait2392)
