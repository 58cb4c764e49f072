# Strategy C (predefined activations + PID with neural delay, METHODS §4) on the swing phase of the subject01 trial,
# right leg, on gait10dof18musc scaled to subject01: the model OpenSim CMC computed the predefined excitations for
# (data/subject01_walk/walk_subject_CMC_controls.sto, 0.63-1.89 s; identity map, the columns are this model's
# muscles). Window: maximum knee flexion (1.533 s, -69.5 deg) to full extension (1.821 s, +4.3 deg) of the
# RRA-adjusted kinematics CMC tracked; pelvis held still, hip and ankle follow the trial (PD), the knee is driven
# by the muscles. Case E of the paper (PID + CMC); zero gains for case B (open-loop CMC),
# controller.predefined.source: none for case C (PID only). benchmarks/strategy_c_cases.py runs the table.
name: swing_subject01_1018_c
model: ../models/gait10dof18musc_subject01/limb.yaml
trial:
  coordinates: ../data/subject01_walk/subject01_walk_RRA_Kinematics_q.sto
  grf: ../data/subject01_walk/subject01_walk_grf.mot
  start: 1.533
  end: 1.821
  hold: [pelvis_tilt, pelvis_tx, pelvis_ty]
controller:
  kind: predefined_pid
  coordinate: knee_angle_r
  gains: {knee_angle_r: [20.0, 20.0, 1.0]}     # the same gains as every strategy-C scenario (swing_ps_ss1_c,
                                                # swing_subject01_c); not tuned on this table
  neural_delay_s: 0.020
  prescribe_gains: [2.0e4, 2.0e2]
  predefined:
    source: cmc
    file: ../data/subject01_walk/walk_subject_CMC_controls.sto
    map: ../models/gait10dof18musc_subject01/cmc_map.yaml
muscles: {activation_time_constant: 0.010, deactivation_time_constant: 0.040, tendon: elastic}
simulation: {time_step: 0.002, log_period: 0.005, divergence_deg: 45.0}
output: {plots: true, sto: true, csv: true}
