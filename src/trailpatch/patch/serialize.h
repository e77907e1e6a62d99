// The fit options as a pipeline config's "fit" object holds them (the patch's own JSON and its
// compact 32-byte form are io/patch_json.h's).
#pragma once

#include "trailpatch/patch/fit.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

// The fit options a pipeline config's "fit" object holds (README "pipeline config"):
// curvature_tolerance_per_m, boundary_probability, center (CenterModeName),
// max_center_offset_ratio, ray_kernel_m, surface_order, max_iterations, step_tolerance,
// cost_tolerance, gradient_tolerance, weighted, compute_covariance, depth_jump_min_gap_m,
// depth_jump_gap_fraction, coverage_cells_per_axis, coverage_min_points_per_cell.
Json FitOptionsToJson(const FitOptions& options);
// Overrides the fields present in `j`; unknown keys are errors naming the key. Does not Check.
void UpdateFitOptionsFromJson(const JsonReader& j, FitOptions* options);

}  // namespace trailpatch
