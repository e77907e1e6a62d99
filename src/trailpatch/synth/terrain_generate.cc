// Drawing a terrain from TerrainOptions (README "Terrain model"), and the options' checks.
#include <algorithm>
#include <cmath>
#include <vector>

#include "trailpatch/synth/terrain.h"
#include "trailpatch/synth/terrain_internal.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

using synth_internal::Finite;
using synth_internal::KnownKind;
using synth_internal::kKinds;

// Rng stream of the terrain draw (frames use streams 0..N-1).
constexpr uint64_t kTerrainStream = 0x7465727261696eull;  // "terrain"

}  // namespace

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
  ThrowIfInvalid(o, "");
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
