# Left shoe for Grand Challenge patient PS's GC5 model (METHODS §3: three rigid bodies — heel + midfoot,
# metatarsals, toes — joined by six-axis springs and sprung to the foot; the toe segment goes with the toes body).
# Read by drake_limb/contact/shoe.py. Units: m, kg, N/m, N s/m, N m/rad, N m s/rad, Pa, s/m.
# Frames: calcn_l / toes_l body frames of GC5 (x forward, y up, z to the right = MEDIAL for this left foot).
#
# Provenance of the numbers (none is fitted to the measured ground reaction force):
# - Outline, from PS's own foot markers (trc/PS_ngait_og_ss1.trc) expressed in calcn_l through the IK kinematics,
#   mean over stance (vertical GRF > 20 N; per-marker std 2-7 mm): LHeel (-0.032, 0.004, -0.006), LToe
#   (0.283, 0.013, 0.015), LMidfootMedial / LMidfootLateral (0.180, -0.016, 0.059) / (0.191, -0.019, -0.058),
#   LToeMedial / LToeLateral (0.222, -0.013, 0.059) / (0.233, -0.007, -0.045). Length: back at LHeel (x = -0.021
#   with the marker's 10 mm offset), tip at LToe (x = 0.276). Lateral position: each segment centred on the
#   foot's midline, the line through LHeel (x = -0.032, z = -0.006), the midfoot markers' midpoint (x = 0.185,
#   z = 0.001) and the toe markers' midpoint (x = 0.228, z = 0.007) / LToe (z = 0.015): heel segment z = -0.003,
#   metatarsals z = 0.001, toe z = 0.009 (calcn; toes frame +0.0012). Widths: metatarsals 0.108 (the midfoot
#   markers' span 0.117 less 2 x 4 mm of marker offset, as for subject01), toe 0.095 (the toe markers' span 0.103
#   less 8 mm), heel 0.094 (no medial heel marker: the subject01 heel width x 1.043, the ratio of the calcn-MTP
#   distances GC5 0.1915 m / gait2392 0.1836 m). Segments split at calcn x = 0.125 and the MTP + 17 mm (0.209).
#   (Before: the subject01 outline scaled and mirrored, centred 16 mm lateral of this midline; the predicted CoP
#   ran 32 mm lateral of the measured one.)
# - Sole bottom: 0.0568 m below the calcn origin = the calcn origin's mean height above plate 1's surface
#   (y = -0.006, the plate corners of the trial's c3d and the GRF file's CoP y) over foot-flat (foot pitch within
#   ±1°, 0.205-0.300 s) in the IK kinematics of PS ss1, plus the sole's compression under one body weight,
#   735.5 N x (h/2) / (E A) = 2.4 mm (A = 0.0228 m^2 of heel + metatarsal sole, h = 0.03 m), so the sole bottom is
#   at y = -0.0592 (toes frame: -0.0571, its origin being 2.1 mm lower at the MTP).
# - Sole modulus, masses, springs, friction, dissipation: as the subject01 shoe (see that file).
name: gc5_ps_left
segments:
  - name: heel              # heel + midfoot: calcn x -0.021..0.125
    attach: calcn
    center: [0.052, -0.0442, -0.003]
    size: [0.146, 0.030, 0.094]
    mass: 0.15
    spring:
      to: calcn
      point_in: calcn
      point: [0.052, -0.0592, -0.003]   # centre of the sole's bottom face
      force_stiffness: [5.0e+5, 1.0e+6, 5.0e+5]
      force_damping: [5.0e+2, 8.0e+2, 5.0e+2]
      torque_stiffness: [2.0e+3, 2.0e+3, 2.0e+3]
      torque_damping: [2.0, 2.0, 2.0]
  - name: metatarsals       # calcn x 0.125..0.209
    attach: calcn
    center: [0.167, -0.0442, 0.001]
    size: [0.084, 0.030, 0.108]
    mass: 0.10
    spring:
      to: heel
      point_in: calcn
      point: [0.167, -0.0592, 0.001]
      force_stiffness: [5.0e+5, 1.0e+6, 5.0e+5]
      force_damping: [4.0e+2, 6.0e+2, 4.0e+2]
      torque_stiffness: [1.0e+3, 1.0e+3, 1.0e+3]
      torque_damping: [1.0, 1.0, 1.0]
  - name: toe               # calcn x 0.209..0.276 = toes x 0.0175..0.0845
    attach: toes
    center: [0.051, -0.0421, 0.010]
    size: [0.067, 0.030, 0.095]
    mass: 0.05
    spring:
      to: toes
      point_in: toes
      point: [0.051, -0.0571, 0.010]
      force_stiffness: [3.0e+5, 5.0e+5, 3.0e+5]
      force_damping: [2.0e+2, 3.0e+2, 2.0e+2]
      torque_stiffness: [3.0e+2, 3.0e+2, 3.0e+2]
      torque_damping: [0.3, 0.3, 0.3]
bushings:
  - frames: [metatarsals, toe]
    point_in: calcn
    point: [0.209, -0.0592, 0.005]   # the MTP crease, bottom of the sole
    force_stiffness: [2.0e+3, 2.0e+3, 2.0e+3]
    force_damping: [1.0, 1.0, 1.0]
    torque_stiffness: [2.0, 2.0, 2.0]
    torque_damping: [0.01, 0.01, 0.01]
sole:
  hydroelastic_modulus: 2.0e+5
  hunt_crossley_dissipation: 5.0
  static_friction: 0.8
  dynamic_friction: 0.8
  resolution_hint: 0.01
  relaxation_time: 0.0
