// The one status model. FitStatus (patch/fit.h) is every patch's status, auto's and human's; from
// it come the verdict the outputs' "status" key names (valid, rejected_curvature,
// rejected_residual, rejected_coverage, fit_failed: steps 13-15 or a fit that made no patch),
// the counts by verdict (P.json's summary, H.json's, Table I's dropped rate) and the one colour
// the report's 3D scene and the annotator draw each status with (the slides' colours).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "trailpatch/patch/fit.h"

namespace trailpatch {

// A fit that produced a patch: valid, or rejected by the curvature, residual or coverage test.
bool FitHasPatch(FitStatus status);
// "valid", "rejected_curvature", "rejected_residual", "rejected_coverage" or "fit_failed".
const char* VerdictName(FitStatus status);
// The status of a verdict that names one ("valid" -> kOk, "rejected_*"); false for "fit_failed"
// (many statuses) and anything else.
bool ParseVerdict(const std::string& name, FitStatus* status);

// Patches by verdict. The paper's "dropped" rate: rejected by validation over all validated.
struct StatusCounts {
  size_t valid = 0, rejected_curvature = 0, rejected_residual = 0, rejected_coverage = 0;
  size_t fit_failed = 0;  // Not counted as "dropped": no patch was fitted.

  void Add(FitStatus status);
  void Add(const StatusCounts& other);
  size_t validated() const { return valid + rejected(); }
  size_t total() const { return validated() + fit_failed; }  // Every patch counted.
  size_t rejected() const { return rejected_curvature + rejected_residual + rejected_coverage; }
  double dropped_fraction() const;  // rejected / validated; 0 when none was validated.
};

struct StatusColour {
  uint8_t r = 0, g = 0, b = 0;
};
// Valid red, rejected by curvature yellow, by residual purple, by coverage green; a depth jump
// blue, no convergence orange; every other failure grey.
StatusColour ColourOfStatus(FitStatus status);

}  // namespace trailpatch
