#include "trailpatch/synth/footsteps.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "trailpatch/util/error.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint64_t kFootstepStream = 0x666f6f74ull;    // "foot"
constexpr uint64_t kSubjectStream = 0x7375626aull << 32;  // "subj"
constexpr int kMaxSubjects = 100, kMaxPasses = 100, kMaxWalkers = 1000;

// Subject s's preferences and pass phases.
uint64_t SubjectStream(int subject) { return kSubjectStream + static_cast<uint64_t>(subject); }

// Walker (s, p)'s stream: (1, 1) keeps the single walker's kFootstepStream; s, p <= 1024 never
// collide with each other, with the frames' streams 0..N-1 or with the other synth streams.
uint64_t WalkerStream(int subject, int pass) {
  return kFootstepStream + (static_cast<uint64_t>(subject - 1) << 42) + (static_cast<uint64_t>(pass - 1) << 32);
}

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

const char* FootSideName(FootSide foot) { return foot == FootSide::kLeft ? "left" : "right"; }

bool FootstepOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (subjects < 1 || subjects > kMaxSubjects)
    return fail("footsteps.subjects must be in [1, " + std::to_string(kMaxSubjects) + "], got " + std::to_string(subjects));
  if (passes < 1 || passes > kMaxPasses)
    return fail("footsteps.passes must be in [1, " + std::to_string(kMaxPasses) + "], got " + std::to_string(passes));
  if (subjects * passes > kMaxWalkers)
    return fail("footsteps: subjects x passes must be <= " + std::to_string(kMaxWalkers) + ", got " +
                std::to_string(subjects * passes));
  if (!InRange(step_length_min_m, 0.05, 5) || !InRange(step_length_max_m, step_length_min_m, 5))
    return fail("footsteps.step_length_min_m <= step_length_max_m, in [0.05, 5] m, expected");
  if (!InRange(lateral_offset_m, 0, 2) || !InRange(lateral_jitter_m, 0, 1))
    return fail("footsteps.lateral_offset_m in [0, 2] m and lateral_jitter_m in [0, 1] m expected");
  if (!InRange(subject_step_spread_m, 0, 1) || step_length_min_m - subject_step_spread_m < 0.05)
    return fail("footsteps.subject_step_spread_m in [0, step_length_min_m - 0.05] m expected");
  if (!InRange(subject_lateral_spread_m, 0, lateral_offset_m))
    return fail("footsteps.subject_lateral_spread_m in [0, lateral_offset_m] m expected");
  if (!InRange(search_radius_m, 0, 1)) return fail("footsteps.search_radius_m must be in [0, 1] m");
  if (!InRange(search_spacing_m, 1e-3, 1)) return fail("footsteps.search_spacing_m must be in [0.001, 1] m");
  if (search_radius_m / search_spacing_m > 200) return fail("footsteps: search_radius_m / search_spacing_m must be <= 200");
  if (!InRange(max_slope_deg, 0.01, 90) || !InRange(max_abs_curvature_per_m, 1e-3, 1e4) ||
      !InRange(max_roughness_m, 1e-6, 1))
    return fail("footsteps.max_slope_deg, max_abs_curvature_per_m and max_roughness_m must be positive");
  if (!InRange(foot_radius_m, 0.005, 0.5)) return fail("footsteps.foot_radius_m must be in [0.005, 0.5] m");
  if (!InRange(first_ahead_m, -100, 100) || !InRange(last_beyond_m, -100, 100))
    return fail("footsteps.first_ahead_m and last_beyond_m must be within +-100 m");
  if (!InRange(min_ahead_m, 0, 20) || !InRange(max_ahead_m, min_ahead_m, 20) ||
      !InRange(fixation_distance_m, 0, 20))
    return fail("footsteps: 0 <= min_ahead_m <= max_ahead_m <= 20 m and fixation_distance_m in [0, 20] m expected");
  if (!InRange(visibility_tolerance_m, 1e-6, 1)) return fail("footsteps.visibility_tolerance_m must be in [1e-6, 1] m");
  if (border_px < 0 || border_px > 100) return fail("footsteps.border_px must be in [0, 100]");
  if (!InRange(duplicate_radius_px, 0, 100)) return fail("footsteps.duplicate_radius_px must be in [0, 100] px");
  return true;
}

Json FootstepOptions::ToJson() const {
  return {{"subjects", subjects},
          {"passes", passes},
          {"subject_step_spread_m", subject_step_spread_m},
          {"subject_lateral_spread_m", subject_lateral_spread_m},
          {"step_length_min_m", step_length_min_m},
          {"step_length_max_m", step_length_max_m},
          {"lateral_offset_m", lateral_offset_m},
          {"lateral_jitter_m", lateral_jitter_m},
          {"search_radius_m", search_radius_m},
          {"search_spacing_m", search_spacing_m},
          {"max_slope_deg", max_slope_deg},
          {"max_abs_curvature_per_m", max_abs_curvature_per_m},
          {"foot_radius_m", foot_radius_m},
          {"max_roughness_m", max_roughness_m},
          {"first_ahead_m", first_ahead_m},
          {"last_beyond_m", last_beyond_m},
          {"fixation_distance_m", fixation_distance_m},
          {"min_ahead_m", min_ahead_m},
          {"max_ahead_m", max_ahead_m},
          {"visibility_tolerance_m", visibility_tolerance_m},
          {"border_px", border_px},
          {"duplicate_radius_px", duplicate_radius_px}};
}

double FootRoughness(const Terrain& terrain, double x, double y, double r) {
  const TerrainPoint c = terrain.Evaluate(x, y, false);
  double worst = 0;
  for (int ring = 1; ring <= 2; ++ring) {
    const double rr = r / ring;
    for (int k = 0; k < 8; ++k) {
      const double a = (k + 0.5 * (ring - 1)) * kPi / 4;
      const double dx = rr * std::cos(a), dy = rr * std::sin(a);
      const double plane = c.height_m + c.gradient.x() * dx + c.gradient.y() * dy;
      worst = std::max(worst, std::abs(terrain.Height(x + dx, y + dy) - plane));
    }
  }
  return worst;
}

std::vector<Walker> PlanWalkers(const FootstepOptions& o, uint64_t seed) {
  std::string why;
  if (!o.Check(&why)) throw Error(why);
  std::vector<Walker> walkers;
  for (int s = 1; s <= o.subjects; ++s) {
    Walker w;
    w.subject = s;
    w.step_length_min_m = o.step_length_min_m;
    w.step_length_max_m = o.step_length_max_m;
    w.lateral_offset_m = o.lateral_offset_m;
    Rng rng(seed, SubjectStream(s));
    if (s > 1) {  // Subject 1 walks with the nominal preferences.
      const double d = rng.Uniform(-o.subject_step_spread_m, o.subject_step_spread_m);
      w.step_length_min_m += d;
      w.step_length_max_m += d;
      w.lateral_offset_m += rng.Uniform(-o.subject_lateral_spread_m, o.subject_lateral_spread_m);
    }
    for (int p = 1; p <= o.passes; ++p) {
      w.pass = p;
      w.stream = WalkerStream(s, p);
      // The reference walker (1, 1) starts in phase 0 (no draw), as the single walker did.
      w.phase_m = s == 1 && p == 1 ? 0.0 : rng.Uniform(0, 0.5 * (w.step_length_min_m + w.step_length_max_m));
      walkers.push_back(w);
    }
  }
  return walkers;
}

std::vector<Foothold> SimulateWalker(const Terrain& terrain, const FootstepOptions& o, const Walker& w,
                                     double x_start, double x_end, uint64_t seed) {
  std::string why;
  if (!o.Check(&why)) throw Error(why);
  if (!(w.step_length_min_m >= 0.05 && w.step_length_max_m >= w.step_length_min_m && w.lateral_offset_m >= 0 &&
        w.phase_m >= 0))
    throw Error("footsteps: walker " + std::to_string(w.subject) + "/" + std::to_string(w.pass) +
                ": step lengths >= 0.05 m, lateral offset and phase >= 0 expected");
  Rng rng(seed, w.stream);
  std::vector<Foothold> out;
  const int reach = static_cast<int>(std::floor(o.search_radius_m / o.search_spacing_m + 1e-9));
  double prev_x = x_start + o.first_ahead_m + w.phase_m;
  for (int step = 0;; ++step) {
    Foothold f;
    f.subject = w.subject;
    f.pass = w.pass;
    f.step = step;
    f.foot = step % 2 == 0 ? FootSide::kLeft : FootSide::kRight;
    f.step_length_m = rng.Uniform(w.step_length_min_m, w.step_length_max_m);
    const double side = f.foot == FootSide::kLeft ? 1.0 : -1.0;
    f.nominal = Eigen::Vector2d(prev_x + f.step_length_m,
                                side * (w.lateral_offset_m + rng.Uniform(-o.lateral_jitter_m, o.lateral_jitter_m)));
    if (f.nominal.x() > x_end + o.last_beyond_m) break;
    double best_cost = std::numeric_limits<double>::infinity();
    bool best_ok = false;
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const double dx = i * o.search_spacing_m, dy = j * o.search_spacing_m;
        const double dist = std::hypot(dx, dy);
        if (dist > o.search_radius_m + 1e-12) continue;
        const double x = f.nominal.x() + dx, y = f.nominal.y() + dy;
        const SurfaceTruth t = terrain.Truth(x, y);
        const double kabs = std::max(std::abs(t.kmin), std::abs(t.kmax));
        const double rough = FootRoughness(terrain, x, y, o.foot_radius_m);
        const bool ok = t.slope_deg <= o.max_slope_deg && kabs <= o.max_abs_curvature_per_m &&
                        rough <= o.max_roughness_m;
        const double cost = 0.5 * dist / std::max(o.search_radius_m, 1e-9) + t.slope_deg / o.max_slope_deg +
                            kabs / o.max_abs_curvature_per_m + rough / o.max_roughness_m;
        // A flat-enough spot always beats one that is not; then the lower cost (first wins ties).
        if ((ok && !best_ok) || (ok == best_ok && cost < best_cost)) {
          best_ok = ok;
          best_cost = cost;
          f.truth = t;
          f.roughness_m = rough;
        }
      }
    f.flat_enough = best_ok;
    prev_x = f.truth.point.x();
    out.push_back(f);
  }
  return out;
}

std::vector<Foothold> SimulateFootholds(const Terrain& terrain, const FootstepOptions& o, double x_start,
                                        double x_end, uint64_t seed, int threads) {
  const std::vector<Walker> walkers = PlanWalkers(o, seed);
  std::vector<std::vector<Foothold>> per_walker(walkers.size());
  ParallelFor(walkers.size(), threads, [&](size_t i) {
    per_walker[i] = SimulateWalker(terrain, o, walkers[i], x_start, x_end, seed);
  });
  std::vector<Foothold> out;
  for (auto& f : per_walker) out.insert(out.end(), f.begin(), f.end());
  return out;
}

std::vector<FootstepView> CandidateViews(const Eigen::Vector3d& p,
                                         const std::vector<Eigen::Isometry3d>& world_from_cam,
                                         const Intrinsics& k, const FootstepOptions& o) {
  std::vector<FootstepView> views;
  for (size_t i = 0; i < world_from_cam.size(); ++i) {
    const Eigen::Vector3d c = world_from_cam[i].translation();
    const double ahead = std::hypot(p.x() - c.x(), p.y() - c.y());
    if (p.x() <= c.x() || ahead < o.min_ahead_m || ahead > o.max_ahead_m) continue;
    const Eigen::Vector3d q = world_from_cam[i].inverse() * p;
    double u, v;
    if (!k.Project(q, &u, &v)) continue;
    if (u < o.border_px || v < o.border_px || u > k.width - 1 - o.border_px || v > k.height - 1 - o.border_px)
      continue;
    views.push_back({i, u, v, q.z(), ahead});
  }
  std::stable_sort(views.begin(), views.end(), [&](const FootstepView& a, const FootstepView& b) {
    return std::abs(a.ahead_m - o.fixation_distance_m) < std::abs(b.ahead_m - o.fixation_distance_m);
  });
  return views;
}

std::vector<int> ChooseAnnotationViews(const std::vector<std::vector<FootstepView>>& views, double radius_px,
                                       size_t* moved, size_t* left_out) {
  std::vector<int> chosen(views.size(), -1);
  std::unordered_map<size_t, std::vector<Eigen::Vector2d>> taken;  // frame -> annotated pixels
  size_t n_moved = 0, n_left_out = 0;
  for (size_t k = 0; k < views.size(); ++k) {
    for (size_t j = 0; j < views[k].size(); ++j) {
      const Eigen::Vector2d px(views[k][j].u, views[k][j].v);
      std::vector<Eigen::Vector2d>& in_frame = taken[views[k][j].frame];
      if (std::any_of(in_frame.begin(), in_frame.end(),
                      [&](const Eigen::Vector2d& q) { return (q - px).norm() <= radius_px; }))
        continue;
      in_frame.push_back(px);
      chosen[k] = static_cast<int>(j);
      break;
    }
    if (chosen[k] > 0) ++n_moved;
    if (chosen[k] < 0 && !views[k].empty()) ++n_left_out;
  }
  if (moved) *moved = n_moved;
  if (left_out) *left_out = n_left_out;
  return chosen;
}

bool PointUnoccluded(const Terrain& terrain, const Eigen::Isometry3d& world_from_cam,
                     const Eigen::Vector3d& p, double tol) {
  const Eigen::Vector3d o = world_from_cam.translation();
  const double dist = (p - o).norm();
  if (!(dist > 0)) return false;
  const Eigen::Vector3d d = (p - o) / dist;
  double t;
  if (!terrain.IntersectRay(o, d, 0.0, dist + tol + 0.01, &t)) return false;
  return t >= dist - tol;
}

}  // namespace trailpatch
