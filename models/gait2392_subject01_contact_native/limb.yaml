# Right lower limb of gait2392 scaled to subject01 (72.6 kg) with the CONTACT knee: the limb of
# ../gait2392_subject01/limb.yaml (same bodies, muscles, groups, tracked / prescribed coordinates) whose knee_r
# (hinge + translation splines of knee_angle_r) is replaced by
# the Lenhart 2015 native knee (75 Blankevoort bundles, primitive cartilage): 12 DOF knee_r + pf_r,
# registered to gait2392 by drake_limb.knee.limb_knee (choices and measured errors: README.md here). gait2392 has no
# patella: the knee set's patella is added (mass-scaled) and the four quadriceps insert on it; the knee set's
# patellar-tendon bundles carry their force to the tibia. Right knee: no mirror.
# Load with drake_limb.knee.limb_knee.load_contact_knee_limb (load_limb_model reads the limb part unchanged).
name: gait2392_subject01_contact_native
osim: ../gait2392_subject01/subject01_simbody.osim
mass: 72.6                      # kg, whole-body mass of the scaled model (for %BW); the plant holds one limb
height: 1.80                    # m, nominal stature of the scaled model (used only to scale to another subject)
specific_tension: 0.6e6         # Pa; PCSA = F_max / specific tension (60 N/cm^2, Rajagopal et al. 2016)

bodies:                         # OpenSim body -> ours
  pelvis: pelvis
  femur_r: femur
  tibia_r: tibia
  talus_r: talus
  calcn_r: calcn
  toes_r: toes

# The 17 units of gait2392 matching Navacchia et al. 2019's 20 (gait2392 has one vastus medialis and one vastus
# lateralis unit where Navacchia's model has 3 and 2; stated departure), plus the long toe extensors: with
# tibialis anterior alone (905 N) the dorsiflexors cannot hold the heel-strike plantarflexion moment of a whole
# gait cycle (Navacchia simulated 10-46 % of the cycle only).
muscles: [glut_max1_r, glut_max2_r, glut_max3_r, iliacus_r, psoas_r, rect_fem_r, semimem_r, semiten_r,
          bifemlh_r, bifemsh_r, vas_med_r, vas_int_r, vas_lat_r, med_gas_r, lat_gas_r, soleus_r, tib_ant_r,
          ext_dig_r, ext_hal_r]

# Muscle-driven, tracked coordinates and their groups. "positive": muscles whose moment raises the coordinate.
# gait2392 signs: hip_flexion + = flexion; knee_angle + = extension (negative = flexion); ankle_angle + = dorsiflexion.
tracked:
  hip_flexion_r:
    positive: [iliacus_r, psoas_r, rect_fem_r]                                       # hip flexors
    negative: [glut_max1_r, glut_max2_r, glut_max3_r, semimem_r, semiten_r, bifemlh_r]  # hip extensors
  knee_angle_r:
    positive: [rect_fem_r, vas_med_r, vas_int_r, vas_lat_r]                          # knee extensors
    negative: [semimem_r, semiten_r, bifemlh_r, bifemsh_r, med_gas_r, lat_gas_r]       # knee flexors
  ankle_angle_r:
    positive: [tib_ant_r, ext_dig_r, ext_hal_r]                                      # dorsiflexors
    negative: [soleus_r, med_gas_r, lat_gas_r]                                       # plantarflexors

# Coordinates that follow the trial through implicit PD actuators (kp, kd) [N/m, N s/m or N m/rad, N m s/rad].
prescribed:
  pelvis_tx: [2.0e6, 2.0e4]
  pelvis_ty: [2.0e6, 2.0e4]
  pelvis_tz: [2.0e6, 2.0e4]
  pelvis_tilt: [2.0e5, 2.0e3]
  pelvis_list: [2.0e5, 2.0e3]
  pelvis_rotation: [2.0e5, 2.0e3]
  hip_adduction_r: [2.0e4, 2.0e2]
  hip_rotation_r: [2.0e4, 2.0e2]
  subtalar_angle_r: [2.0e3, 2.0e1]
  mtp_angle_r: [2.0e3, 2.0e1]

knee:
  kind: contact
  implant: ../knee_native_lenhart/knee.yaml
  side: right                             # DM and Lenhart are right knees: no mirror
  flexion_sign: -1                        # gait2392: knee_angle_r + = extension (DM knee_flex_r + = flexion)
  coupled_reference_deg: 0.0              # unused (no coupled joint left)
  patella_inertia: {mass: 1.0, radius_of_gyration: 0.03}   # mass scaling of the added patella (README: stability)
  registration:
    sagittal: femur                       # DM femur sagittal axes = gait2392 femur's (knee_r flexion axis = femur z)
    knee_centre: child_frame              # K origin: gait2392 tibia origin at 0 deg (knee_r's parent frame is the hip)
    # the native knee seated at 0 deg (knee-only rig, 300 N tibial + 100 N quadriceps, 0.3 s, drake 1.51;
    # ../knee_native_lenhart/README.md; the same values as ../gc5_ps_left_contact_native/limb.yaml)
    dm_pose: {knee_flex_r: -0.002778, knee_add_r: -0.002477, knee_rot_r: 0.048659, knee_tx_r: 0.001565,
              knee_ty_r: 0.000579, knee_tz_r: -0.000674, pf_flex_r: 0.104991, pf_rot_r: 0.019236,
              pf_tilt_r: -0.021516, pf_tx_r: 0.051659, pf_ty_r: 0.009481, pf_tz_r: 0.005604}
    quadriceps: patella                   # the quadriceps end on the added patella, force to the tibia via the PT
    # each inserts at its own insertion on the knee set's patella (the last patella point of the knee set's .osim
    # muscle; one shared point let the patella tilt to its 50 deg limit and dislocate in swing: README)
    quadriceps_muscles: {rect_fem_r: recfem_r, vas_med_r: vasmed_r, vas_int_r: vasint_r, vas_lat_r: vaslat_r}
    patella_track: patella_track.csv      # controller's track: the knee set's quasi-static sweep (cached, by code)
