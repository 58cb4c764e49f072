# The CONTACT knee (models/gc5_ps_left_contact, as gait_ps_ss1_contact.yaml) with the ground reaction PREDICTED by
# shoe-floor contact (as gait_ps_ss1_shoe.yaml): strategy A on Grand Challenge patient PS, trial ss1, one left gait
# cycle; predicted medial/lateral/total tibiofemoral force against the measured eTibia curves, predicted GRF against
# the measured one. The same scenario with `ground.mode: applied` is the applied-GRF case of the comparison
# (benchmarks/bench_shoe.py --trial ps_ss1_contact; RESULTS.md "Contact knee with predicted vs applied GRF").
# Slow: the knee's contact query dominates (~70 wall s per run).
name: gait_ps_ss1_contact_shoe
model: ../models/gc5_ps_left_contact/limb.yaml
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
  # Gains: the shoe scenarios' (the default job's divided by 4; see gait_ps_ss1_shoe.yaml), in both ground modes,
  # so that only the ground differs between the applied and the predicted case.
  gains:
    hip_flexion_l: [750.0, 1500.0, 15.0]
    knee_angle_l: [375.0, 750.0, 6.0]
    ankle_angle_l: [150.0, 300.0, 0.75]
muscles: {activation_time_constant: 0.010, deactivation_time_constant: 0.040, tendon: elastic}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
ground:
  mode: contact
  shoe: ../models/shoes/gc5_ps_left.yaml
  plates:
    - {name: plate_1, surface_center: [0.3, -0.006, 0.2], size: [0.6, 0.05, 0.9]}
    - {name: plate_2, surface_center: [-0.3, -0.006, 0.2], size: [0.6, 0.05, 0.4]}
    - {name: plate_3, surface_center: [0.9, -0.006, 0.2], size: [0.6, 0.05, 0.4]}
  floor: {height: -0.006, extent: [-1.5, 2.5, -1.0, 1.0]}
  friction: 0.8
  start_tolerance: 0.01
  # as gait_ps_ss1_shoe.yaml (contact mode only; the applied case keeps the model's prescribed gains)
  prescribed_feedforward: inverse_dynamics
  prescribed_gains_scale: {pelvis_ty: 0.01, hip_adduction_l: 0.1, hip_rotation_l: 0.1, subtalar_angle_l: 0.1,
                           mtp_angle_l: 0.1}
validation:
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
