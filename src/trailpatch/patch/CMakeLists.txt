# Patch model, fit and validation (issue 3). Eigen (+ geometry, util) only: no PCL, no OpenCV,
# so the math core builds and tests on its own (STYLE.md, grid_map_core). The fit's files by
# concept: fit_internal.h.
trailpatch_add_library(trailpatch_patch
  SRCS patch.cc fit.cc fit_options.cc initial_guess.cc vertex_models.cc ray_jet.cc bounds.cc
       covariance.cc fit_option_tables.cc status.cc
  PUBLIC_DEPS trailpatch_geometry trailpatch_util Eigen3::Eigen)
