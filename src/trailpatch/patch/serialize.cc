#include "trailpatch/patch/serialize.h"

namespace trailpatch {

Json FitOptionsToJson(const FitOptions& f) {
  return Json{{"curvature_tolerance_per_m", f.curvature_tolerance_per_m},
              {"boundary_probability", f.boundary_probability},
              {"center", CenterModeName(f.center)},
              {"max_center_offset_ratio", f.max_center_offset_ratio},
              {"ray_kernel_m", f.ray_kernel_m},
              {"surface_order", f.surface_order},
              {"robust_c", f.robust_c},
              {"max_iterations", f.max_iterations},
              {"step_tolerance", f.step_tolerance},
              {"cost_tolerance", f.cost_tolerance},
              {"gradient_tolerance", f.gradient_tolerance},
              {"weighted", f.weighted},
              {"compute_covariance", f.compute_covariance},
              {"depth_jump_min_gap_m", f.depth_jump_min_gap_m},
              {"depth_jump_gap_fraction", f.depth_jump_gap_fraction},
              {"coverage_cells_per_axis", f.coverage_cells_per_axis},
              {"coverage_min_points_per_cell", f.coverage_min_points_per_cell}};
}

void UpdateFitOptionsFromJson(const JsonReader& f, FitOptions* o) {
  f.RejectUnknownKeys({"curvature_tolerance_per_m", "boundary_probability", "center",
                       "max_center_offset_ratio", "ray_kernel_m", "surface_order", "robust_c",
                       "max_iterations", "step_tolerance", "cost_tolerance", "gradient_tolerance",
                       "weighted", "compute_covariance", "depth_jump_min_gap_m",
                       "depth_jump_gap_fraction", "coverage_cells_per_axis",
                       "coverage_min_points_per_cell"});
  GetIfPresent(f, "curvature_tolerance_per_m", &o->curvature_tolerance_per_m);
  GetIfPresent(f, "boundary_probability", &o->boundary_probability);
  if (f.Has("center") && !ParseCenterMode(f["center"].String(), &o->center))
    f["center"].Fail("expected auto, free, centroid_line or ray");
  GetIfPresent(f, "max_center_offset_ratio", &o->max_center_offset_ratio);
  GetIfPresent(f, "ray_kernel_m", &o->ray_kernel_m);
  GetIfPresent(f, "surface_order", &o->surface_order);
  GetIfPresent(f, "robust_c", &o->robust_c);
  GetIfPresent(f, "max_iterations", &o->max_iterations);
  GetIfPresent(f, "step_tolerance", &o->step_tolerance);
  GetIfPresent(f, "cost_tolerance", &o->cost_tolerance);
  GetIfPresent(f, "gradient_tolerance", &o->gradient_tolerance);
  GetIfPresent(f, "weighted", &o->weighted);
  GetIfPresent(f, "compute_covariance", &o->compute_covariance);
  GetIfPresent(f, "depth_jump_min_gap_m", &o->depth_jump_min_gap_m);
  GetIfPresent(f, "depth_jump_gap_fraction", &o->depth_jump_gap_fraction);
  GetIfPresent(f, "coverage_cells_per_axis", &o->coverage_cells_per_axis);
  GetIfPresent(f, "coverage_min_points_per_cell", &o->coverage_min_points_per_cell);
}

}  // namespace trailpatch
