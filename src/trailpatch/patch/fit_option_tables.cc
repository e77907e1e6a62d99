#include "trailpatch/patch/fit_option_tables.h"

namespace trailpatch {

// Internal() rows are tuning constants the outputs' "options" have never carried.
const OptionTableOf<FitOptions>& FitOptionsTable() {
  using O = FitOptions;
  const Range unit_open{0, 1, true, true};  // (0, 1)
  static const auto t =
      OptionTableOf<O>("fit")
          .Real("curvature_tolerance_per_m", &O::curvature_tolerance_per_m, Range::AtLeast(0),
                "1/m")
          .Real("boundary_probability", &O::boundary_probability, unit_open)
          .Enum("center", &O::center, &CenterModeName, &ParseCenterMode,
                {"auto", "free", "centroid_line", "ray"})
          .Real("max_center_offset_ratio", &O::max_center_offset_ratio, Range::Above(0))
          .Real("free_center_min_f", &O::free_center_min_f, Range::AtLeast(0))
          .Internal()
          .Real("ray_kernel_m", &O::ray_kernel_m, Range::AtLeast(0), "m")
          .Int("surface_order", &O::surface_order, Range::Closed(2, 4))
          .Real("robust_c", &O::robust_c, Range::AtLeast(0), "(0: off)")
          .Int("max_iterations", &O::max_iterations, Range::AtLeast(1))
          .Int("max_free_iterations", &O::max_free_iterations, Range::AtLeast(1))
          .Internal()
          .Real("step_tolerance", &O::step_tolerance, Range::Above(0))
          .Real("cost_tolerance", &O::cost_tolerance, Range::AtLeast(0))
          .Real("gradient_tolerance", &O::gradient_tolerance, Range::AtLeast(0))
          .Bool("weighted", &O::weighted)
          .Bool("compute_covariance", &O::compute_covariance)
          .Real("min_extent_m", &O::min_extent_m, Range::AtLeast(0), "m")
          .Internal()
          .Real("min_aspect", &O::min_aspect, Range{0, 1, false, true})
          .Internal()
          .Real("depth_jump_min_gap_m", &O::depth_jump_min_gap_m, Range::AtLeast(0), "m")
          .Real("depth_jump_gap_fraction", &O::depth_jump_gap_fraction, Range::LeftOpen(0, 1))
          .Int("depth_jump_min_side_points", &O::depth_jump_min_side_points, Range::AtLeast(1))
          .Internal()
          .Int("coverage_cells_per_axis", &O::coverage_cells_per_axis,
               Range::Closed(1, kMaxCoverageCellsPerAxis))
          .Int("coverage_min_points_per_cell", &O::coverage_min_points_per_cell,
               Range::AtLeast(1));
  return t;
}

const OptionTableOf<ValidationOptions>& ValidationOptionsTable() {
  using O = ValidationOptions;
  static const auto t =
      OptionTableOf<O>("validation")
          .Real("min_curvature_per_m", &O::min_curvature_per_m, Range::Any(), "1/m")
          .Real("max_curvature_per_m", &O::max_curvature_per_m, Range::Any(), "1/m")
          .Real("max_residual_rms_m", &O::max_residual_rms_m, Range::AtLeast(0), "m")
          .Bool("check_coverage", &O::check_coverage)
          .Real("min_coverage", &O::min_coverage, Range::Closed(0, 1));
  return t;
}

}  // namespace trailpatch
