# EMG normalization 'calibrated' (no MVC trials exist for PS; drake_limb/emg/calibration.py): per EMG channel a gain
# fitted so the scaled trial-peak envelope best matches an unconstrained minimum-effort static optimization
# (sum a^2, bounds [0.02, 1], no EMG) on the frames of the first half of the trial window, 0-0.545 s (Lloyd &
# Besier 2003; Sartori et al. 2012); the +/-0.1 bounds then use the scaled envelopes over the whole trial, and the
# second half is held out. Otherwise identical to gait_ps_ss1_d.yaml:
# Strategy D, step 1 (EMG-assisted static optimization, METHODS §5) on Grand Challenge patient PS, trial ss1, left
# leg: per frame, min sum(a^2) with the muscle moments equal to the inverse-dynamics moments and activations within
# +/-0.1 of the EMG envelope (rigid tendons). Step 2, the forces driving the contact knee, is not wired yet.
name: gait_ps_ss1_d_calibrated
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
    map: grand_challenge_ps_gc5_left, time_offset: 5.141666666666667, normalization: calibrated,
    calibration_window: [0.0, 0.545]}
  so: {bound_width: 0.1, reserve_weight: 1000.0}
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.002, log_period: 0.005, divergence_deg: 20.0}
output: {plots: true, sto: true, csv: true}
validation: {emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
  emg_map: grand_challenge_ps_gc5_left, emg_time_offset: 5.141666666666667}
