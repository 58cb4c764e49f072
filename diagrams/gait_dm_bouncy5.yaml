# Strategy A on Grand Challenge patient DM (TKA, instrumented RIGHT knee), "bouncy" gait trial bouncy5: one right gait
# cycle from heel strike on force plate 1 (the next right heel strike is off the plates, so the window ends before it).
# Front end: markers -> IK by drake_limb on the hinge-knee DM model, unscaled (DM.osim is subject-specific and DM has
# no static trial); reproduce models/dm_right_hinge/ik/DM_bouncy5_ik.mot with
#   drake-limb ik ../shared/data/grand_challenge_DM_sixth_jam/experimental_data/motion_analysis/DM_bouncy5_new.trc \
#     --model models/dm_right_hinge/limb.yaml --markers models/markers/dm_right.yaml --lock mtp_angle_r=0 --out OUT
# GRF: plate 1 -> calcn_r (DM_bouncy5_external_loads.xml), read from the workspace's shared data.
name: gait_dm_bouncy5
model: ../models/dm_right_hinge/limb.yaml
trial:
  coordinates: ../models/dm_right_hinge/ik/DM_bouncy5_ik.mot
  grf: ../../shared/data/grand_challenge_DM_sixth_jam/experimental_data/motion_analysis/DM_bouncy5_grf.sto
  grf_body: calcn
  grf_columns: {force: ground_force_1_v, point: ground_force_1_p, torque: ground_torque_1_}
  start: 1.85
  end: 3.05
  filter_hz: 6.0
controller:
  kind: pid_recruitment
  mode: moment
  recruitment: pcsa
  feedforward: inverse_dynamics
  activation_bounds: [0.02, 1.0]
  reserve_limit: 200.0
  gains:
    hip_flex_r: [3000.0, 6000.0, 60.0]
    knee_flex_r: [1500.0, 3000.0, 24.0]
    ankle_flex_r: [600.0, 1200.0, 3.0]
muscles: {activation_time_constant: 0.010, deactivation_time_constant: 0.040, tendon: elastic}
simulation: {time_step: 0.002, log_period: 0.005, divergence_deg: 20.0}
output: {plots: true, sto: true, csv: true}
