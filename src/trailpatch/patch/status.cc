#include "trailpatch/patch/status.h"

namespace trailpatch {

bool FitHasPatch(FitStatus s) {
  return s == FitStatus::kOk || s == FitStatus::kRejectedCurvature ||
         s == FitStatus::kRejectedResidual || s == FitStatus::kRejectedCoverage;
}

const char* VerdictName(FitStatus s) {
  switch (s) {
    case FitStatus::kOk: return "valid";
    case FitStatus::kRejectedCurvature: return "rejected_curvature";
    case FitStatus::kRejectedResidual: return "rejected_residual";
    case FitStatus::kRejectedCoverage: return "rejected_coverage";
    default: return "fit_failed";
  }
}

bool ParseVerdict(const std::string& name, FitStatus* status) {
  for (FitStatus s : {FitStatus::kOk, FitStatus::kRejectedCurvature, FitStatus::kRejectedResidual,
                      FitStatus::kRejectedCoverage})
    if (name == VerdictName(s)) {
      *status = s;
      return true;
    }
  return false;
}

void StatusCounts::Add(FitStatus s) {
  switch (s) {
    case FitStatus::kOk: ++valid; break;
    case FitStatus::kRejectedCurvature: ++rejected_curvature; break;
    case FitStatus::kRejectedResidual: ++rejected_residual; break;
    case FitStatus::kRejectedCoverage: ++rejected_coverage; break;
    default: ++fit_failed; break;
  }
}

void StatusCounts::Add(const StatusCounts& o) {
  valid += o.valid;
  rejected_curvature += o.rejected_curvature;
  rejected_residual += o.rejected_residual;
  rejected_coverage += o.rejected_coverage;
  fit_failed += o.fit_failed;
}

double StatusCounts::dropped_fraction() const {
  const size_t n = validated();
  return n ? static_cast<double>(rejected()) / n : 0.0;
}

StatusColour ColourOfStatus(FitStatus s) {
  switch (s) {
    case FitStatus::kOk: return {220, 20, 20};                 // Red.
    case FitStatus::kRejectedCurvature: return {250, 215, 0};  // Yellow.
    case FitStatus::kRejectedResidual: return {140, 40, 200};  // Purple.
    case FitStatus::kRejectedCoverage: return {20, 170, 50};   // Green.
    case FitStatus::kDepthJump: return {0, 120, 255};          // Blue.
    case FitStatus::kNotConverged: return {255, 140, 0};       // Orange.
    default: return {150, 150, 150};                           // Grey.
  }
}

}  // namespace trailpatch
