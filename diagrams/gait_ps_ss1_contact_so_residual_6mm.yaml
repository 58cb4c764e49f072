# = gait_ps_ss1_contact_so_residual.yaml with the DM implant re-meshed at 6 mm edges
# (models/knee_dm_implant/meshes_6mm, tools/prepare_dm_implant.py --edge-length 0.006; the shipped set is 2 mm):
# ~600 instead of ~4100 contact polygons, the same residual iterations. Measured (benchmarks/RESULTS.md "A 6 mm
# PS scenario"): the whole command ~90 s instead of ~440 s; total TF RMSE vs eTibia 0.21 / 0.36 / 0.29 BW
# (selection / held-out / whole; 2 mm: 0.23 / 0.34 / 0.29). Peak pressures are ~1.7x the 2 mm mesh's and contact
# areas ~20 % larger: use the 2 mm scenario for pressure and area.
name: gait_ps_ss1_contact_so_residual_6mm
model: ../models/gc5_ps_left_contact_frontal/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: force_driven
  so: {reserve_weight: 1000.0, passive: exclude, residual_iterations: 8, residual_coordinates: [knee_angle_l],
       residual_relaxation: 0.5}
  activation_bounds: [0.01, 1.0]
  prescribe_gains: [2.0e4, 2.0e2]     # PD on hip flexion, knee, ankle, hip adduction [N m/rad, N m s/rad]
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
knee: {contact_mesh_dir: ../models/knee_dm_implant/meshes_6mm}
validation:
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
