// The fit's options and enums: Check bodies, names and parsers, the accurate profile's options.
#include <cmath>
#include <string>

#include "trailpatch/patch/fit.h"
#include "trailpatch/patch/fit_internal.h"
#include "trailpatch/patch/fit_option_tables.h"

namespace trailpatch {

using fit_internal::Fail;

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

// The ranges are FitOptionsTable()'s (patch/fit_option_tables.h); here the rest.
bool FitOptions::Check(std::string* why) const {
  if (!FitOptionsTable().Check(*this, why)) return false;
  if (!viewpoint.allFinite()) return Fail(why, "viewpoint: expected finite coordinates");
  if (surface_order > 2 && center != CenterMode::kRay)
    return Fail(why, "surface_order: " + std::to_string(surface_order) +
                         " needs center ray (the other centres fit the paraboloid alone: "
                         "surface_order 2)");
  return noise.Check(why);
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
  if (!ValidationOptionsTable().Check(*this, why)) return false;
  if (!(min_curvature_per_m <= max_curvature_per_m))
    return Fail(why, "min_curvature_per_m: expected <= max_curvature_per_m");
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
