# The default job (gait_subject01.yaml: strategy A, OpenSim subject01, one right gait cycle 0.618-1.853 s) with
# the CONTACT knee: the DM implant knee (models/gait2392_subject01_contact: DM's implant meshes and 148 Blankevoort bundles)
# registered into gait2392's right limb; 11 secondary knee DOFs free, held by hydroelastic contact and ligaments; the
# quadriceps insert on the added patella. Identical to gait_subject01.yaml except the model, time step 1 ms (the
# contact knee's, as gait_ps_ss1_contact.yaml), settle_s 0 (the free coordinates start at their static equilibrium
# at the first frame, drake_limb.knee.limb_knee_gait.settled_secondary) and no OpenSim SO comparison file.
# No measured knee force exists for subject01. Slow: tens of wall s per simulated s (the contact query dominates).
name: gait_subject01_contact
model: ../models/gait2392_subject01_contact/limb.yaml
subject: {mass: 72.6}
trial:
  coordinates: ../data/subject01_walk/subject01_walk1_ik.mot
  grf: ../data/subject01_walk/subject01_walk_grf.mot
  grf_body: calcn
  grf_columns: {force: ground_force_v, point: ground_force_p, torque: ground_torque_}
  start: 0.618
  end: 1.853
  filter_hz: 6.0
  events: {toe_off: 1.410}
controller:
  kind: pid_recruitment
  mode: moment
  recruitment: pcsa
  feedforward: inverse_dynamics
  activation_bounds: [0.02, 1.0]
  reserve_limit: 200.0
  gains:
    hip_flexion_r: [3000.0, 6000.0, 60.0]
    knee_angle_r: [1500.0, 3000.0, 24.0]
    ankle_angle_r: [600.0, 1200.0, 3.0]
muscles:
  activation_time_constant: 0.010
  deactivation_time_constant: 0.040
  tendon: elastic
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
