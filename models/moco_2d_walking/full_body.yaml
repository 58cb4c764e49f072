# The whole 2-D model of OpenSim Moco's example2DWalking (gait10dof18musc with fixed knee axes, 62 kg; Apache-2.0,
# see PROVENANCE.md) for the tracking benchmark (benchmarks/bench_moco_tracking.py): every body, every coordinate
# free (PlanarJoint pelvis_tilt/tx/ty; hip, knee, ankle PinJoints of both legs; lumbar PinJoint), all 18
# DeGrooteFregly2016 muscles. The model's four SmoothSphereHalfSpaceForce contacts and the lumbar
# CoordinateActuator are read from the same .osim by drake_limb.optimization.moco_tracking.
name: moco_2d_walking_full
osim: 2D_gait.osim
mass: 62.0
height: 1.80
specific_tension: 0.6e6

bodies: {pelvis: pelvis, femur_r: femur_r, tibia_r: tibia_r, talus_r: talus_r, calcn_r: calcn_r, toes_r: toes_r,
         femur_l: femur_l, tibia_l: tibia_l, talus_l: talus_l, calcn_l: calcn_l, toes_l: toes_l, torso: torso}

muscles: [hamstrings_r, bifemsh_r, glut_max_r, iliopsoas_r, rect_fem_r, vasti_r, gastroc_r, soleus_r, tib_ant_r,
          hamstrings_l, bifemsh_l, glut_max_l, iliopsoas_l, rect_fem_l, vasti_l, gastroc_l, soleus_l, tib_ant_l]

# All coordinates are decision variables of the collocation (the groups are the strategy-A recruitment groups,
# unused by the tracking problem; signs as limb.yaml).
tracked:
  pelvis_tilt: {positive: [], negative: []}
  pelvis_tx: {positive: [], negative: []}
  pelvis_ty: {positive: [], negative: []}
  hip_flexion_r: {positive: [iliopsoas_r, rect_fem_r], negative: [glut_max_r, hamstrings_r]}
  knee_angle_r: {positive: [rect_fem_r, vasti_r], negative: [hamstrings_r, bifemsh_r]}
  ankle_angle_r: {positive: [tib_ant_r], negative: [soleus_r, gastroc_r]}
  hip_flexion_l: {positive: [iliopsoas_l, rect_fem_l], negative: [glut_max_l, hamstrings_l]}
  knee_angle_l: {positive: [rect_fem_l, vasti_l], negative: [hamstrings_l, bifemsh_l]}
  ankle_angle_l: {positive: [tib_ant_l], negative: [soleus_l, gastroc_l]}
  lumbar: {positive: [], negative: []}
prescribed: {}

knee:
  kind: hinge
