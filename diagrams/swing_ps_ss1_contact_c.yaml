# Strategy C (predefined activations + PID with neural delay, METHODS §4) on the swing phase of Grand Challenge
# patient PS, trial ss1, left leg, with the CONTACT knee (models/gc5_ps_left_contact: 11 secondary knee DOFs free,
# hydroelastic implant contact, ligament bundles): maximum knee flexion (0.792 s) to full extension (1.05 s); pelvis
# held still, hip and ankle follow the trial (PD), the knee flexion is driven by the muscles. Case D of the paper
# (PID + EMG RMS), as swing_ps_ss1_c.yaml but with a 1 ms step (the free 1 kg patella; 2 ms is not stable).
# The knee force over the swing is compared with that window of the measured eTibia cycle by
# benchmarks/strategies_knee_ps.py (the run's own summary compares only whole-cycle runs).
# The free knee coordinates settle statically at this window's 69.3 deg before the motion (knee/limb_knee_gait.
# settled_secondary extends its settle until they are at rest: 0.5 s here). Measured: knee RMSE 8.25 deg over
# the swing, 86 wall s per simulated s (machine shared).
name: swing_ps_ss1_contact_c
model: ../models/gc5_ps_left_contact/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  start: 0.792
  end: 1.05
  hold: [pelvis_tilt, pelvis_list, pelvis_rotation, pelvis_tx, pelvis_ty, pelvis_tz]
controller:
  kind: predefined_pid
  coordinate: knee_angle_l
  gains: {knee_angle_l: [20.0, 20.0, 1.0]}     # excitation per rad, per (rad s), per (rad/s) on the delayed error
  neural_delay_s: 0.020
  prescribe_gains: [2.0e4, 2.0e2]
  predefined:
    source: emg_rms
    file: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d
    map: grand_challenge_ps_gc5_left
    time_offset: 5.141666666666667
    rms_window_s: 0.1
    delay_s: 0.020
muscles: {activation_time_constant: 0.010, deactivation_time_constant: 0.040, tendon: elastic}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 45.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d
  emg_map: grand_challenge_ps_gc5_left
  emg_time_offset: 5.141666666666667
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
