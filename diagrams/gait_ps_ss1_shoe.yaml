# Ground reaction PREDICTED by shoe-floor contact (METHODS §3), not applied; the measured GRF is only compared
# (summary.json: ground_reaction_vs_measured; grf_comparison.png). Otherwise as gait_ps_ss1.yaml:
# Strategy A on Grand Challenge patient PS, trial ss1 (instrumented left knee), one left gait cycle.
# Data read from the workspace's shared Grand Challenge folder (see models/gc5_ps_left/limb.yaml).
name: gait_ps_ss1_shoe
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
  # Gains: the default job's divided by 4. In stance the leg is a closed chain (pelvis prescribed, foot on the
  # ground) and the PID's endpoint stiffness (~kp / r^2, r the knee's small lever arm near extension) turns sub-mm
  # inconsistencies between the IK foot height and the ground into hundreds of N. Chosen on subject01 by its stance
  # GRF RMSE (stated: a choice made on the GRF; vertical 0.25 BW with the default gains, 0.17 BW with these, tracking
  # RMSE ~1 deg) before the ground block's compliance below; re-checked with it on subject01: default gains
  # vertical/AP 0.060/0.044 BW, these 0.051/0.016 BW. PS ss1 is held out.
  gains:                    # [kp N m/rad, ki N m/(rad s), kd N m s/rad]
    hip_flexion_l: [750.0, 1500.0, 15.0]
    knee_angle_l: [375.0, 750.0, 6.0]
    ankle_angle_l: [150.0, 300.0, 0.75]
muscles: {activation_time_constant: 0.010, deactivation_time_constant: 0.040, tendon: elastic}
simulation: {time_step: 0.002, log_period: 0.005, divergence_deg: 20.0}
output: {plots: true, sto: true, csv: true}
ground:
  mode: contact
  shoe: ../models/shoes/gc5_ps_left.yaml
  # The three force plates of the trial's c3d (FORCE_PLATFORM:CORNERS, mm, z up) in OpenSim's frame
  # (x = -x_c3d, y = z_c3d, z = y_c3d; checked: plate 3's unloaded CoP in the GRF file is its centre, 0.9/0.2 m),
  # surfaces at y = -0.006 m; the floor around them at the same height.
  plates:
    - {name: plate_1, surface_center: [0.3, -0.006, 0.2], size: [0.6, 0.05, 0.9]}
    - {name: plate_2, surface_center: [-0.3, -0.006, 0.2], size: [0.6, 0.05, 0.4]}
    - {name: plate_3, surface_center: [0.9, -0.006, 0.2], size: [0.6, 0.05, 0.4]}
  floor: {height: -0.006, extent: [-1.5, 2.5, -1.0, 1.0]}
  friction: 0.8
  start_tolerance: 0.01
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
  prescribed_gains_scale: {pelvis_ty: 0.01, hip_adduction_l: 0.1, hip_rotation_l: 0.1, subtalar_angle_l: 0.1,
                           mtp_angle_l: 0.1}

validation:
  emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d
  emg_map: grand_challenge_ps_gc5_left
  emg_time_offset: 5.141666666666667   # = 617/120 s: the IK/GRF files start at c3d frame 618
