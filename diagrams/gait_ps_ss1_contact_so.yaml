# Pure static optimization (no EMG) driving the CONTACT knee, Grand Challenge patient PS, trial ss1, left leg: strategy D
# (controller kind force_driven, drake_limb/controllers/force_table.py) with the EMG bands left out, i.e. the classic
# minimum-effort SO of the Grand Challenge literature. Step 1: per frame (every simulation.log_period)
# min sum(a^2) with the muscle moments equal to this plant's inverse-dynamics moments of hip/knee/ankle flexion,
# activations in [0.02, 1] (no controller.emg: no EMG bounds; rigid tendons; the patella on its track, the knee
# moment arms through it). Step 2: those forces applied along the muscles' real paths of the contact-knee plant;
# hip, knee flexion and ankle follow the trial by PD (controller.prescribe_gains), the other 11 knee DOFs are free,
# held by the hydroelastic implant contact and the ligament bundles. Nothing here is fitted to eTibia; the
# comparison of this and the other configurations is benchmarks/knee_accuracy_ps.py.
name: gait_ps_ss1_contact_so
model: ../models/gc5_ps_left_contact/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: force_driven
  so: {reserve_weight: 1000.0}
  prescribe_gains: [2.0e4, 2.0e2]     # PD on hip_flexion_l, knee_angle_l, ankle_angle_l [N m/rad, N m s/rad]
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
