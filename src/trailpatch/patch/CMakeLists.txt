# Patch model, fit and validation (issue 3). Eigen (+ geometry, util) only: no PCL, no OpenCV,
# so the math core builds and tests on its own (STYLE.md, grid_map_core).
trailpatch_add_library(trailpatch_patch
  SRCS patch.cc fit.cc fit_option_tables.cc serialize.cc
  PUBLIC_DEPS trailpatch_geometry trailpatch_util Eigen3::Eigen)
