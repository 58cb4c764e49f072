# Strategy D (EMG-assisted static optimization, then a muscle-force-driven knee; METHODS §5, Sci Rep 2020) on Grand
# Challenge patient PS, trial ss1, left leg, with the CONTACT knee (models/gc5_ps_left_contact).
# Step 1: per frame (every simulation.log_period) min sum(a^2) with the muscle moments equal to this plant's
# inverse-dynamics moments of hip/knee/ankle flexion, activations within +/-0.1 of the EMG envelope (rigid tendons;
# the patella on its track, the knee moment arms through it). Step 2: those muscle forces applied along the muscles'
# real paths of the contact-knee plant; knee flexion, hip and ankle follow the trial by PD (controller.prescribe_gains,
# their moments are the residuals in prescribed_actuation), the other 11 knee DOFs are free, held by the hydroelastic
# implant contact and the ligament bundles. Predicted medial/lateral/total tibiofemoral force vs measured eTibia.
name: gait_ps_ss1_contact_d
model: ../models/gc5_ps_left_contact/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: force_driven
  emg: {file: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
    map: grand_challenge_ps_gc5_left, time_offset: 5.141666666666667, normalization: trial_peak}
  so: {bound_width: 0.1, reserve_weight: 1000.0}
  prescribe_gains: [2.0e4, 2.0e2]     # PD on hip_flexion_l, knee_angle_l, ankle_angle_l [N m/rad, N m s/rad]
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d
  emg_map: grand_challenge_ps_gc5_left
  emg_time_offset: 5.141666666666667
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
