// Constants and small helpers shared by the terrain's translation units (internal to the synth
// module): terrain.cc (construction and evaluation), terrain_bounds.cc (box bounds and ray
// casting), terrain_check.cc (validation), terrain_generate.cc (drawing a terrain from
// TerrainOptions) and synth_json.cc (terrain.json). The bounds' derivations are in terrain.h's
// header comment.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/synth/terrain.h"

namespace trailpatch {
namespace synth_internal {

// Limits that keep a corrupt terrain.json from asking for absurd memory.
constexpr size_t kMaxRocks = 2000000, kMaxWaves = 64, kMaxSteps = 200000, kMaxProfile = 200000;
constexpr double kMaxCoordinateM = 1e5;
constexpr double kMaxRockCells = 1.6e7;  // 250000 m^2 of 7.5 cm cells.
constexpr double kSlopeCellM = 0.15;          // [m] Grid of the rocks' global slope bound.
// A step edge further than this many widths from x contributes exactly (to double precision)
// its full rise or nothing: 1 - tanh(20) = 8.5e-18.
constexpr double kStepReach = 20.0;
constexpr double kRockSlopeFactor = 1.7174;   // max 6 r (1 - r^2)^2, see the header.
constexpr double kRockHessFactor = 8.0;       // max 6 (1 - q)(1 + 3q), see the header.
constexpr double kStepHessFactor = 0.3849;    // max sech^2 z |tanh z| = 2 / (3 sqrt 3).
constexpr double kPhiHessFactor = 1.5396;     // max Y |phi''| = 4 s (1 - s^2) at s = 1/sqrt 3.
constexpr double kPhiMax = 8.0 / 15;          // max |phi| / Y.

inline bool Finite(double v) { return std::isfinite(v); }

constexpr const char* kKinds = "trail, rocks, steps, slope, flat";
inline bool KnownKind(const std::string& k) {
  return k == "trail" || k == "rocks" || k == "steps" || k == "slope" || k == "flat";
}

// Half-extents along world x and y of a rock's rotated elliptic footprint.
inline void RockExtent(const Rock& r, double* ex, double* ey) {
  const double c = std::cos(r.orientation_rad), s = std::sin(r.orientation_rad);
  const double a = r.radius_major_m, b = r.radius_minor_m;
  *ex = std::sqrt(a * a * c * c + b * b * s * s);
  *ey = std::sqrt(a * a * s * s + b * b * c * c);
}

}  // namespace synth_internal
}  // namespace trailpatch
