// One colour per fit status, the slides' (valid red, rejected by curvature yellow, by residual
// purple, by coverage green), so the report's 3D scene and the annotator's preview draw a status
// alike. The fits that made no patch get their own colours where the annotator marks the footstep.
#pragma once

#include <cstdint>

#include "trailpatch/patch/fit.h"

namespace trailpatch {

struct StatusColour {
  uint8_t r = 0, g = 0, b = 0;
};

constexpr StatusColour ColourOfStatus(FitStatus s) {
  switch (s) {
    case FitStatus::kOk: return {220, 20, 20};                 // Red.
    case FitStatus::kRejectedCurvature: return {250, 215, 0};  // Yellow.
    case FitStatus::kRejectedResidual: return {140, 40, 200};  // Purple.
    case FitStatus::kRejectedCoverage: return {20, 170, 50};   // Green.
    case FitStatus::kDepthJump: return {0, 120, 255};          // Blue.
    case FitStatus::kNotConverged: return {255, 140, 0};       // Orange.
    default: return {150, 150, 150};                           // Grey: no patch.
  }
}

}  // namespace trailpatch
