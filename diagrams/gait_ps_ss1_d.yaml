# Strategy D, step 1 (EMG-assisted static optimization, METHODS §5) on Grand Challenge patient PS, trial ss1, left
# leg: per frame, min sum(a^2) with the muscle moments equal to the inverse-dynamics moments and activations within
# +/-0.1 of the EMG envelope normalized to its peak in this trial (controller.emg.normalization: trial_peak; see
# gait_ps_ss1_d_calibrated.yaml for the calibrated gains) (rigid tendons). Step 2, the forces driving the contact knee:
# gait_ps_ss1_contact_d.yaml.
name: gait_ps_ss1_d
model: ../models/gc5_ps_left/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: emg_assisted_so
  emg: {file: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
    map: grand_challenge_ps_gc5_left, time_offset: 5.141666666666667, normalization: trial_peak}
  so: {bound_width: 0.1, reserve_weight: 1000.0}
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.002, log_period: 0.005, divergence_deg: 20.0}
output: {plots: true, sto: true, csv: true}
validation: {emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
  emg_map: grand_challenge_ps_gc5_left, emg_time_offset: 5.141666666666667}
