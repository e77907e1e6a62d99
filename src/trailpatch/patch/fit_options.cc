// The fit's options and enums: Check bodies, names and parsers, the accurate profile's options.
#include <cmath>
#include <string>

#include "trailpatch/patch/fit.h"
#include "trailpatch/patch/fit_internal.h"

namespace trailpatch {

using fit_internal::Fail;
using fit_internal::kMaxCoverageCells;

bool KinectNoiseModel::Check(std::string* why) const {
  if (!(axial_base_m >= 0.0) || !std::isfinite(axial_base_m))
    return Fail(why, "noise.axial_base_m: expected a finite value >= 0");
  if (!(axial_quadratic_per_m >= 0.0) || !std::isfinite(axial_quadratic_per_m))
    return Fail(why, "noise.axial_quadratic_per_m: expected a finite value >= 0");
  if (!std::isfinite(axial_offset_m)) return Fail(why, "noise.axial_offset_m: expected a finite value");
  if (!(lateral_px >= 0.0) || !std::isfinite(lateral_px))
    return Fail(why, "noise.lateral_px: expected a finite value >= 0");
  if (!(focal_px > 0.0) || !std::isfinite(focal_px))
    return Fail(why, "noise.focal_px: expected a finite value > 0");
  return true;
}

Eigen::Matrix3d KinectNoiseModel::Covariance(const Eigen::Vector3d& p,
                                             const Eigen::Vector3d& viewpoint) const {
  const Eigen::Vector3d ray = p - viewpoint;
  const double z = ray.norm();
  const double dz = z - axial_offset_m;
  const double axial = axial_base_m + axial_quadratic_per_m * dz * dz;
  const double lateral = lateral_px * z / focal_px;
  if (!(z > 0.0)) return Eigen::Matrix3d::Identity() * (axial * axial);
  const Eigen::Vector3d v = ray / z;
  const Eigen::Matrix3d vv = v * v.transpose();
  return axial * axial * vv + lateral * lateral * (Eigen::Matrix3d::Identity() - vv);
}

const char* CenterModeName(CenterMode mode) {
  switch (mode) {
    case CenterMode::kAuto: return "auto";
    case CenterMode::kFree: return "free";
    case CenterMode::kCentroidLine: return "centroid_line";
    case CenterMode::kRay: return "ray";
  }
  return "auto";
}

bool ParseCenterMode(const std::string& name, CenterMode* mode) {
  for (CenterMode m :
       {CenterMode::kAuto, CenterMode::kFree, CenterMode::kCentroidLine, CenterMode::kRay}) {
    if (name == CenterModeName(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

bool FitOptions::Check(std::string* why) const {
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!(std::isfinite(curvature_tolerance_per_m) && curvature_tolerance_per_m >= 0.0))
    return Fail(why, "curvature_tolerance_per_m: expected a finite value >= 0");
  if (!(boundary_probability > 0.0 && boundary_probability < 1.0))
    return Fail(why, "boundary_probability: expected a value in (0, 1)");
  if (!viewpoint.allFinite()) return Fail(why, "viewpoint: expected finite coordinates");
  if (!finite_pos(max_center_offset_ratio))
    return Fail(why, "max_center_offset_ratio: expected a finite value > 0");
  if (!(free_center_min_f >= 0.0)) return Fail(why, "free_center_min_f: expected a value >= 0");
  if (max_iterations < 1) return Fail(why, "max_iterations: expected >= 1");
  if (max_free_iterations < 1) return Fail(why, "max_free_iterations: expected >= 1");
  if (!finite_pos(step_tolerance)) return Fail(why, "step_tolerance: expected a finite value > 0");
  if (!(std::isfinite(cost_tolerance) && cost_tolerance >= 0.0))
    return Fail(why, "cost_tolerance: expected a finite value >= 0");
  if (!(std::isfinite(gradient_tolerance) && gradient_tolerance >= 0.0))
    return Fail(why, "gradient_tolerance: expected a finite value >= 0");
  if (!(std::isfinite(ray_kernel_m) && ray_kernel_m >= 0.0))
    return Fail(why, "ray_kernel_m: expected a finite value >= 0");
  if (surface_order < 2 || surface_order > 4)
    return Fail(why, "surface_order: expected 2, 3 or 4");
  if (!(std::isfinite(robust_c) && robust_c >= 0.0))
    return Fail(why, "robust_c: expected a finite value >= 0 (0: off)");
  if (surface_order > 2 && center != CenterMode::kRay)
    return Fail(why, "surface_order: " + std::to_string(surface_order) +
                         " needs center ray (the other centres fit the paraboloid alone: "
                         "surface_order 2)");
  if (!noise.Check(why)) return false;
  if (!(std::isfinite(min_extent_m) && min_extent_m >= 0.0))
    return Fail(why, "min_extent_m: expected a finite value >= 0");
  if (!(std::isfinite(min_aspect) && min_aspect >= 0.0 && min_aspect < 1.0))
    return Fail(why, "min_aspect: expected a value in [0, 1)");
  if (!(std::isfinite(depth_jump_min_gap_m) && depth_jump_min_gap_m >= 0.0))
    return Fail(why, "depth_jump_min_gap_m: expected a finite value >= 0");
  if (!(depth_jump_gap_fraction > 0.0 && depth_jump_gap_fraction <= 1.0))
    return Fail(why, "depth_jump_gap_fraction: expected a value in (0, 1]");
  if (depth_jump_min_side_points < 1) return Fail(why, "depth_jump_min_side_points: expected >= 1");
  if (coverage_cells_per_axis < 1 || coverage_cells_per_axis > kMaxCoverageCells)
    return Fail(why, "coverage_cells_per_axis: expected 1.." + std::to_string(kMaxCoverageCells));
  if (coverage_min_points_per_cell < 1)
    return Fail(why, "coverage_min_points_per_cell: expected >= 1");
  return true;
}

FitOptions AccurateFitOptions() {
  FitOptions f;
  f.center = CenterMode::kRay;
  f.ray_kernel_m = 0.03;
  f.surface_order = 4;
  f.robust_c = 3.0;
  return f;
}

const char* FitStatusName(FitStatus status) {
  switch (status) {
    case FitStatus::kOk: return "ok";
    case FitStatus::kTooFewPoints: return "too_few_points";
    case FitStatus::kNonFiniteInput: return "non_finite_input";
    case FitStatus::kDegenerate: return "degenerate";
    case FitStatus::kDepthJump: return "depth_jump";
    case FitStatus::kNotConverged: return "not_converged";
    case FitStatus::kRejectedCurvature: return "rejected_curvature";
    case FitStatus::kRejectedResidual: return "rejected_residual";
    case FitStatus::kRejectedCoverage: return "rejected_coverage";
  }
  return "not_converged";
}

bool ValidationOptions::Check(std::string* why) const {
  if (!std::isfinite(min_curvature_per_m))
    return Fail(why, "min_curvature_per_m: expected a finite value");
  if (!std::isfinite(max_curvature_per_m))
    return Fail(why, "max_curvature_per_m: expected a finite value");
  if (!(min_curvature_per_m <= max_curvature_per_m))
    return Fail(why, "min_curvature_per_m: expected <= max_curvature_per_m");
  if (!(std::isfinite(max_residual_rms_m) && max_residual_rms_m >= 0.0))
    return Fail(why, "max_residual_rms_m: expected a finite value >= 0");
  if (!(min_coverage >= 0.0 && min_coverage <= 1.0))
    return Fail(why, "min_coverage: expected a value in [0, 1]");
  return true;
}

const char* SolverExitName(SolverExit exit) {
  switch (exit) {
    case SolverExit::kNone: return "none";
    case SolverExit::kConvergedStep: return "converged_step";
    case SolverExit::kConvergedGradient: return "converged_gradient";
    case SolverExit::kConvergedCost: return "converged_cost";
    case SolverExit::kConvergedExact: return "converged_exact";
    case SolverExit::kStalled: return "stalled";
    case SolverExit::kMaxIterations: return "max_iterations";
    case SolverExit::kNonFinite: return "non_finite";
    case SolverExit::kTargetOutOfReach: return "target_out_of_reach";
  }
  return "none";
}

}  // namespace trailpatch
