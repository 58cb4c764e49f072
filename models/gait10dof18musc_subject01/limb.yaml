# Right lower limb of OpenSim's gait10dof18musc model scaled to subject01 (72.6 kg; CC BY 3.0, see PROVENANCE.md):
# the model OpenSim CMC computed data/subject01_walk/walk_subject_CMC_controls.sto for (strategy C's predefined
# activations). Segment, joint and muscle parameters are read from subject01.osim; this file selects and groups them.
# Bodies kept: pelvis (CustomJoint to ground: pelvis_tilt, pelvis_tx, pelvis_ty) and the right leg (hip_r, ankle_r
# PinJoints; knee_r a CustomJoint whose tibia translations are splines of knee_angle_r, Yamaguchi & Zajac 1989;
# subtalar_r, mtp_r WeldJoints). The torso (back joint) and the left leg are not part of the plant.
name: gait10dof18musc_subject01_right
osim: subject01.osim
mass: 72.6                      # kg, whole-body mass of the scaled model (for %BW); the plant holds one limb
height: 1.80                    # m, nominal stature (used only to scale to another subject)
specific_tension: 0.6e6         # Pa; PCSA = F_max / specific tension (60 N/cm^2, Rajagopal et al. 2016)

bodies: {pelvis: pelvis, femur_r: femur, tibia_r: tibia, talus_r: talus, calcn_r: calcn, toes_r: toes}

# The model's 9 right-leg Millard2012EquilibriumMuscle units (the CMC control columns carry the same names).
muscles: [hamstrings_r, bifemsh_r, glut_max_r, iliopsoas_r, rect_fem_r, vasti_r, gastroc_r, soleus_r, tib_ant_r]

# gait10dof18musc signs: hip_flexion + = flexion; knee_angle + = EXTENSION (negative = flexion);
# ankle_angle + = dorsiflexion (checked on the moment arms, tests/model/test_gait10dof18musc.py). Unlike Moco's
# 2D_gait.osim, gastroc_r here crosses the knee (med_gas_r-P2 on the femur), so it is also a knee flexor.
tracked:
  hip_flexion_r:
    positive: [iliopsoas_r, rect_fem_r]                  # hip flexors
    negative: [glut_max_r, hamstrings_r]                 # hip extensors
  knee_angle_r:
    positive: [rect_fem_r, vasti_r]                      # knee extensors
    negative: [hamstrings_r, bifemsh_r, gastroc_r]       # knee flexors
  ankle_angle_r:
    positive: [tib_ant_r]                                # dorsiflexor
    negative: [soleus_r, gastroc_r]                      # plantarflexors

# Coordinates that follow the trial through implicit PD actuators (kp, kd) [N/m, N s/m or N m/rad, N m s/rad].
prescribed:
  pelvis_tx: [2.0e6, 2.0e4]
  pelvis_ty: [2.0e6, 2.0e4]
  pelvis_tilt: [2.0e5, 2.0e3]

# Millard2012EquilibriumMuscle, as far as our muscle layer follows it (drake_limb/muscles): the file leaves every
# curve at Millard's defaults and sets no fiber_damping, so OpenSim 4.6 uses fiber damping 0.1 and a passive
# fiber force-length curve that is 0 below l_opt (strain at zero force 0) and 1 at strain 0.7. Our defaults are
# De Groote's (no damping; passive curve 0 at 0.2 l_opt, 1 at strain 0.6), so the Millard values are set here:
# fiber_damping 0.1, passive_fiber_zero_length 1.0 (Thelen 2003's exponential, 0 below l_opt), strain 0.7.
# Stated departure: the curve shapes stay De Groote's / Thelen's exponentials, not Millard's quintic Beziers.
# Without the damping and the zero-force length, open-loop CMC (case B) missed OpenSim's own forward simulation by
# 7.6 deg RMSE; with them by 0.9 deg (tests/model/test_gait10dof18musc.py, benchmarks/strategy_c_cases.py).
muscle_overrides:
  hamstrings_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  bifemsh_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  glut_max_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  iliopsoas_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  rect_fem_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  vasti_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  gastroc_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  soleus_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}
  tib_ant_r: {passive_fiber_strain_at_one_norm_force: 0.7, passive_fiber_zero_length: 1.0, fiber_damping: 0.1}

knee:
  kind: hinge
  coupled_reference_deg: -20.0   # knee angle at which the hinge is placed; path points below it follow OpenSim's
                                 # coupled translations exactly (drake_limb/plant/limb_plant.py)
