// The terrain definition's validation (its terrain.json is synth_json.cc's).
#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/synth/terrain.h"
#include "trailpatch/synth/terrain_internal.h"

namespace trailpatch {
namespace {

using synth_internal::Finite;
using synth_internal::KnownKind;
using synth_internal::kKinds;
using synth_internal::kMaxCoordinateM;
using synth_internal::kMaxProfile;
using synth_internal::kMaxRockCells;
using synth_internal::kMaxRocks;
using synth_internal::kMaxSteps;
using synth_internal::kMaxWaves;
using synth_internal::RockExtent;

bool Fail(std::string* m, const std::string& msg) {
  *m = msg;
  return false;
}

// The parts of TerrainDefinition::Check, one per term: each returns false with *m = what is wrong.
bool CheckWaves(const std::vector<GroundWave>& waves, std::string* m) {
  if (waves.size() > kMaxWaves) return Fail(m, "at most 64 waves");
  for (size_t i = 0; i < waves.size(); ++i) {
    const GroundWave& w = waves[i];
    const std::string at = "waves[" + std::to_string(i) + "]";
    if (!Finite(w.amplitude_m) || std::abs(w.amplitude_m) > 10)
      return Fail(m, at + ".amplitude_m must be finite, |A| <= 10 m");
    if (!Finite(w.wavelength_m) || w.wavelength_m < 0.01 || w.wavelength_m > 1e5)
      return Fail(m, at + ".wavelength_m must be in [0.01, 1e5] m");
    if (!Finite(w.direction_rad) || !Finite(w.phase_rad))
      return Fail(m, at + ": direction_rad and phase_rad must be finite");
  }
  return true;
}

bool CheckSpline(const GroundSpline& spline, std::string* m) {
  if (spline.nx < 0 || spline.ny < 0 || (spline.nx == 0) != (spline.ny == 0))
    return Fail(m, "spline.nx and spline.ny must both be 0 (no spline) or both positive");
  if (spline.nx == 0) return true;
  if (static_cast<double>(spline.nx) * spline.ny > 4e6) return Fail(m, "spline: at most 4e6 control points");
  if (spline.heights_m.size() != static_cast<size_t>(spline.nx) * spline.ny)
    return Fail(m, "spline.heights_m must have nx * ny = " + std::to_string(static_cast<size_t>(spline.nx) * spline.ny) +
                " values, has " + std::to_string(spline.heights_m.size()));
  if (!Finite(spline.x0_m) || !Finite(spline.y0_m) || std::abs(spline.x0_m) > kMaxCoordinateM ||
      std::abs(spline.y0_m) > kMaxCoordinateM)
    return Fail(m, "spline.x0_m, y0_m must be finite, within +-1e5 m");
  if (!Finite(spline.spacing_m) || spline.spacing_m < 0.01 || spline.spacing_m > 1000)
    return Fail(m, "spline.spacing_m must be in [0.01, 1000] m");
  for (double c : spline.heights_m)
    if (!Finite(c) || std::abs(c) > 10) return Fail(m, "spline.heights_m must be finite, |c| <= 10 m");
  return true;
}

bool CheckProfile(const TrailProfile& p, std::string* m) {
  if (p.empty() && p.cross_slopes.empty()) return true;
  if (p.heights_m.size() > kMaxProfile) return Fail(m, "profile: at most 200000 controls");
  if (p.cross_slopes.size() != p.heights_m.size())
    return Fail(m, "profile.cross_slopes must have as many values as profile.heights_m (" +
                std::to_string(p.heights_m.size()) + "), has " + std::to_string(p.cross_slopes.size()));
  if (!Finite(p.x0_m) || std::abs(p.x0_m) > kMaxCoordinateM) return Fail(m, "profile.x0_m must be finite, within +-1e5 m");
  if (!Finite(p.spacing_m) || p.spacing_m < 0.1 || p.spacing_m > 1000)
    return Fail(m, "profile.spacing_m must be in [0.1, 1000] m");
  if (!Finite(p.cross_reach_m) || p.cross_reach_m < 0.1 || p.cross_reach_m > 1000)
    return Fail(m, "profile.cross_reach_m must be in [0.1, 1000] m");
  for (double z : p.heights_m)
    if (!Finite(z) || std::abs(z) > 1e4) return Fail(m, "profile.heights_m must be finite, |Z| <= 1e4 m");
  for (double g : p.cross_slopes)
    if (!Finite(g) || std::abs(g) > 10) return Fail(m, "profile.cross_slopes must be finite, |G| <= 10");
  return true;
}

bool CheckSteps(const std::vector<StepEdge>& steps, std::string* m) {
  if (steps.size() > kMaxSteps) return Fail(m, "at most 200000 steps");
  for (size_t i = 0; i < steps.size(); ++i) {
    const StepEdge& s = steps[i];
    const std::string at = "steps[" + std::to_string(i) + "]";
    if (!Finite(s.x_m) || std::abs(s.x_m) > kMaxCoordinateM) return Fail(m, at + ".x_m must be finite, |x| <= 1e5 m");
    if (!Finite(s.rise_m) || std::abs(s.rise_m) > 10) return Fail(m, at + ".rise_m must be finite, |rise| <= 10 m");
    if (!Finite(s.width_m) || s.width_m < 1e-4 || s.width_m > 100)
      return Fail(m, at + ".width_m must be in [1e-4, 100] m");
    if (i > 0 && !(s.x_m - steps[i - 1].x_m >= 10 * std::max(s.width_m, steps[i - 1].width_m)))
      return Fail(m, at + ".x_m must be at least 10 widths after the previous step (steps sorted by x)");
  }
  return true;
}

bool CheckRocks(const std::vector<Rock>& rocks, std::string* m) {
  if (rocks.size() > kMaxRocks) return Fail(m, "at most 2000000 rocks");
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (size_t i = 0; i < rocks.size(); ++i) {
    const Rock& r = rocks[i];
    const std::string at = "rocks[" + std::to_string(i) + "]";
    if (!Finite(r.x_m) || !Finite(r.y_m) || std::abs(r.x_m) > kMaxCoordinateM ||
        std::abs(r.y_m) > kMaxCoordinateM)
      return Fail(m, at + ": x_m, y_m must be finite, within +-1e5 m");
    if (!Finite(r.radius_minor_m) || !Finite(r.radius_major_m) || r.radius_minor_m < 1e-3 ||
        r.radius_major_m < r.radius_minor_m || r.radius_major_m > 100)
      return Fail(m, at + ": expected 1e-3 <= radius_minor_m <= radius_major_m <= 100 m");
    if (!Finite(r.orientation_rad)) return Fail(m, at + ".orientation_rad must be finite");
    if (!Finite(r.height_m) || std::abs(r.height_m) > 10) return Fail(m, at + ".height_m must be finite, |H| <= 10 m");
    double ex, ey;
    RockExtent(r, &ex, &ey);
    x0 = std::min(x0, r.x_m - ex);
    x1 = std::max(x1, r.x_m + ex);
    y0 = std::min(y0, r.y_m - ey);
    y1 = std::max(y1, r.y_m + ey);
  }
  if (!rocks.empty()) {
    const double cells = (std::floor((x1 - x0) / Terrain::kRockCellM) + 2) *
                         (std::floor((y1 - y0) / Terrain::kRockCellM) + 2);
    if (cells > kMaxRockCells)
      return Fail(m, "rocks spread over " + std::to_string(static_cast<long long>((x1 - x0) * (y1 - y0))) +
                  " m^2; at most 250000 m^2 is supported");
  }
  return true;
}

}  // namespace

bool TerrainDefinition::Check(std::string* why) const {
  std::string m;
  bool ok = true;
  if (!KnownKind(kind)) {
    m = "kind '" + kind + "' is not one of " + kKinds;
    ok = false;
  } else if (!Finite(base_height_m) || std::abs(base_height_m) > 1e4) {
    m = "base_height_m must be a finite height within +-1e4 m";
    ok = false;
  } else if (!Finite(grade_x) || !Finite(grade_y) || std::hypot(grade_x, grade_y) > 10) {
    m = "grade_x, grade_y must be finite slopes [m/m] with a norm <= 10";
    ok = false;
  } else {
    ok = CheckWaves(waves, &m) && CheckSpline(spline, &m) && CheckProfile(profile, &m) && CheckSteps(steps, &m) &&
         CheckRocks(rocks, &m);
  }
  if (!ok && why) *why = m;
  return ok;
}

}  // namespace trailpatch
