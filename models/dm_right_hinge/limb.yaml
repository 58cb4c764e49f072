# Right lower limb of Grand Challenge patient DM (TKA, instrumented RIGHT knee), OpenSim-JAM DM.osim with the knee
# made a hinge for strategy A: DM_right_hinge.osim, written by tools/prepare_dm_hinge.py (see PROVENANCE.md there:
# knee secondary DOFs constant at the model's defaults, patella welded to the tibia, ligaments/contact removed).
# DM.osim is already subject-specific (70.0 kg, implant-registered bones); there is no DM static trial, so the
# model is used unscaled with its own marker set (models/markers/dm_right.yaml).
name: dm_right_hinge
osim: DM_right_hinge.osim
mass: 70.0                      # kg (DM.osim total)
height: 1.70                    # m, nominal (only for scaling to another subject)
specific_tension: 0.6e6         # Pa (60 N/cm^2, as the other limbs)

bodies: {pelvis: pelvis, femur_r: femur, tibia_r: tibia, patella_r: patella, talus_r: talus, calcn_r: calcn,
         toes_r: toes}

# The same 19 units as the PS and subject01 limbs (Navacchia et al. 2019's set in Rajagopal/DM names).
muscles: [glmax1_r, glmax2_r, glmax3_r, iliacus_r, psoas_r, recfem_r, semimem_r, semiten_r, bflh_r, bfsh_r,
          vasmed_r, vasint_r, vaslat_r, gasmed_r, gaslat_r, soleus_r, tibant_r, edl_r, ehl_r]

# DM signs (as Rajagopal): hip_flex + = flexion; knee_flex + = FLEXION; ankle_flex + = dorsiflexion.
tracked:
  hip_flex_r:
    positive: [iliacus_r, psoas_r, recfem_r]
    negative: [glmax1_r, glmax2_r, glmax3_r, semimem_r, semiten_r, bflh_r]
  knee_flex_r:
    positive: [semimem_r, semiten_r, bflh_r, bfsh_r, gasmed_r, gaslat_r]      # knee flexors
    negative: [recfem_r, vasmed_r, vasint_r, vaslat_r]                       # knee extensors
  ankle_flex_r:
    positive: [tibant_r, edl_r, ehl_r]
    negative: [soleus_r, gasmed_r, gaslat_r]

prescribed:
  pelvis_tx: [2.0e6, 2.0e4]
  pelvis_ty: [2.0e6, 2.0e4]
  pelvis_tz: [2.0e6, 2.0e4]
  pelvis_tilt: [2.0e5, 2.0e3]
  pelvis_list: [2.0e5, 2.0e3]
  pelvis_rot: [2.0e5, 2.0e3]
  hip_add_r: [2.0e4, 2.0e2]
  hip_rot_r: [2.0e4, 2.0e2]
  subt_angle_r: [2.0e3, 2.0e1]
  mtp_angle_r: [2.0e3, 2.0e1]

knee:
  kind: hinge
  coupled_reference_deg: 20.0   # the hinge's constant secondary axes do not depend on it (exact at any angle)
