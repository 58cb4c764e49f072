# Predictive sit-to-stand (chair rise) by trapezoidal direct collocation (drake_limb.optimization.predictive) on
# OpenSim Moco's squat-to-stand model as ONE SIDE OF A BILATERAL RISE (models/moco_squat_to_stand/limb_bilateral.yaml:
# half the pelvis and trunk on this leg; soleus passive force off as in Moco's example). No seat is modelled: the
# motion starts from a static hold at a seat-off pose with the centre of mass over the foot (hip 115 deg, knee 92 deg
# flexion, ankle 25 deg dorsiflexion; the ankle's gravity moment there is -1.4 N m) and ends standing at rest,
# zero speed AND acceleration at both ends (static_ends), fixed T = 1 s. Moco's exampleSquatToStand starts from a
# deeper squat (hip and knee 2 rad, ankle 0.5 rad), whose centre of mass is 14 cm behind the foot's origin.
# This model's signs: hip_flexion_r + = hip extension, knee_angle_r + = extension, ankle_angle_r + = plantarflexion
# (reversed joints: the foot is the root).
name: chair_rise_predict
model: ../models/moco_squat_to_stand/limb_bilateral.yaml
duration: 1.0                # s, fixed (Moco: setTimeBounds(0, 1))
knots: 51                    # h = 20 ms
initial_deg: {hip_flexion_r: -115.0, knee_angle_r: -92.0, ankle_angle_r: -25.0}
static_ends: true           # v = 0 and vdot = 0 at both ends
final_deg: {hip_flexion_r: 0.0, knee_angle_r: 0.0, ankle_angle_r: 0.0}
weights: {activation: 1.0, tracking: 0.0, reserve: 1.0, excitation: 0.001}   # no tracking term
reserve_limit: 100.0         # N m per coordinate, cost 1/(N m)^2
activation_bounds: [0.02, 1.0]
activation_time_constant: 0.010
deactivation_time_constant: 0.040
solver: snopt
tolerance: 1.0e-4
max_iterations: 3000
torque_scale: 10.0
quadriceps: [rect_fem_r, vas_int_r]      # this model's quadriceps
knee_joint: knee_r
output:
  coordinates: ../results/chair_rise/chair_rise_predicted.mot
  grf: ../results/chair_rise/chair_rise_zero_grf.mot
  rate_hz: 200.0
  grf_body: calcn_r
