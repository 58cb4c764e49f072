# OpenSim CMC controls (data/subject01_walk/walk_subject_CMC_controls.sto) -> this model's muscles: identity, the
# CMC solution was computed for this very model (gait10dof18musc scaled to subject01). The controller needs a map
# file (drake_limb/controllers/predefined.py), hence this one.
muscles:
  hamstrings_r: [hamstrings_r]
  bifemsh_r: [bifemsh_r]
  glut_max_r: [glut_max_r]
  iliopsoas_r: [iliopsoas_r]
  rect_fem_r: [rect_fem_r]
  vasti_r: [vasti_r]
  gastroc_r: [gastroc_r]
  soleus_r: [soleus_r]
  tib_ant_r: [tib_ant_r]
