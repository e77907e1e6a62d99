#include "trailpatch/synth/terrain.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/synth/fast_math.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kTerrainFormat = "trailpatch-synth-terrain";
// Version 2 added "profile"; terrains without one are still written as version 1.
constexpr int kTerrainFormatVersion = 2;
// Rng stream of the terrain draw (frames use streams 0..N-1).
constexpr uint64_t kTerrainStream = 0x7465727261696eull;  // "terrain"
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

bool Finite(double v) { return std::isfinite(v); }

const char* const kKinds = "trail, rocks, steps, slope, flat";
bool KnownKind(const std::string& k) {
  return k == "trail" || k == "rocks" || k == "steps" || k == "slope" || k == "flat";
}

void RockExtent(const Rock& r, double* ex, double* ey) {
  const double c = std::cos(r.orientation_rad), s = std::sin(r.orientation_rad);
  const double a = r.radius_major_m, b = r.radius_minor_m;
  *ex = std::sqrt(a * a * c * c + b * b * s * s);
  *ey = std::sqrt(a * a * s * s + b * b * c * c);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Definition: validation and JSON.

bool TerrainDefinition::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!KnownKind(kind)) return fail("kind '" + kind + "' is not one of " + kKinds);
  if (!Finite(base_height_m) || std::abs(base_height_m) > 1e4)
    return fail("base_height_m must be a finite height within +-1e4 m");
  if (!Finite(grade_x) || !Finite(grade_y) || std::hypot(grade_x, grade_y) > 10)
    return fail("grade_x, grade_y must be finite slopes [m/m] with a norm <= 10");
  if (waves.size() > kMaxWaves) return fail("at most 64 waves");
  for (size_t i = 0; i < waves.size(); ++i) {
    const GroundWave& w = waves[i];
    const std::string at = "waves[" + std::to_string(i) + "]";
    if (!Finite(w.amplitude_m) || std::abs(w.amplitude_m) > 10)
      return fail(at + ".amplitude_m must be finite, |A| <= 10 m");
    if (!Finite(w.wavelength_m) || w.wavelength_m < 0.01 || w.wavelength_m > 1e5)
      return fail(at + ".wavelength_m must be in [0.01, 1e5] m");
    if (!Finite(w.direction_rad) || !Finite(w.phase_rad))
      return fail(at + ": direction_rad and phase_rad must be finite");
  }
  if (spline.nx < 0 || spline.ny < 0 || (spline.nx == 0) != (spline.ny == 0))
    return fail("spline.nx and spline.ny must both be 0 (no spline) or both positive");
  if (spline.nx > 0) {
    if (static_cast<double>(spline.nx) * spline.ny > 4e6) return fail("spline: at most 4e6 control points");
    if (spline.heights_m.size() != static_cast<size_t>(spline.nx) * spline.ny)
      return fail("spline.heights_m must have nx * ny = " + std::to_string(static_cast<size_t>(spline.nx) * spline.ny) +
                  " values, has " + std::to_string(spline.heights_m.size()));
    if (!Finite(spline.x0_m) || !Finite(spline.y0_m) || std::abs(spline.x0_m) > kMaxCoordinateM ||
        std::abs(spline.y0_m) > kMaxCoordinateM)
      return fail("spline.x0_m, y0_m must be finite, within +-1e5 m");
    if (!Finite(spline.spacing_m) || spline.spacing_m < 0.01 || spline.spacing_m > 1000)
      return fail("spline.spacing_m must be in [0.01, 1000] m");
    for (double c : spline.heights_m)
      if (!Finite(c) || std::abs(c) > 10) return fail("spline.heights_m must be finite, |c| <= 10 m");
  }
  if (!profile.empty() || !profile.cross_slopes.empty()) {
    const TrailProfile& p = profile;
    if (p.heights_m.size() > kMaxProfile) return fail("profile: at most 200000 controls");
    if (p.cross_slopes.size() != p.heights_m.size())
      return fail("profile.cross_slopes must have as many values as profile.heights_m (" +
                  std::to_string(p.heights_m.size()) + "), has " + std::to_string(p.cross_slopes.size()));
    if (!Finite(p.x0_m) || std::abs(p.x0_m) > kMaxCoordinateM) return fail("profile.x0_m must be finite, within +-1e5 m");
    if (!Finite(p.spacing_m) || p.spacing_m < 0.1 || p.spacing_m > 1000)
      return fail("profile.spacing_m must be in [0.1, 1000] m");
    if (!Finite(p.cross_reach_m) || p.cross_reach_m < 0.1 || p.cross_reach_m > 1000)
      return fail("profile.cross_reach_m must be in [0.1, 1000] m");
    for (double z : p.heights_m)
      if (!Finite(z) || std::abs(z) > 1e4) return fail("profile.heights_m must be finite, |Z| <= 1e4 m");
    for (double g : p.cross_slopes)
      if (!Finite(g) || std::abs(g) > 10) return fail("profile.cross_slopes must be finite, |G| <= 10");
  }
  if (steps.size() > kMaxSteps) return fail("at most 200000 steps");
  for (size_t i = 0; i < steps.size(); ++i) {
    const StepEdge& s = steps[i];
    const std::string at = "steps[" + std::to_string(i) + "]";
    if (!Finite(s.x_m) || std::abs(s.x_m) > kMaxCoordinateM) return fail(at + ".x_m must be finite, |x| <= 1e5 m");
    if (!Finite(s.rise_m) || std::abs(s.rise_m) > 10) return fail(at + ".rise_m must be finite, |rise| <= 10 m");
    if (!Finite(s.width_m) || s.width_m < 1e-4 || s.width_m > 100)
      return fail(at + ".width_m must be in [1e-4, 100] m");
    if (i > 0 && !(s.x_m - steps[i - 1].x_m >= 10 * std::max(s.width_m, steps[i - 1].width_m)))
      return fail(at + ".x_m must be at least 10 widths after the previous step (steps sorted by x)");
  }
  if (rocks.size() > kMaxRocks) return fail("at most 2000000 rocks");
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (size_t i = 0; i < rocks.size(); ++i) {
    const Rock& r = rocks[i];
    const std::string at = "rocks[" + std::to_string(i) + "]";
    if (!Finite(r.x_m) || !Finite(r.y_m) || std::abs(r.x_m) > kMaxCoordinateM ||
        std::abs(r.y_m) > kMaxCoordinateM)
      return fail(at + ": x_m, y_m must be finite, within +-1e5 m");
    if (!Finite(r.radius_minor_m) || !Finite(r.radius_major_m) || r.radius_minor_m < 1e-3 ||
        r.radius_major_m < r.radius_minor_m || r.radius_major_m > 100)
      return fail(at + ": expected 1e-3 <= radius_minor_m <= radius_major_m <= 100 m");
    if (!Finite(r.orientation_rad)) return fail(at + ".orientation_rad must be finite");
    if (!Finite(r.height_m) || std::abs(r.height_m) > 10) return fail(at + ".height_m must be finite, |H| <= 10 m");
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
      return fail("rocks spread over " + std::to_string(static_cast<long long>((x1 - x0) * (y1 - y0))) +
                  " m^2; at most 250000 m^2 is supported");
  }
  return true;
}

Json TerrainDefinition::ToJson() const {
  Json w = Json::array(), s = Json::array(), r = Json::array();
  for (const GroundWave& g : waves)
    w.push_back({{"amplitude_m", g.amplitude_m}, {"wavelength_m", g.wavelength_m},
                 {"direction_rad", g.direction_rad}, {"phase_rad", g.phase_rad}});
  for (const StepEdge& e : steps)
    s.push_back({{"x_m", e.x_m}, {"rise_m", e.rise_m}, {"width_m", e.width_m}});
  for (const Rock& k : rocks)
    r.push_back({{"x_m", k.x_m}, {"y_m", k.y_m}, {"radius_major_m", k.radius_major_m},
                 {"radius_minor_m", k.radius_minor_m}, {"orientation_rad", k.orientation_rad},
                 {"height_m", k.height_m}});
  const Json spl = {{"x0_m", spline.x0_m}, {"y0_m", spline.y0_m}, {"spacing_m", spline.spacing_m},
                    {"nx", spline.nx},     {"ny", spline.ny},     {"heights_m", spline.heights_m}};
  Json j = {{"kind", kind},       {"seed", seed},   {"base_height_m", base_height_m},
            {"grade_x", grade_x}, {"grade_y", grade_y}, {"waves", w}, {"spline", spl},
            {"steps", s},         {"rocks", r}};
  if (!profile.empty())
    j["profile"] = {{"x0_m", profile.x0_m},
                    {"spacing_m", profile.spacing_m},
                    {"cross_reach_m", profile.cross_reach_m},
                    {"heights_m", profile.heights_m},
                    {"cross_slopes", profile.cross_slopes}};
  return j;
}

TerrainDefinition TerrainDefinition::FromJson(const JsonReader& j) {
  TerrainDefinition d;
  d.kind = j["kind"].String();
  const JsonReader seed = j["seed"];
  if (seed.json().is_number_unsigned()) {
    d.seed = seed.json().get<uint64_t>();
  } else {
    const long long v = seed.Integer();
    if (v < 0) seed.Fail("expected a non-negative integer");
    d.seed = static_cast<uint64_t>(v);
  }
  d.base_height_m = j["base_height_m"].Number();
  d.grade_x = j["grade_x"].Number();
  d.grade_y = j["grade_y"].Number();
  const JsonReader w = j["waves"], s = j["steps"], r = j["rocks"];
  if (w.Size() > kMaxWaves) w.Fail("at most 64 waves");
  if (s.Size() > kMaxSteps) s.Fail("at most 200000 steps");
  if (r.Size() > kMaxRocks) r.Fail("at most 2000000 rocks");
  for (size_t i = 0; i < w.Size(); ++i) {
    const JsonReader e = w.At(i);
    e.RejectUnknownKeys({"amplitude_m", "wavelength_m", "direction_rad", "phase_rad"});
    d.waves.push_back({e["amplitude_m"].Number(), e["wavelength_m"].Number(),
                       e["direction_rad"].Number(), e["phase_rad"].Number()});
  }
  {
    const JsonReader spl = j["spline"];
    spl.RejectUnknownKeys({"x0_m", "y0_m", "spacing_m", "nx", "ny", "heights_m"});
    d.spline.x0_m = spl["x0_m"].Number();
    d.spline.y0_m = spl["y0_m"].Number();
    d.spline.spacing_m = spl["spacing_m"].Number();
    const long long nx = spl["nx"].Integer(), ny = spl["ny"].Integer();
    if (nx < 0 || ny < 0 || static_cast<double>(nx) * ny > 4e6) spl.Fail("nx, ny must be >= 0 with nx * ny <= 4e6");
    d.spline.nx = static_cast<int>(nx);
    d.spline.ny = static_cast<int>(ny);
    d.spline.heights_m = spl["heights_m"].Numbers(static_cast<size_t>(nx * ny));
  }
  if (j.Has("profile")) {
    const JsonReader p = j["profile"];
    p.RejectUnknownKeys({"x0_m", "spacing_m", "cross_reach_m", "heights_m", "cross_slopes"});
    d.profile.x0_m = p["x0_m"].Number();
    d.profile.spacing_m = p["spacing_m"].Number();
    d.profile.cross_reach_m = p["cross_reach_m"].Number();
    const JsonReader z = p["heights_m"];
    if (z.Size() < 1 || z.Size() > kMaxProfile) z.Fail("expected 1 to 200000 controls");
    d.profile.heights_m = z.Numbers(z.Size());
    d.profile.cross_slopes = p["cross_slopes"].Numbers(z.Size());
  }
  for (size_t i = 0; i < s.Size(); ++i) {
    const JsonReader e = s.At(i);
    e.RejectUnknownKeys({"x_m", "rise_m", "width_m"});
    d.steps.push_back({e["x_m"].Number(), e["rise_m"].Number(), e["width_m"].Number()});
  }
  for (size_t i = 0; i < r.Size(); ++i) {
    const JsonReader e = r.At(i);
    e.RejectUnknownKeys({"x_m", "y_m", "radius_major_m", "radius_minor_m", "orientation_rad", "height_m"});
    Rock k;
    k.x_m = e["x_m"].Number();
    k.y_m = e["y_m"].Number();
    k.radius_major_m = e["radius_major_m"].Number();
    k.radius_minor_m = e["radius_minor_m"].Number();
    k.orientation_rad = e["orientation_rad"].Number();
    k.height_m = e["height_m"].Number();
    d.rocks.push_back(k);
  }
  std::string why;
  if (!d.Check(&why)) j.Fail(why);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Terrain.

Terrain::Terrain(TerrainDefinition definition) : def_(std::move(definition)) {
  std::string why;
  if (!def_.Check(&why)) throw Error("terrain definition: " + why);

  for (const GroundWave& w : def_.waves) {
    const double k = 2 * kPi / w.wavelength_m;
    wave_k_.push_back(k);
    wave_cx_.push_back(std::cos(w.direction_rad));
    wave_cy_.push_back(std::sin(w.direction_rad));
    wave_hess_bound_ += std::abs(w.amplitude_m) * k * k;
    slope_bound_ += std::abs(w.amplitude_m) * k;
  }
  slope_bound_ += std::hypot(def_.grade_x, def_.grade_y);
  if (def_.spline.nx > 0) {
    // Power form of each cell, P = M^T C M with the uniform cubic B-spline basis matrix
    // B_a(t) = sum_m M[a][m] t^m, so an evaluation is a 2D Horner scheme (exact algebra; the
    // result differs from the basis-sum form only by rounding).
    const GroundSpline& g = def_.spline;
    spline_inv_spacing_ = 1.0 / g.spacing_m;
    static const double M[4][4] = {{1.0 / 6, -3.0 / 6, 3.0 / 6, -1.0 / 6},
                                   {4.0 / 6, 0.0, -6.0 / 6, 3.0 / 6},
                                   {1.0 / 6, 3.0 / 6, 3.0 / 6, -3.0 / 6},
                                   {0.0, 0.0, 0.0, 1.0 / 6}};
    auto control = [&](int i, int j) {
      return g.heights_m[size_t(std::clamp(j, 0, g.ny - 1)) * g.nx + size_t(std::clamp(i, 0, g.nx - 1))];
    };
    spline_cells_.assign(16 * size_t(g.nx + 4) * size_t(g.ny + 4), 0.0);
    for (int cj = -2; cj <= g.ny + 1; ++cj)
      for (int ci = -2; ci <= g.nx + 1; ++ci) {
        double* P = &spline_cells_[16 * (size_t(cj + 2) * (g.nx + 4) + size_t(ci + 2))];
        for (int n = 0; n < 4; ++n)
          for (int m = 0; m < 4; ++m) {
            double sum = 0;
            for (int b = 0; b < 4; ++b)
              for (int a = 0; a < 4; ++a) sum += M[a][m] * M[b][n] * control(ci - 1 + a, cj - 1 + b);
            P[4 * n + m] = sum;
          }
      }
    double cmax = 0;
    for (double c : def_.spline.heights_m) cmax = std::max(cmax, std::abs(c));
    const double sp = def_.spline.spacing_m;
    slope_bound_ += 2.13 * cmax / sp;
    wave_hess_bound_ += 6.25 * cmax / (sp * sp);
  }
  slope_base_ = slope_bound_;  // Plane + waves + spline: the same everywhere.
  if (!def_.profile.empty()) {
    // Power form of each profile cell (as the lattice's, in one dimension: Z and G coefficients
    // of t^0..t^3) and the difference bounds of the header comment over the clamped controls.
    const TrailProfile& pr = def_.profile;
    const int n = static_cast<int>(pr.heights_m.size());
    profile_inv_spacing_ = 1.0 / pr.spacing_m;
    profile_inv_reach_ = 1.0 / pr.cross_reach_m;
    static const double M[4][4] = {{1.0 / 6, -3.0 / 6, 3.0 / 6, -1.0 / 6},
                                   {4.0 / 6, 0.0, -6.0 / 6, 3.0 / 6},
                                   {1.0 / 6, 3.0 / 6, 3.0 / 6, -3.0 / 6},
                                   {0.0, 0.0, 0.0, 1.0 / 6}};
    auto z = [&](int i) { return pr.heights_m[size_t(std::clamp(i, 0, n - 1))]; };
    auto g = [&](int i) { return pr.cross_slopes[size_t(std::clamp(i, 0, n - 1))]; };
    profile_cells_.assign(8 * size_t(n + 4), 0.0);
    for (int ci = -2; ci <= n + 1; ++ci) {
      double* P = &profile_cells_[8 * size_t(ci + 2)];
      for (int m = 0; m < 4; ++m)
        for (int a = 0; a < 4; ++a) {
          P[m] += M[a][m] * z(ci - 1 + a);
          P[4 + m] += M[a][m] * g(ci - 1 + a);
        }
    }
    for (int i = -2; i <= n + 1; ++i) {
      profile_dz1_ = std::max(profile_dz1_, std::abs(z(i + 1) - z(i)));
      profile_dg1_ = std::max(profile_dg1_, std::abs(g(i + 1) - g(i)));
      profile_dz2_ = std::max(profile_dz2_, std::abs(z(i + 1) - 2 * z(i) + z(i - 1)));
      profile_dg2_ = std::max(profile_dg2_, std::abs(g(i + 1) - 2 * g(i) + g(i - 1)));
      profile_gmax_ = std::max(profile_gmax_, std::abs(g(i)));
    }
    const double sp = pr.spacing_m;
    profile_dz1_ /= sp;
    profile_dg1_ /= sp;
    profile_dz2_ /= sp * sp;
    profile_dg2_ /= sp * sp;
    // Rounding of the power form and of the sums (values are O(|Z|), far below these margins).
    const double slack = 1e-12 * (1 + profile_dz1_ + profile_dg1_ + profile_gmax_);
    slope_bound_ += std::hypot(profile_dz1_ + profile_dg1_ * kPhiMax * pr.cross_reach_m, profile_gmax_) + slack;
  }

  step_rise_before_.assign(def_.steps.size() + 1, 0.0);
  double step_slope = 0;
  for (size_t j = 0; j < def_.steps.size(); ++j) {
    const StepEdge& s = def_.steps[j];
    step_rise_before_[j + 1] = step_rise_before_[j] + s.rise_m;
    step_max_width_ = std::max(step_max_width_, s.width_m);
    step_slope = std::max(step_slope, std::abs(s.rise_m) / (2 * s.width_m));
  }
  // Edges are >= 10 widths apart, so the sech^2 tails of the others add < 1% (2 sech^2(5) ~ 7e-4).
  slope_bound_ += 1.01 * step_slope;

  if (def_.rocks.empty()) return;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  std::vector<double>& ex = rock_ex_;
  std::vector<double>& ey = rock_ey_;
  ex.resize(def_.rocks.size());
  ey.resize(def_.rocks.size());
  for (size_t i = 0; i < def_.rocks.size(); ++i) {
    const Rock& r = def_.rocks[i];
    RockExtent(r, &ex[i], &ey[i]);
    x0 = std::min(x0, r.x_m - ex[i]);
    x1 = std::max(x1, r.x_m + ex[i]);
    y0 = std::min(y0, r.y_m - ey[i]);
    y1 = std::max(y1, r.y_m + ey[i]);
    rocks_.push_back({r.x_m, r.y_m, std::cos(r.orientation_rad), std::sin(r.orientation_rad),
                      1.0 / (r.radius_major_m * r.radius_major_m),
                      1.0 / (r.radius_minor_m * r.radius_minor_m), r.height_m});
    rock_hess_.push_back(kRockHessFactor * std::abs(r.height_m) / (r.radius_minor_m * r.radius_minor_m));
  }
  cell_x0_ = x0;
  cell_y0_ = y0;
  ncx_ = static_cast<int>(std::floor((x1 - x0) / kRockCellM)) + 1;
  ncy_ = static_cast<int>(std::floor((y1 - y0) / kRockCellM)) + 1;
  const size_t ncell = static_cast<size_t>(ncx_) * ncy_;
  auto cell_range = [&](size_t i, int* ix0, int* ix1, int* iy0, int* iy1) {
    const Rock& r = def_.rocks[i];
    *ix0 = std::max(0, static_cast<int>(std::floor((r.x_m - ex[i] - x0) / kRockCellM)));
    *ix1 = std::min(ncx_ - 1, static_cast<int>(std::floor((r.x_m + ex[i] - x0) / kRockCellM)));
    *iy0 = std::max(0, static_cast<int>(std::floor((r.y_m - ey[i] - y0) / kRockCellM)));
    *iy1 = std::min(ncy_ - 1, static_cast<int>(std::floor((r.y_m + ey[i] - y0) / kRockCellM)));
  };
  std::vector<uint32_t> count(ncell + 1, 0);
  for (size_t i = 0; i < rocks_.size(); ++i) {
    int ix0, ix1, iy0, iy1;
    cell_range(i, &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) ++count[size_t(iy) * ncx_ + ix + 1];
  }
  for (size_t c = 0; c < ncell; ++c) count[c + 1] += count[c];
  cell_start_ = count;
  cell_rocks_.resize(cell_start_.back());
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < rocks_.size(); ++i) {  // In index order: lists stay sorted.
    int ix0, ix1, iy0, iy1;
    cell_range(i, &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) cell_rocks_[fill[size_t(iy) * ncx_ + ix]++] = static_cast<uint32_t>(i);
  }
  // The rocks' share of the global slope bound: the largest sum of 1.7174 |H| / b over the rocks
  // whose bounding box meets one cell of a 15 cm grid (the hash's cell size before it was
  // halved: the bound, which only tests compare with, keeps its value).
  const int nsx = static_cast<int>(std::floor((x1 - x0) / kSlopeCellM)) + 1;
  const int nsy = static_cast<int>(std::floor((y1 - y0) / kSlopeCellM)) + 1;
  std::vector<double> cell_slope(size_t(nsx) * nsy, 0.0);
  for (size_t i = 0; i < rocks_.size(); ++i) {
    const Rock& r = def_.rocks[i];
    const int sx0 = std::max(0, static_cast<int>(std::floor((r.x_m - ex[i] - x0) / kSlopeCellM)));
    const int sx1 = std::min(nsx - 1, static_cast<int>(std::floor((r.x_m + ex[i] - x0) / kSlopeCellM)));
    const int sy0 = std::max(0, static_cast<int>(std::floor((r.y_m - ey[i] - y0) / kSlopeCellM)));
    const int sy1 = std::min(nsy - 1, static_cast<int>(std::floor((r.y_m + ey[i] - y0) / kSlopeCellM)));
    const double h = std::abs(r.height_m), b = r.radius_minor_m;
    for (int iy = sy0; iy <= sy1; ++iy)
      for (int ix = sx0; ix <= sx1; ++ix) cell_slope[size_t(iy) * nsx + ix] += kRockSlopeFactor * h / b;
  }
  slope_bound_ += *std::max_element(cell_slope.begin(), cell_slope.end());
}

void Terrain::Rocks(double x, double y, TerrainPoint* out, bool hessian) const {
  if (rocks_.empty()) return;
  const double fx = (x - cell_x0_) / kRockCellM, fy = (y - cell_y0_) / kRockCellM;
  if (!(fx >= 0 && fy >= 0 && fx < ncx_ && fy < ncy_)) return;
  const size_t c = size_t(static_cast<int>(fy)) * ncx_ + static_cast<int>(fx);
  for (uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
    const RockEval& r = rocks_[cell_rocks_[k]];
    const double dx = x - r.x, dy = y - r.y;
    const double u = r.c * dx + r.s * dy, v = -r.s * dx + r.c * dy;
    const double q = u * u * r.inv_a2 + v * v * r.inv_b2;
    if (q >= 1.0) continue;
    const double w = 1.0 - q, w2 = w * w;
    out->height_m += r.h * w2 * w;
    out->rock_height_m += r.h * w2 * w;
    // grad q = 2 R^T D (u, v).
    const double du = 2 * u * r.inv_a2, dv = 2 * v * r.inv_b2;
    const double qx = r.c * du - r.s * dv, qy = r.s * du + r.c * dv;
    const double gscale = -3 * r.h * w2;
    out->gradient.x() += gscale * qx;
    out->gradient.y() += gscale * qy;
    if (hessian) {
      // Hess q = 2 R^T D R.
      const double qxx = 2 * (r.c * r.c * r.inv_a2 + r.s * r.s * r.inv_b2);
      const double qxy = 2 * r.c * r.s * (r.inv_a2 - r.inv_b2);
      const double qyy = 2 * (r.s * r.s * r.inv_a2 + r.c * r.c * r.inv_b2);
      const double a = 6 * r.h * w;
      out->hessian(0, 0) += a * qx * qx + gscale * qxx;
      out->hessian(0, 1) += a * qx * qy + gscale * qxy;
      out->hessian(1, 1) += a * qy * qy + gscale * qyy;
    }
  }
}

void Terrain::Spline(double x, double y, TerrainPoint* out, bool hessian) const {
  const GroundSpline& g = def_.spline;
  if (g.nx == 0) return;
  // Cell (i, j) = floor of the lattice coordinates, (tu, tv) in [0, 1)^2 inside it. Cells are
  // clamped to [-2, n + 1]: beyond, all four controls of a cell are border values and the
  // surface is flat there either way.
  const double inv = spline_inv_spacing_;
  const double u = std::clamp((x - g.x0_m) * inv, -2.0, g.nx + 1.5);
  const double v = std::clamp((y - g.y0_m) * inv, -2.0, g.ny + 1.5);
  const double fu = std::floor(u), fv = std::floor(v);
  const double tu = u - fu, tv = v - fv;
  const size_t cell = size_t(static_cast<int>(fv) + 2) * (g.nx + 4) + size_t(static_cast<int>(fu) + 2);
  const double* P = &spline_cells_[16 * cell];  // P[4 n + m]: coefficient of tu^m tv^n.
  double A[4], Au[4], Auu[4];
  for (int n = 0; n < 4; ++n) {
    const double* q = P + 4 * n;
    A[n] = ((q[3] * tu + q[2]) * tu + q[1]) * tu + q[0];
    Au[n] = (3 * q[3] * tu + 2 * q[2]) * tu + q[1];
    Auu[n] = 6 * q[3] * tu + 2 * q[2];
  }
  out->height_m += ((A[3] * tv + A[2]) * tv + A[1]) * tv + A[0];
  out->gradient.x() += (((Au[3] * tv + Au[2]) * tv + Au[1]) * tv + Au[0]) * inv;
  out->gradient.y() += ((3 * A[3] * tv + 2 * A[2]) * tv + A[1]) * inv;
  if (hessian) {
    const double ii = inv * inv;
    out->hessian(0, 0) += (((Auu[3] * tv + Auu[2]) * tv + Auu[1]) * tv + Auu[0]) * ii;
    out->hessian(0, 1) += ((3 * Au[3] * tv + 2 * Au[2]) * tv + Au[1]) * ii;
    out->hessian(1, 1) += (6 * A[3] * tv + 2 * A[2]) * ii;
  }
}

void Terrain::Profile(double x, double y, TerrainPoint* out, bool hessian) const {
  const TrailProfile& pr = def_.profile;
  if (pr.heights_m.empty()) return;
  // Cell and parameter as in Spline() (clamped beyond the ends, where the profile is level).
  const int n = static_cast<int>(pr.heights_m.size());
  const double inv = profile_inv_spacing_;
  const double u = std::clamp((x - pr.x0_m) * inv, -2.0, n + 1.5);
  const double fu = std::floor(u), t = u - fu;
  const double* P = &profile_cells_[8 * size_t(static_cast<int>(fu) + 2)];
  const double Z = ((P[3] * t + P[2]) * t + P[1]) * t + P[0];
  const double Zt = ((3 * P[3] * t + 2 * P[2]) * t + P[1]) * inv;
  const double G = ((P[7] * t + P[6]) * t + P[5]) * t + P[4];
  const double Gt = ((3 * P[7] * t + 2 * P[6]) * t + P[5]) * inv;
  // phi (header comment), evaluated at y clamped to [-Y, Y], where phi' and phi'' vanish.
  const double Y = pr.cross_reach_m, iY = profile_inv_reach_;
  const double yc = std::clamp(y, -Y, Y), u2 = yc * yc * iY * iY, w = 1.0 - u2;
  const double phi = yc * (1.0 - u2 * (2.0 / 3 - u2 * 0.2)), dphi = w * w;
  out->height_m += Z + G * phi;
  out->gradient.x() += Zt + Gt * phi;
  out->gradient.y() += G * dphi;
  if (hessian) {
    const double ii = inv * inv;
    const double Ztt = (6 * P[3] * t + 2 * P[2]) * ii, Gtt = (6 * P[7] * t + 2 * P[6]) * ii;
    out->hessian(0, 0) += Ztt + Gtt * phi;
    out->hessian(0, 1) += Gt * dphi;
    out->hessian(1, 1) += G * (-4 * yc * iY * iY * w);
  }
}

void Terrain::Evaluate(double x, double y, TerrainPoint* out, bool hessian) const {
  out->height_m = def_.base_height_m + def_.grade_x * x + def_.grade_y * y;
  out->gradient = Eigen::Vector2d(def_.grade_x, def_.grade_y);
  out->hessian.setZero();
  out->rock_height_m = 0;
  for (size_t i = 0; i < wave_k_.size(); ++i) {
    const GroundWave& w = def_.waves[i];
    const double k = wave_k_[i];
    const double arg = k * (wave_cx_[i] * x + wave_cy_[i] * y) + w.phase_rad;
    double s, c;
    synth_internal::SinCos(arg, &s, &c);
    out->height_m += w.amplitude_m * s;
    const double g = w.amplitude_m * k * c;
    out->gradient.x() += g * wave_cx_[i];
    out->gradient.y() += g * wave_cy_[i];
    if (hessian) {
      const double hh = -w.amplitude_m * k * k * s;
      out->hessian(0, 0) += hh * wave_cx_[i] * wave_cx_[i];
      out->hessian(0, 1) += hh * wave_cx_[i] * wave_cy_[i];
      out->hessian(1, 1) += hh * wave_cy_[i] * wave_cy_[i];
    }
  }
  Spline(x, y, out, hessian);
  Profile(x, y, out, hessian);
  if (!def_.steps.empty()) {
    const auto& st = def_.steps;
    const double reach = kStepReach * step_max_width_;
    const size_t j0 = std::lower_bound(st.begin(), st.end(), x - reach,
                                       [](const StepEdge& e, double v) { return e.x_m < v; }) -
                      st.begin();
    out->height_m += step_rise_before_[j0];
    for (size_t j = j0; j < st.size() && st[j].x_m <= x + reach; ++j) {
      const double z = (x - st[j].x_m) / st[j].width_m;
      const double t = std::tanh(z), sech2 = 1 - t * t;
      out->height_m += 0.5 * st[j].rise_m * (1 + t);
      out->gradient.x() += 0.5 * st[j].rise_m / st[j].width_m * sech2;
      if (hessian) out->hessian(0, 0) -= st[j].rise_m / (st[j].width_m * st[j].width_m) * sech2 * t;
    }
  }
  Rocks(x, y, out, hessian);
  out->hessian(1, 0) = out->hessian(0, 1);
}

double Terrain::Height(double x, double y) const {
  TerrainPoint p;
  Evaluate(x, y, &p, false);
  return p.height_m;
}

double Terrain::BaseHeight(double x, double y) const {
  TerrainPoint p;
  Evaluate(x, y, &p, false);
  return p.height_m - p.rock_height_m;
}

void PrincipalCurvatures(const Eigen::Vector2d& g, const Eigen::Matrix2d& H, double* kmin,
                         double* kmax, Eigen::Vector3d* dir_kmin, Eigen::Vector3d* dir_kmax) {
  const double W2 = 1 + g.squaredNorm(), W = std::sqrt(W2);
  const Eigen::Matrix2d S = (Eigen::Matrix2d::Identity() - g * g.transpose() / W2) * H / W;
  const double half_tr = 0.5 * S.trace(), det = S.determinant();
  const double disc = std::sqrt(std::max(0.0, half_tr * half_tr - det));
  *kmin = half_tr - disc;
  *kmax = half_tr + disc;
  if (!dir_kmin && !dir_kmax) return;
  // Eigenvector of S for kmin: orthogonal to both rows of S - kmin I; take the better one.
  const Eigen::Vector2d a(S(0, 1), *kmin - S(0, 0)), b(*kmin - S(1, 1), S(1, 0));
  Eigen::Vector2d v = a.squaredNorm() >= b.squaredNorm() ? a : b;
  if (v.squaredNorm() < 1e-24 * (1 + S.squaredNorm())) v = Eigen::Vector2d(1, 0);  // Umbilic.
  const Eigen::Vector3d t = Eigen::Vector3d(v.x(), v.y(), g.dot(v)).normalized();
  const Eigen::Vector3d n = Eigen::Vector3d(-g.x(), -g.y(), 1).normalized();
  if (dir_kmin) *dir_kmin = t;
  // Principal directions are orthogonal in the tangent plane.
  if (dir_kmax) *dir_kmax = n.cross(t).normalized();
}

SurfaceTruth Terrain::Truth(double x, double y) const {
  TerrainPoint p;
  Evaluate(x, y, &p, true);
  SurfaceTruth t;
  t.point = Eigen::Vector3d(x, y, p.height_m);
  t.normal = Eigen::Vector3d(-p.gradient.x(), -p.gradient.y(), 1).normalized();
  PrincipalCurvatures(p.gradient, p.hessian, &t.kmin, &t.kmax, &t.dir_kmin, &t.dir_kmax);
  t.slope_deg = std::acos(std::min(1.0, t.normal.z())) * 180 / kPi;
  return t;
}

// Distance-aware bounds over a box. For a rock, q >= dist(centre, box)^2 / a^2 =: q0 on the
// box, and the per-rock bounds of the header fall off beyond their maxima:
//   |grad b| <= 6 |H| (1 - q)^2 sqrt(q) / b      (max 1.7174 |H| / b at q = 1/5)
//   ||Hess b|| <= 6 |H| (1 - q)(1 + 3q) / b^2    (max 8 |H| / b^2 at q = 1/3)
// For a step, z >= dist(X, [x0, x1]) / w =: z0 and s' = R/(2w) sech^2 z, |s''| = R/w^2 sech^2 z
// |tanh z| (max 0.3849 R / w^2 at z = 0.6585) decrease beyond their maxima.
void Terrain::BoxBounds(double x0, double x1, double y0, double y1, double* slope, double* hess) const {
  double sl = slope_base_, he = wave_hess_bound_;
  if (!def_.profile.empty()) {
    // Header comment: Phi = min(8 Y / 15, max |y|) over the box.
    const double Y = def_.profile.cross_reach_m;
    const double phi = std::min(kPhiMax * Y, std::max(std::abs(y0), std::abs(y1)));
    const double slack = 1e-12 * (1 + profile_dz1_ + profile_dg1_ + profile_gmax_ + profile_dz2_ + profile_dg2_);
    sl += std::hypot(profile_dz1_ + profile_dg1_ * phi, profile_gmax_) + slack;
    he += std::max(profile_dz2_ + profile_dg2_ * phi + profile_dg1_, profile_dg1_ + kPhiHessFactor * profile_gmax_ / Y) +
          slack;
  }
  if (!def_.steps.empty()) {
    const double reach = kStepReach * step_max_width_;
    const auto& st = def_.steps;
    size_t j = std::lower_bound(st.begin(), st.end(), x0 - reach,
                                [](const StepEdge& e, double v) { return e.x_m < v; }) - st.begin();
    for (; j < st.size() && st[j].x_m <= x1 + reach; ++j) {
      const double w = st[j].width_m, R = std::abs(st[j].rise_m);
      const double z0 = std::max(0.0, std::max(x0 - st[j].x_m, st[j].x_m - x1)) / w;
      const double t = std::tanh(z0), sech2 = 1 - t * t;
      sl += R / (2 * w) * sech2;
      he += R / (w * w) * (z0 <= 0.6585 ? kStepHessFactor : sech2 * t);
    }
    sl += 1e-15;  // The tails of the steps beyond the reach (< 2e-17 R / w each).
    he += 1e-15;
  }
  if (!rocks_.empty()) {
    const int ix0 = std::max(0, static_cast<int>(std::floor((x0 - cell_x0_) / kRockCellM)));
    const int ix1 = std::min(ncx_ - 1, static_cast<int>(std::floor((x1 - cell_x0_) / kRockCellM)));
    const int iy0 = std::max(0, static_cast<int>(std::floor((y0 - cell_y0_) / kRockCellM)));
    const int iy1 = std::min(ncy_ - 1, static_cast<int>(std::floor((y1 - cell_y0_) / kRockCellM)));
    // The rocks whose bounding box meets the box, each once (cell lists are sorted by index).
    uint32_t local[64];
    std::vector<uint32_t> many;
    size_t count = 0;
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const size_t c = size_t(iy) * ncx_ + ix;
        for (uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const uint32_t i = cell_rocks_[k];
          const RockEval& r = rocks_[i];
          if (!(r.x + rock_ex_[i] >= x0 && r.x - rock_ex_[i] <= x1 && r.y + rock_ey_[i] >= y0 &&
                r.y - rock_ey_[i] <= y1))
            continue;
          if (count < 64) local[count] = i;
          else many.push_back(i);
          ++count;
        }
      }
    if (count > 64) many.insert(many.begin(), local, local + 64);
    uint32_t* begin = count > 64 ? many.data() : local;
    std::sort(begin, begin + count);
    const size_t unique = std::unique(begin, begin + count) - begin;
    for (size_t k = 0; k < unique; ++k) {
      const uint32_t i = begin[k];
      const RockEval& r = rocks_[i];
      const Rock& rock = def_.rocks[i];
      const double dx = std::max(0.0, std::max(x0 - r.x, r.x - x1));
      const double dy = std::max(0.0, std::max(y0 - r.y, r.y - y1));
      const double q0 = (dx * dx + dy * dy) / (rock.radius_major_m * rock.radius_major_m);
      if (q0 >= 1) continue;
      const double H = std::abs(rock.height_m), b = rock.radius_minor_m;
      sl += q0 <= 0.2 ? kRockSlopeFactor * H / b : 6 * H * (1 - q0) * (1 - q0) * std::sqrt(q0) / b;
      he += (q0 <= 1.0 / 3 ? kRockHessFactor : 6 * (1 - q0) * (1 + 3 * q0)) * H / (b * b);
    }
  }
  if (slope) *slope = sl;
  if (hess) *hess = he;
}

double Terrain::HessianBound(double x0, double x1, double y0, double y1) const {
  double h;
  BoxBounds(x0, x1, y0, y1, nullptr, &h);
  return h;
}

double Terrain::SlopeBound(double x0, double x1, double y0, double y1) const {
  double s;
  BoxBounds(x0, x1, y0, y1, &s, nullptr);
  return s;
}

bool Terrain::IntersectRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                           double t_max, double* t_hit, double tol_m) const {
  TerrainPoint p;
  auto f = [&](double t, double* df) {
    Evaluate(o.x() + t * d.x(), o.y() + t * d.y(), &p, false);
    if (df) *df = d.z() - p.gradient.x() * d.x() - p.gradient.y() * d.y();
    return o.z() + t * d.z() - p.height_m;
  };
  const double dxy = std::hypot(d.x(), d.y());
  // Sphere tracing with a slope bound L valid over a window of the ray: inside the window f
  // (the ray's height above h) falls at most at rate L |d_xy| - d_z, so a step of f / rate
  // cannot cross the surface. Windows are kWindowM long (in t; short, so that one steep feature
  // such as a step edge only slows the march near it); L is recomputed per window.
  constexpr double kWindowM = 0.02;
  // Features shorter than this along the ray may be stepped over (documented in the header).
  constexpr double kMinStep = 1e-5;
  double t = t_min, ft = f(t, nullptr);
  if (ft < 0) return false;  // Origin below the surface.
  double window_end = t, rate = 0;
  double t_lo = t, t_hi = 0, f_hi = 0;
  bool bracket = false;
  for (long it = 0; it < 10000000 && !bracket; ++it) {
    if (ft <= tol_m) {
      *t_hit = t;
      return true;
    }
    if (t >= t_max) return false;
    if (t >= window_end) {
      window_end = std::min(t + kWindowM, t_max);
      const double xa = o.x() + t * d.x(), xb = o.x() + window_end * d.x();
      const double ya = o.y() + t * d.y(), yb = o.y() + window_end * d.y();
      rate = SlopeBound(std::min(xa, xb), std::max(xa, xb), std::min(ya, yb), std::max(ya, yb)) * dxy - d.z();
    }
    // Never beyond the window, where L is not known (rate <= 0: the ray cannot meet h in it).
    const double tn = rate > 0 ? std::min(t + std::max(ft / rate, kMinStep), window_end) : window_end;
    const double fn = f(tn, nullptr);
    if (fn <= 0) {
      t_lo = t;
      t_hi = tn;
      f_hi = fn;
      bracket = true;
    } else {
      t = tn;
      ft = fn;
    }
  }
  if (!bracket) return false;
  // f(t_lo) > 0 >= f(t_hi): safeguarded Newton (bisection when the step leaves the bracket).
  double tc = t_hi, df = 0, fc = f_hi;
  f(tc, &df);
  for (int it = 0; it < 200; ++it) {
    if (std::abs(fc) <= tol_m || t_hi - t_lo < 1e-13) break;
    double tn = (df < 0) ? tc - fc / df : 0.5 * (t_lo + t_hi);
    if (!(tn > t_lo && tn < t_hi)) tn = 0.5 * (t_lo + t_hi);
    tc = tn;
    fc = f(tc, &df);
    if (fc > 0) t_lo = tc; else t_hi = tc;
  }
  *t_hit = tc;
  return true;
}

Json Terrain::ToJson() const {
  Json j = def_.ToJson();
  j["format"] = kTerrainFormat;
  // Without a profile the file is exactly what version 1 wrote, so it stays version 1.
  j["format_version"] = def_.profile.empty() ? 1 : kTerrainFormatVersion;
  return j;
}

void Terrain::WriteJsonFile(const std::string& path) const { trailpatch::WriteJsonFile(path, ToJson()); }

Terrain Terrain::ReadJsonFile(const std::string& path) {
  const Json j = trailpatch::ReadJsonFile(path);
  const JsonReader r(j, path);
  if (r["format"].String() != kTerrainFormat)
    r["format"].Fail(std::string("expected \"") + kTerrainFormat + "\"");
  const long long version = r["format_version"].Integer();
  if (version < 1 || version > kTerrainFormatVersion)
    r["format_version"].Fail("unsupported version (this trailpatch reads versions 1 and 2)");
  if (version == 1) {  // Before the trail profile.
    r.RejectUnknownKeys({"format", "format_version", "kind", "seed", "base_height_m", "grade_x",
                         "grade_y", "waves", "spline", "steps", "rocks"});
  } else {
    r.RejectUnknownKeys({"format", "format_version", "kind", "seed", "base_height_m", "grade_x",
                         "grade_y", "waves", "spline", "profile", "steps", "rocks"});
    if (!r.Has("profile")) r.Fail("format_version 2: missing key \"profile\" (version 1 files have none)");
  }
  return Terrain(TerrainDefinition::FromJson(r));
}

// ---------------------------------------------------------------------------------------------
// Generation.

bool TrailTerrainOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "terrain.trail." + m;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(profile_spacing_m, 0.5, 100)) return fail("profile_spacing_m must be in [0.5, 100] m");
  if (!in(grade_max_deg, 0, 40)) return fail("grade_max_deg must be in [0, 40] deg");
  if (!in(grade_change_deg, 0, 40)) return fail("grade_change_deg must be in [0, 40] deg");
  if (!in(cross_slope_max_deg, 0, 40)) return fail("cross_slope_max_deg must be in [0, 40] deg");
  if (!in(cross_slope_change_deg, 0, 40)) return fail("cross_slope_change_deg must be in [0, 40] deg");
  if (!in(cross_reach_m, 0.5, 100)) return fail("cross_reach_m must be in [0.5, 100] m");
  if (!in(stone_density_per_m2, 0, 50)) return fail("stone_density_per_m2 must be in [0, 50] per m^2");
  if (!in(stone_radius_min_m, 0.01, 5) || !in(stone_radius_max_m, stone_radius_min_m, 5))
    return fail("stone_radius_min_m <= stone_radius_max_m, in [0.01, 5] m, expected");
  if (!in(stone_aspect_min, 0.01, 1)) return fail("stone_aspect_min must be in [0.01, 1]");
  if (!in(stone_height_ratio_min, 1e-3, 2) || !in(stone_height_ratio_max, stone_height_ratio_min, 2))
    return fail("stone_height_ratio_min <= stone_height_ratio_max, in [0.001, 2], expected");
  if (!in(stone_height_min_m, 1e-3, 2) || !in(stone_height_max_m, stone_height_min_m, 2))
    return fail("stone_height_min_m <= stone_height_max_m, in [0.001, 2] m, expected");
  if (!in(ridge_density_per_m2, 0, 50)) return fail("ridge_density_per_m2 must be in [0, 50] per m^2");
  if (!in(ridge_radius_min_m, 0.01, 5) || !in(ridge_radius_max_m, ridge_radius_min_m, 5))
    return fail("ridge_radius_min_m <= ridge_radius_max_m, in [0.01, 5] m, expected");
  if (!in(ridge_aspect_min, 0.01, 1) || !in(ridge_aspect_max, ridge_aspect_min, 1))
    return fail("ridge_aspect_min <= ridge_aspect_max, in [0.01, 1], expected");
  if (!in(ridge_height_ratio_min, 1e-3, 2) || !in(ridge_height_ratio_max, ridge_height_ratio_min, 2))
    return fail("ridge_height_ratio_min <= ridge_height_ratio_max, in [0.001, 2], expected");
  if (!in(hollow_density_per_m2, 0, 50)) return fail("hollow_density_per_m2 must be in [0, 50] per m^2");
  if (!in(hollow_radius_min_m, 0.01, 5) || !in(hollow_radius_max_m, hollow_radius_min_m, 5))
    return fail("hollow_radius_min_m <= hollow_radius_max_m, in [0.01, 5] m, expected");
  if (!in(hollow_aspect_min, 0.01, 1) || !in(hollow_aspect_max, hollow_aspect_min, 1))
    return fail("hollow_aspect_min <= hollow_aspect_max, in [0.01, 1], expected");
  if (!in(hollow_depth_ratio_min, 1e-3, 2) || !in(hollow_depth_ratio_max, hollow_depth_ratio_min, 2))
    return fail("hollow_depth_ratio_min <= hollow_depth_ratio_max, in [0.001, 2], expected");
  if (!in(ledge_width_min_m, 0.002, 1) || !in(ledge_width_max_m, ledge_width_min_m, 1))
    return fail("ledge_width_min_m <= ledge_width_max_m, in [0.002, 1] m, expected");
  if (!in(ledge_spacing_min_m, 10 * ledge_width_max_m, 100) || !in(ledge_spacing_max_m, ledge_spacing_min_m, 100))
    return fail("ledge_spacing_min_m must be >= 10 ledge widths and <= ledge_spacing_max_m <= 100 m");
  if (!in(ledge_rise_min_m, 0, 1) || !in(ledge_rise_max_m, ledge_rise_min_m, 1))
    return fail("ledge_rise_min_m <= ledge_rise_max_m, in [0, 1] m, expected");
  if (!in(ledge_down_fraction, 0, 1)) return fail("ledge_down_fraction must be in [0, 1]");
  if (!std::isfinite(first_ledge_x_m)) return fail("first_ledge_x_m must be finite");
  return true;
}

Json TrailTerrainOptions::ToJson() const {
  return {{"profile_spacing_m", profile_spacing_m},
          {"grade_max_deg", grade_max_deg},
          {"grade_change_deg", grade_change_deg},
          {"cross_slope_max_deg", cross_slope_max_deg},
          {"cross_slope_change_deg", cross_slope_change_deg},
          {"cross_reach_m", cross_reach_m},
          {"stone_density_per_m2", stone_density_per_m2},
          {"stone_radius_min_m", stone_radius_min_m},
          {"stone_radius_max_m", stone_radius_max_m},
          {"stone_aspect_min", stone_aspect_min},
          {"stone_height_ratio_min", stone_height_ratio_min},
          {"stone_height_ratio_max", stone_height_ratio_max},
          {"stone_height_min_m", stone_height_min_m},
          {"stone_height_max_m", stone_height_max_m},
          {"ridge_density_per_m2", ridge_density_per_m2},
          {"ridge_radius_min_m", ridge_radius_min_m},
          {"ridge_radius_max_m", ridge_radius_max_m},
          {"ridge_aspect_min", ridge_aspect_min},
          {"ridge_aspect_max", ridge_aspect_max},
          {"ridge_height_ratio_min", ridge_height_ratio_min},
          {"ridge_height_ratio_max", ridge_height_ratio_max},
          {"hollow_density_per_m2", hollow_density_per_m2},
          {"hollow_radius_min_m", hollow_radius_min_m},
          {"hollow_radius_max_m", hollow_radius_max_m},
          {"hollow_aspect_min", hollow_aspect_min},
          {"hollow_aspect_max", hollow_aspect_max},
          {"hollow_depth_ratio_min", hollow_depth_ratio_min},
          {"hollow_depth_ratio_max", hollow_depth_ratio_max},
          {"ledge_spacing_min_m", ledge_spacing_min_m},
          {"ledge_spacing_max_m", ledge_spacing_max_m},
          {"ledge_rise_min_m", ledge_rise_min_m},
          {"ledge_rise_max_m", ledge_rise_max_m},
          {"ledge_down_fraction", ledge_down_fraction},
          {"ledge_width_min_m", ledge_width_min_m},
          {"ledge_width_max_m", ledge_width_max_m},
          {"first_ledge_x_m", first_ledge_x_m}};
}

bool TerrainOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!KnownKind(kind)) return fail("terrain.kind '" + kind + "' is not one of " + kKinds);
  if (!(x_max_m > x_min_m) || !Finite(x_min_m) || !Finite(x_max_m) || x_max_m - x_min_m > 5000)
    return fail("terrain.x_min_m < x_max_m, at most 5000 m apart, expected");
  if (!(y_half_width_m > 0 && y_half_width_m <= 50)) return fail("terrain.y_half_width_m must be in (0, 50] m");
  if (!(rock_density_per_m2 >= 0 && rock_density_per_m2 <= 50) ||
      !(sparse_rock_density_per_m2 >= 0 && sparse_rock_density_per_m2 <= 50))
    return fail("terrain rock densities must be in [0, 50] per m^2");
  if (!(rock_radius_min_m >= 0.01 && rock_radius_max_m >= rock_radius_min_m && rock_radius_max_m <= 5))
    return fail("terrain.rock_radius_min_m <= rock_radius_max_m, in [0.01, 5] m, expected");
  if (!(rock_aspect_min > 0 && rock_aspect_min <= 1)) return fail("terrain.rock_aspect_min must be in (0, 1]");
  if (!(rock_height_ratio_min > 0 && rock_height_ratio_max >= rock_height_ratio_min &&
        rock_height_ratio_max <= 2))
    return fail("terrain.rock_height_ratio_min <= rock_height_ratio_max, in (0, 2], expected");
  if (!(rock_height_min_m > 0 && rock_height_max_m >= rock_height_min_m && rock_height_max_m <= 2))
    return fail("terrain.rock_height_min_m <= rock_height_max_m, in (0, 2] m, expected");
  if (!(spline_spacing_m >= 0.1 && spline_spacing_m <= 100)) return fail("terrain.spline_spacing_m must be in [0.1, 100] m");
  if (!(spline_amplitude_m >= 0 && spline_amplitude_m <= 1)) return fail("terrain.spline_amplitude_m must be in [0, 1] m");
  if (((x_max_m - x_min_m) / spline_spacing_m + 6) * (2 * y_half_width_m / spline_spacing_m + 6) > 4e6)
    return fail("terrain: the spline lattice would exceed 4e6 control points (raise spline_spacing_m)");
  if (wave_count < 0 || wave_count > 16) return fail("terrain.wave_count must be in [0, 16]");
  if (!(wave_amplitude_min_m >= 0 && wave_amplitude_max_m >= wave_amplitude_min_m && wave_amplitude_max_m <= 1))
    return fail("terrain.wave_amplitude_min_m <= wave_amplitude_max_m, in [0, 1] m, expected");
  if (!(wave_length_min_m >= 0.1 && wave_length_max_m >= wave_length_min_m && wave_length_max_m <= 1000))
    return fail("terrain.wave_length_min_m <= wave_length_max_m, in [0.1, 1000] m, expected");
  if (!(std::abs(slope_deg) <= 45 && std::abs(cross_slope_deg) <= 45))
    return fail("terrain.slope_deg and cross_slope_deg must be within +-45 deg");
  if (!(step_rise_min_m >= 0 && step_rise_max_m >= step_rise_min_m && step_rise_max_m <= 1))
    return fail("terrain.step_rise_min_m <= step_rise_max_m, in [0, 1] m, expected");
  if (!(step_down_fraction >= 0 && step_down_fraction <= 1)) return fail("terrain.step_down_fraction must be in [0, 1]");
  if (!(step_width_min_m >= 0.002 && step_width_max_m >= step_width_min_m))
    return fail("terrain.step_width_min_m <= step_width_max_m, >= 0.002 m, expected");
  if (!(step_spacing_min_m >= 10 * step_width_max_m && step_spacing_max_m >= step_spacing_min_m &&
        step_spacing_max_m <= 100))
    return fail("terrain.step_spacing_min_m must be >= 10 step widths and <= step_spacing_max_m <= 100 m");
  if (!Finite(first_step_x_m)) return fail("terrain.first_step_x_m must be finite");
  if (!trail.Check(why)) return false;
  return true;
}

Json TerrainOptions::ToJson() const {
  Json j = {{"kind", kind},
          {"x_min_m", x_min_m},
          {"x_max_m", x_max_m},
          {"y_half_width_m", y_half_width_m},
          {"rock_density_per_m2", rock_density_per_m2},
          {"sparse_rock_density_per_m2", sparse_rock_density_per_m2},
          {"rock_radius_min_m", rock_radius_min_m},
          {"rock_radius_max_m", rock_radius_max_m},
          {"rock_aspect_min", rock_aspect_min},
          {"rock_height_ratio_min", rock_height_ratio_min},
          {"rock_height_ratio_max", rock_height_ratio_max},
          {"rock_height_min_m", rock_height_min_m},
          {"rock_height_max_m", rock_height_max_m},
          {"spline_spacing_m", spline_spacing_m},
          {"spline_amplitude_m", spline_amplitude_m},
          {"wave_count", wave_count},
          {"wave_amplitude_min_m", wave_amplitude_min_m},
          {"wave_amplitude_max_m", wave_amplitude_max_m},
          {"wave_length_min_m", wave_length_min_m},
          {"wave_length_max_m", wave_length_max_m},
          {"slope_deg", slope_deg},
          {"cross_slope_deg", cross_slope_deg},
          {"step_rise_min_m", step_rise_min_m},
          {"step_rise_max_m", step_rise_max_m},
          {"step_down_fraction", step_down_fraction},
          {"step_spacing_min_m", step_spacing_min_m},
          {"step_spacing_max_m", step_spacing_max_m},
          {"step_width_min_m", step_width_min_m},
          {"step_width_max_m", step_width_max_m},
          {"first_step_x_m", first_step_x_m}};
  j["trail"] = trail.ToJson();
  return j;
}

namespace {

// A random walk in [-max, max] (steps U[-change, change], reflected at the bounds) from U[-max, max].
std::vector<double> ReflectedWalk(size_t n, double max, double change, Rng* rng) {
  std::vector<double> v(n);
  double x = rng->Uniform(-max, max);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      x += rng->Uniform(-change, change);
      // Reflect (at most twice: |change| <= 40 deg may exceed 2 max only when max is tiny).
      for (int k = 0; k < 4 && std::abs(x) > max; ++k) x = x > max ? 2 * max - x : -2 * max - x;
      x = std::clamp(x, -max, max);
    }
    v[i] = x;
  }
  return v;
}

// Kind "trail" (README "Terrain model"), after the rolling ground: profile, ledges, stones, ridges.
void GenerateTrail(const TerrainOptions& o, Rng* rng, TerrainDefinition* d) {
  const TrailTerrainOptions& t = o.trail;
  const double deg = kPi / 180;
  // Profile controls from 2 spacings before the rock area to 2 beyond (the B-spline's support).
  TrailProfile& p = d->profile;
  p.spacing_m = t.profile_spacing_m;
  p.cross_reach_m = t.cross_reach_m;
  p.x0_m = o.x_min_m - 2 * p.spacing_m;
  const size_t n = static_cast<size_t>(std::ceil((o.x_max_m - o.x_min_m) / p.spacing_m)) + 5;
  const std::vector<double> grade = ReflectedWalk(n, t.grade_max_deg, t.grade_change_deg, rng);
  const std::vector<double> cross = ReflectedWalk(n, t.cross_slope_max_deg, t.cross_slope_change_deg, rng);
  p.heights_m.resize(n);
  p.cross_slopes.resize(n);
  // Heights accumulate the grades; the control nearest to x = 0 (the walk's start) is at 0.
  double z = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) z += p.spacing_m * std::tan(grade[i] * deg);
    p.heights_m[i] = z;
    p.cross_slopes[i] = std::tan(cross[i] * deg);
  }
  const long i0 = std::clamp(std::lround(-p.x0_m / p.spacing_m), 0L, static_cast<long>(n) - 1);
  const double z0 = p.heights_m[static_cast<size_t>(i0)];
  for (double& h : p.heights_m) h -= z0;

  for (double x = t.first_ledge_x_m; x < o.x_max_m;
       x += rng->Uniform(t.ledge_spacing_min_m, t.ledge_spacing_max_m)) {
    StepEdge s;
    s.x_m = x;
    s.rise_m = rng->Uniform(t.ledge_rise_min_m, t.ledge_rise_max_m);
    if (rng->Uniform() < t.ledge_down_fraction) s.rise_m = -s.rise_m;
    s.width_m = rng->Uniform(t.ledge_width_min_m, t.ledge_width_max_m);
    d->steps.push_back(s);
  }

  const double area = (o.x_max_m - o.x_min_m) * 2 * o.y_half_width_m;
  // Each dome: a uniform spot, the major semi-axis log-uniform in [min, max], minor / major
  // uniform in the aspect range, a uniform orientation, then its height; drawn in this order.
  auto dome = [&](double a_min, double a_max, double aspect_min, double aspect_max) {
    Rock r;
    r.x_m = rng->Uniform(o.x_min_m, o.x_max_m);
    r.y_m = rng->Uniform(-o.y_half_width_m, o.y_half_width_m);
    r.radius_major_m = a_min * std::pow(a_max / a_min, rng->Uniform());
    r.radius_minor_m = std::max(1e-3, r.radius_major_m * rng->Uniform(aspect_min, aspect_max));
    r.orientation_rad = rng->Uniform(0, kPi);
    return r;
  };
  auto count = [&](double density) { return static_cast<size_t>(std::llround(density * area)); };
  for (size_t i = 0, n = count(t.stone_density_per_m2); i < n; ++i) {
    Rock r = dome(t.stone_radius_min_m, t.stone_radius_max_m, t.stone_aspect_min, 1.0);
    r.height_m = std::clamp(r.radius_major_m * rng->Uniform(t.stone_height_ratio_min, t.stone_height_ratio_max),
                            t.stone_height_min_m, t.stone_height_max_m);
    d->rocks.push_back(r);
  }
  for (size_t i = 0, n = count(t.ridge_density_per_m2); i < n; ++i) {
    Rock r = dome(t.ridge_radius_min_m, t.ridge_radius_max_m, t.ridge_aspect_min, t.ridge_aspect_max);
    r.height_m = std::clamp(r.radius_minor_m * rng->Uniform(t.ridge_height_ratio_min, t.ridge_height_ratio_max),
                            t.stone_height_min_m, t.stone_height_max_m);
    d->rocks.push_back(r);
  }
  for (size_t i = 0, n = count(t.hollow_density_per_m2); i < n; ++i) {
    Rock r = dome(t.hollow_radius_min_m, t.hollow_radius_max_m, t.hollow_aspect_min, t.hollow_aspect_max);
    r.height_m = -r.radius_minor_m * rng->Uniform(t.hollow_depth_ratio_min, t.hollow_depth_ratio_max);
    d->rocks.push_back(r);
  }
}

}  // namespace

TerrainDefinition GenerateTerrain(const TerrainOptions& o, uint64_t seed) {
  std::string why;
  if (!o.Check(&why)) throw Error(why);
  Rng rng(seed, kTerrainStream);
  TerrainDefinition d;
  d.kind = o.kind;
  d.seed = seed;
  if (o.kind == "flat") return d;  // Exactly the plane z = 0: the noise-statistics reference.

  for (int i = 0; i < o.wave_count; ++i) {
    GroundWave w;
    w.amplitude_m = rng.Uniform(o.wave_amplitude_min_m, o.wave_amplitude_max_m);
    w.wavelength_m = o.wave_length_min_m * std::pow(o.wave_length_max_m / o.wave_length_min_m, rng.Uniform());
    w.direction_rad = rng.Uniform(0, 2 * kPi);
    w.phase_rad = rng.Uniform(0, 2 * kPi);
    d.waves.push_back(w);
  }
  if (o.spline_amplitude_m > 0) {
    GroundSpline& g = d.spline;
    g.spacing_m = o.spline_spacing_m;
    // Control points 2 spacings beyond the rock area on every side.
    g.x0_m = o.x_min_m - 2 * g.spacing_m;
    g.y0_m = -o.y_half_width_m - 2 * g.spacing_m;
    g.nx = static_cast<int>(std::ceil((o.x_max_m - o.x_min_m) / g.spacing_m)) + 5;
    g.ny = static_cast<int>(std::ceil(2 * o.y_half_width_m / g.spacing_m)) + 5;
    g.heights_m.resize(size_t(g.nx) * g.ny);
    for (double& c : g.heights_m) c = rng.Uniform(-o.spline_amplitude_m, o.spline_amplitude_m);
  }
  if (o.kind == "slope") {
    d.grade_x = std::tan(o.slope_deg * kPi / 180);
    d.grade_y = std::tan(o.cross_slope_deg * kPi / 180);
  }
  if (o.kind == "steps") {
    for (double x = o.first_step_x_m; x < o.x_max_m;
         x += rng.Uniform(o.step_spacing_min_m, o.step_spacing_max_m)) {
      StepEdge s;
      s.x_m = x;
      s.rise_m = rng.Uniform(o.step_rise_min_m, o.step_rise_max_m);
      if (rng.Uniform() < o.step_down_fraction) s.rise_m = -s.rise_m;
      s.width_m = rng.Uniform(o.step_width_min_m, o.step_width_max_m);
      d.steps.push_back(s);
    }
  }
  if (o.kind == "trail") {
    GenerateTrail(o, &rng, &d);
    return d;
  }
  const double density = o.kind == "rocks" ? o.rock_density_per_m2 : o.sparse_rock_density_per_m2;
  const double area = (o.x_max_m - o.x_min_m) * 2 * o.y_half_width_m;
  const size_t n = static_cast<size_t>(std::llround(density * area));
  for (size_t i = 0; i < n; ++i) {
    Rock r;
    r.x_m = rng.Uniform(o.x_min_m, o.x_max_m);
    r.y_m = rng.Uniform(-o.y_half_width_m, o.y_half_width_m);
    // Log-uniform radius: many small stones, few boulders.
    r.radius_major_m = o.rock_radius_min_m * std::pow(o.rock_radius_max_m / o.rock_radius_min_m, rng.Uniform());
    r.radius_minor_m = std::max(1e-3, r.radius_major_m * rng.Uniform(o.rock_aspect_min, 1.0));
    r.orientation_rad = rng.Uniform(0, kPi);
    r.height_m = std::clamp(r.radius_major_m * rng.Uniform(o.rock_height_ratio_min, o.rock_height_ratio_max),
                            o.rock_height_min_m, o.rock_height_max_m);
    d.rocks.push_back(r);
  }
  return d;
}

}  // namespace trailpatch
