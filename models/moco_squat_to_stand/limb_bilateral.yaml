# ONE SIDE OF A SYMMETRIC, TWO-LEGGED sit-to-stand on OpenSim Moco's squat-to-stand model (see limb.yaml for the
# model itself). Moco's model puts the whole pelvis and trunk on its one leg (a single-leg squat: the knee needs
# ~130 N m at the deepest pose against ~140 N m of quadriceps capacity, so every muscle saturates). Two stated
# departures make it one side of a bilateral rise, the task Navacchia et al. report:
# - body_mass_scale: pelvis and torso carry half their mass and inertia (the other leg carries the other half);
#   the whole-body mass for %BW is then both legs + pelvis + torso = 2 x 14.66 + 38.60 = 67.93 kg.
# - muscle_overrides: soleus passive fiber strain at one normalized force 0.6 -> 10 (f_PE < 0.5 % of F_max below
#   1.6 l_opt). Moco's exampleSquatToStand ignores the soleus passive fiber force for the same reason: with a rigid
#   tendon its very long tendon leaves the fiber unrealistically long (here 75 N m of passive plantarflexion at
#   the squat, more than the dorsiflexors can hold).
# OpenSim Moco's squat-to-stand model (squatToStand_3dof9musc.osim, Apache-2.0, see PROVENANCE.md): Rajagopal 2016
# reduced to 3 DOF and 9 Millard muscles. The whole model is the "limb": the right foot (calcn_r) is the ROOT,
# welded to ground (foot_ground_r), and the chain runs UP: calcn_r -> talus_r (weld) -> tibia_r (ankle_r pin)
# -> femur_r (knee_r CustomJoint, tibia parent) -> pelvis (hip_r pin, femur parent) -> torso (weld); toes_r and
# patella_r (coupler-driven patellofemoral joint) hang off calcn_r and femur_r. AddLimbPlant builds this tree as
# is (no assumption of a pelvis root); there is no ground force (the weld carries the floor reaction).
name: moco_squat_to_stand_bilateral
osim: squatToStand_3dof9musc.osim
mass: 67.927                   # kg: both legs + pelvis + torso (for %BW)
height: 1.70                   # m, nominal (Rajagopal's generic model; only for scaling to another subject)
specific_tension: 0.6e6        # Pa (PCSA = F_max / specific tension; strategy A's recruitment)

bodies: {calcn_r: calcn_r, toes_r: toes_r, talus_r: talus_r, tibia_r: tibia_r, patella_r: patella_r,
         femur_r: femur_r, pelvis: pelvis, torso: torso}

muscles: [bifemsh_r, med_gas_r, glut_max2_r, psoas_r, rect_fem_r, semimem_r, soleus_r, tib_ant_r, vas_int_r]

# Signs (reversed joints; from the moment arms, OpenSim-checked in tests/optimization/test_chair_rise.py):
# hip_flexion_r + = hip EXTENSION (glut_max2/semimem r > 0; squat = -2 rad), knee_angle_r + = extension
# (vas_int/rect_fem r > 0), ankle_angle_r + = PLANTARflexion (soleus r > 0; squat = -0.5 rad = dorsiflexed).
# med_gas_r becomes a knee extensor (r > 0) beyond about -1.4 rad of knee flexion (this model's path); grouped
# as a flexor.
tracked:
  hip_flexion_r:
    positive: [psoas_r, rect_fem_r]
    negative: [glut_max2_r, semimem_r]
  knee_angle_r:
    positive: [rect_fem_r, vas_int_r]
    negative: [semimem_r, bifemsh_r, med_gas_r]
  ankle_angle_r:
    positive: [tib_ant_r]
    negative: [soleus_r, med_gas_r]

prescribed: {}

knee:
  kind: hinge
  coupled_reference_deg: -60.0

body_mass_scale: {pelvis: 0.5, torso: 0.5}
muscle_overrides:
  soleus_r: {passive_fiber_strain_at_one_norm_force: 10.0}
