# Strategy B (EMG-driven feedforward with feedback trim on musculotendon length, Razu & Guess 2018; METHODS §3) on
# Grand Challenge patient PS, trial ss1, left leg, with the CONTACT knee (models/gc5_ps_left_contact: DM's implant
# and ligaments registered into GC5; 11 secondary knee DOFs free, held by hydroelastic contact and Blankevoort
# bundles). Same EMG feedforward and PCSA-scaled trim as gait_ps_ss1_b.yaml; the IK musculotendon lengths are
# taken with the patella on the limb's track phi(knee angle) (the quadriceps end on the free patella).
# Predicted medial/lateral/total tibiofemoral force against the measured eTibia curves.
name: gait_ps_ss1_contact_b
model: ../models/gc5_ps_left_contact/limb.yaml
trial:
  coordinates: ../../shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot
  grf: ../../shared/data/grand_challenge_PS_fifth_modenese/ExternalLoads/PS_ngait_og_ss1_kinetics.mot
  grf_body: calcn
  grf_columns: {force: 1_ground_force_v, point: 1_ground_force_p, torque: 1_ground_torque_}
  filter_hz: 6.0
controller:
  kind: emg_trim
  emg: {file: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
    map: grand_challenge_ps_gc5_left, time_offset: 5.141666666666667}
  # Trim gains [N/m and N s/m per m^2 of PCSA] softer than the hinge knee's 1e9 / 1e6: the quadriceps end on the
  # free 1 kg patella, and the trim (evaluated at the step's start) with c = 1e6 * 0.0118 m^2 = 1.2e4 N s/m on it
  # exceeds the explicit limit c dt / m < 2 at dt = 1 ms: 1e9 / 1e6 and 1e9 / 1e5 diverged (knee +42 deg at
  # 0.08 s, +23 deg at 0.18 s); 3e8 / 1e5 tracked within 0.73 deg over 0-0.2 s.
  # bound: activation (issue #5, 2026-12-13; controllers/emg_trim.py): the trim as an activation correction, a + da
  # in [0, 1] (no push, never beyond F_max f_L f_V cos(alpha)). Measured over the cycle against the unbounded trim:
  # TF total RMSE vs eTibia 0.93 vs 1.35 BW, peak total 3.89 vs 5.66 BW, tracking 2.08 / 3.12 / 0.40 vs
  # 1.59 / 3.89 / 0.38 deg. A linearly implicit trim (integration: implicit) is stable with the hinge's 1e9 / 1e6
  # but loads the knee more (gait_ps_ss1_contact_b_implicit.yaml); benchmarks/RESULTS.md, benchmarks/strategy_b_trim.py.
  trim: {stiffness: 300000000.0, damping: 100000.0, bound: activation}
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0, settle_s: 0.0}
output: {plots: true, sto: true, csv: true}
validation:
  emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d
  emg_map: grand_challenge_ps_gc5_left
  emg_time_offset: 5.141666666666667
  knee_forces: ../../shared/data/grand_challenge_PS_fifth_modenese/eTibia_GC5_ngait_og_ss1_101pts.csv
  knee_forces_trial: PS_ngait_og_ss1
