# Left shoe for Grand Challenge patient PS's GC5 model (METHODS §3: three rigid bodies — heel + midfoot,
# metatarsals, toes — joined by six-axis springs and sprung to the foot; the toe segment goes with the toes body).
# Read by drake_limb/contact/shoe.py. Units: m, kg, N/m, N s/m, N m/rad, N m s/rad, Pa, s/m.
# Frames: calcn_l / toes_l body frames of GC5 (x forward, y up, z to the right = MEDIAL for this left foot).
#
# Provenance of the numbers (none is fitted to the measured ground reaction force):
# - Outline: the subject01 shoe (gait2392_subject01_right.yaml, from that subject's foot markers) scaled by the
#   ratio of the calcn-MTP distances (GC5 0.1915 m / gait2392 0.1836 m = 1.043) and mirrored in z (left foot).
# - Sole bottom: 0.0568 m below the calcn origin = the calcn origin's mean height above plate 1's surface
#   (y = -0.006, the plate corners of the trial's c3d and the GRF file's CoP y) over foot-flat (foot pitch within
#   ±1°, 0.205-0.300 s) in the IK kinematics of PS ss1, plus the sole's compression under one body weight,
#   735.5 N x (h/2) / (E A) = 2.5 mm (A = 0.0224 m^2 of heel + metatarsal sole, h = 0.03 m), so the sole bottom is
#   at y = -0.0593 (toes frame: -0.0572, its origin being 2.1 mm lower at the MTP).
# - Sole modulus, masses, springs, friction, dissipation: as the subject01 shoe (see that file).
name: gc5_ps_left
segments:
  - name: heel              # heel + midfoot: calcn x -0.021..0.125
    attach: calcn
    center: [0.052, -0.0443, -0.0156]
    size: [0.146, 0.030, 0.094]
    mass: 0.15
    spring:
      to: calcn
      point_in: calcn
      point: [0.052, -0.0593, -0.0156]   # centre of the sole's bottom face
      force_stiffness: [5.0e+5, 1.0e+6, 5.0e+5]
      force_damping: [5.0e+2, 8.0e+2, 5.0e+2]
      torque_stiffness: [2.0e+3, 2.0e+3, 2.0e+3]
      torque_damping: [2.0, 2.0, 2.0]
  - name: metatarsals       # calcn x 0.125..0.209
    attach: calcn
    center: [0.167, -0.0443, -0.0156]
    size: [0.084, 0.030, 0.104]
    mass: 0.10
    spring:
      to: heel
      point_in: calcn
      point: [0.167, -0.0593, -0.0156]
      force_stiffness: [5.0e+5, 1.0e+6, 5.0e+5]
      force_damping: [4.0e+2, 6.0e+2, 4.0e+2]
      torque_stiffness: [1.0e+3, 1.0e+3, 1.0e+3]
      torque_damping: [1.0, 1.0, 1.0]
  - name: toe               # calcn x 0.209..0.276 = toes x 0.0175..0.0845
    attach: toes
    center: [0.051, -0.0422, -0.0156]
    size: [0.067, 0.030, 0.104]
    mass: 0.05
    spring:
      to: toes
      point_in: toes
      point: [0.051, -0.0572, -0.0156]
      force_stiffness: [3.0e+5, 5.0e+5, 3.0e+5]
      force_damping: [2.0e+2, 3.0e+2, 2.0e+2]
      torque_stiffness: [3.0e+2, 3.0e+2, 3.0e+2]
      torque_damping: [0.3, 0.3, 0.3]
bushings:
  - frames: [metatarsals, toe]
    point_in: calcn
    point: [0.209, -0.0593, -0.0156]   # the MTP crease, bottom of the sole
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
