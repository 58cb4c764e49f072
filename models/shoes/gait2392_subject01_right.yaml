# Right shoe for gait2392 scaled to subject01 (METHODS §3: three rigid bodies — heel + midfoot, metatarsals,
# toes — joined by six-axis springs and sprung to the foot; the toe segment goes with the model's toes body).
# Read by drake_limb/contact/shoe.py. Units: m, kg, N/m, N s/m, N m/rad, N m s/rad, Pa, s/m.
# Frames: calcn / toes body frames of gait2392 (x forward, y up, z to the right = lateral for this foot).
#
# Provenance of the numbers (none is fitted to the measured ground reaction force):
# - Outline: shoe back at the R.Heel marker (calcn x = -0.020), tip at R.Toe.Tip (x = 0.271 -> 0.265 for the
#   marker radius), width between R.Toe.Med (z = -0.035) and R.Toe.Lat (z = 0.073) less the markers' offset
#   (models/markers/subject01_gait2392.yaml); segments split at x = 0.12 (midfoot / metatarsal bases) and at the
#   MTP joint + 16 mm (x = 0.20; the MTP is at calcn x = 0.1836).
# - Sole bottom: 0.0569 m below the calcn origin = the calcn origin's mean height above the belt surface
#   (y = -0.0075, the GRF file's CoP y) over foot-flat (foot pitch within ±1°, 0.773-0.948 s) in the IK kinematics,
#   plus the sole's own compression under one body weight, 712 N x (h/2) / (E A) = 2.6 mm (A = 0.0206 m^2 of heel +
#   metatarsal sole, h = 0.03 m, E below), so the sole bottom is at y = -0.0595 (toes frame: -0.0575, its origin
#   being 2 mm lower).
# - Sole modulus E = 2e+5 Pa: an effective hydroelastic modulus giving a heel + metatarsal sole stiffness
#   E A / (h/2) = 2.7e+5 N/m (270 N/mm), the order of a running shoe's midsole under a flat load; chosen, not measured.
# - Masses: 0.30 kg in all (a light trainer), split 0.15 / 0.10 / 0.05 kg.
# - Springs: stiff enough that the shoe's give is the sole's (1e+6 N/m vertical: 0.7 mm at 1 BW), damped near
#   critically for the segment masses (d ~ 2 sqrt(k m)); held by implicit PD actuators (see shoe.py's docstring).
#   The metatarsal-toe bushing is a soft explicit LinearBushingRollPitchYaw (the shoe's bending stiffness at the
#   MTP crease, 2 N m/rad; stable at a 2 ms step, measured in tests/contact/test_shoe.py).
# - Friction 0.8 (rubber outsole on a force plate / belt); Hunt-Crossley dissipation 5 s/m (DESIGN.md: 1-5 s/m damps
#   rebound).
name: gait2392_subject01_right
segments:
  - name: heel              # heel + midfoot
    attach: calcn
    center: [0.050, -0.0445, 0.015]
    size: [0.140, 0.030, 0.090]
    mass: 0.15
    spring:
      to: calcn
      point_in: calcn
      point: [0.050, -0.0595, 0.015]     # centre of the sole's bottom face
      force_stiffness: [5.0e+5, 1.0e+6, 5.0e+5]
      force_damping: [5.0e+2, 8.0e+2, 5.0e+2]
      torque_stiffness: [2.0e+3, 2.0e+3, 2.0e+3]
      torque_damping: [2.0, 2.0, 2.0]
  - name: metatarsals
    attach: calcn
    center: [0.160, -0.0445, 0.015]
    size: [0.080, 0.030, 0.100]
    mass: 0.10
    spring:
      to: heel
      point_in: calcn
      point: [0.160, -0.0595, 0.015]     # centre of the sole's bottom face
      force_stiffness: [5.0e+5, 1.0e+6, 5.0e+5]
      force_damping: [4.0e+2, 6.0e+2, 4.0e+2]
      torque_stiffness: [1.0e+3, 1.0e+3, 1.0e+3]
      torque_damping: [1.0, 1.0, 1.0]
  - name: toe               # the toe segment (the limb body is "toes")
    attach: toes
    center: [0.0489, -0.0425, 0.015]     # calcn x 0.20-0.265 in the toes frame (origin at the MTP, 2 mm lower)
    size: [0.065, 0.030, 0.100]
    mass: 0.05
    spring:
      to: toes
      point_in: toes
      point: [0.0489, -0.0575, 0.015]   # centre of the sole's bottom face
      force_stiffness: [3.0e+5, 5.0e+5, 3.0e+5]
      force_damping: [2.0e+2, 3.0e+2, 2.0e+2]
      torque_stiffness: [3.0e+2, 3.0e+2, 3.0e+2]
      torque_damping: [0.3, 0.3, 0.3]
bushings:                   # further six-axis springs (explicit LinearBushingRollPitchYaw)
  - frames: [metatarsals, toe]
    point_in: calcn
    point: [0.200, -0.0595, 0.015]     # the MTP crease, bottom of the sole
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
