# Strategy B (EMG-driven feedforward with feedback trim on musculotendon length, Razu & Guess 2018; METHODS §3) on
# Grand Challenge patient PS, trial ss1, left leg: EMG envelope -> activation dynamics -> Hill force (inextensible
# tendon), plus a PCSA-scaled trim force per muscle on the length error against the IK lengths. Muscles without EMG
# carry passive force only (plus trim). No reserves.
# Trim gains [N/m and N s/m per m^2 of PCSA]: 1e9 / 1e6 with a 1 ms step (stiffer or with 2 ms it diverges;
# softer tracks worse: 3e8 gave ~1 deg over 0-0.5 s).
# bound: activation (issue #5, 2026-12-13): the trim is an activation correction, a + da in [0, 1], so a muscle can
# neither push nor exceed F_max f_L f_V cos(alpha) (controllers/emg_trim.py). The unbounded trim (bound: none) is a
# soleus / tibialis-anterior bang-bang in stance (soleus 0 / ~10 kN / 0 on consecutive 1 ms steps, peak 11.9 kN);
# bounded: peak soleus 6.6 kN, tracking 0.38 / 0.28 / 0.43 deg (unbounded 0.35 / 0.26 / 0.59), still some chatter.
name: gait_ps_ss1_b
model: ../models/gc5_ps_left/limb.yaml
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
  trim: {stiffness: 1000000000.0, damping: 1000000.0, bound: activation}
muscles: {activation_time_constant: 0.01, deactivation_time_constant: 0.04, tendon: rigid}
simulation: {time_step: 0.001, log_period: 0.005, divergence_deg: 20.0}
output: {plots: true, sto: true, csv: true}
validation: {emg: ../../shared/data/grand_challenge_PS_fifth_modenese/c3d/PS_ngait_og_ss1.c3d,
  emg_map: grand_challenge_ps_gc5_left, emg_time_offset: 5.141666666666667}
