# Tests of the geometry and patch modules (issue 3).
trailpatch_add_test(patch_test
  SRCS so3_test.cc patch_model_test.cc fit_test.cc covariance_test.cc
       fit_bounds_test.cc fit_api_test.cc ray_fit_test.cc solver_exit_test.cc
  DEPS trailpatch_patch)

# FitPatch on the real PCL floor frames (organized PCD through trailpatch_sensor; Stage I and
# Step 11 of trailpatch_saliency build the neighbourhoods the pipeline fits).
trailpatch_add_test(patch_real_data_test
  SRCS real_floor_test.cc
  DEPS trailpatch_patch trailpatch_sensor trailpatch_saliency)

# The ceres::Problem reference fit (Ceres only here and in bench/patch, never in the library).
find_package(Ceres REQUIRED)
trailpatch_add_test(patch_ceres_test
  SRCS ceres_reference_test.cc
  DEPS trailpatch_patch Ceres::ceres)

# `trailpatch fit` end to end, and the point-file reader it uses (codec/point_file.h).
trailpatch_add_test(cli_fit_test
  SRCS cli_fit_test.cc
  DEPS trailpatch_patch trailpatch_sensor)
add_dependencies(cli_fit_test trailpatch)
