# Strategy A on Grand Challenge patient PS, trial ss1 (left leg), with the NATIVE contact knee
# (models/gc5_ps_left_contact_native: Lenhart 2015's ligaments and primitive cartilage registered into GC5; 11 secondary
# knee DOFs free, held by hydroelastic contact and 75 Blankevoort bundles). Identical to gait_ps_ss1_contact.yaml
# (the DM implant set) except for the name and the model: the knee parameter set is chosen by the model file. Predicted medial/lateral/total tibiofemoral force against the measured eTibia curves.
# Slow: ~30 wall s per simulated s (the contact query dominates).
name: gait_ps_ss1_contact_native
model: ../models/gc5_ps_left_contact_native/limb.yaml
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
muscles: {activation_time_constant: 0.010, deactivation_time_constant: 0.040, tendon: elastic}
# settle_s 0: the knee's free coordinates start at their static equilibrium at the first frame instead
# (drake_limb.knee.limb_knee_gait.settled_secondary; a settling phase at t < 0 does not step the plant).
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
