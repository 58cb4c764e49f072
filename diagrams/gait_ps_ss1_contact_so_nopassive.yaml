# Static optimization WITHOUT the fibers' passive force, a >= 0.01, driving the CONTACT knee; Grand Challenge patient PS,
# trial ss1, left leg. The configuration benchmarks/knee_accuracy_ps.py selected (lowest total RMSE vs eTibia on the
# FIRST HALF of the cycle only; the second half held out). Otherwise identical to gait_ps_ss1_contact_so.yaml.
# Stated choices (none fitted to eTibia):
#   controller.so.passive: exclude — F = F_active * a, no passive fiber force in the SO or in the applied forces: what
#     OpenSim 3.x static optimization does (opensim-core #439, #3910), i.e. the SO + JointReaction pipeline of Modenese
#     et al. 2021 on this GC5 model; GC5's passive quadriceps (~650-880 N at 60 deg knee flexion in swing, rigid
#     tendon) exceed in vivo passive knee moments (Silder et al. 2007; Uhlrich et al. 2022 recalibrated the Rajagopal
#     model's passive curves for this reason).
#   controller.activation_bounds: [0.01, 1.0] — the GC5 muscles' own minimum_activation (Millard2012EquilibriumMuscle
#     in GC5.osim) instead of strategy A's 0.02 (Navacchia 2019).
name: gait_ps_ss1_contact_so_nopassive
model: ../models/gc5_ps_left_contact/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: force_driven
  so: {reserve_weight: 1000.0, passive: exclude}
  activation_bounds: [0.01, 1.0]
  prescribe_gains: [2.0e4, 2.0e2]     # PD on hip_flexion_l, knee_angle_l, ankle_angle_l [N m/rad, N m s/rad]
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
