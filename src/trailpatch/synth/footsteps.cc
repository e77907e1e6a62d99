#include "trailpatch/synth/footsteps.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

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

bool TrailWalkerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "footsteps.trail_walker." + m;
    return false;
  };
  if (!InRange(search_radius_m, 0, 1)) return fail("search_radius_m must be in [0, 1] m");
  if (!InRange(search_spacing_m, 1e-3, 1)) return fail("search_spacing_m must be in [0.001, 1] m");
  if (search_radius_m / search_spacing_m > 200) return fail("search_radius_m / search_spacing_m must be <= 200");
  if (!InRange(feel_radius_m, 0.01, 0.5)) return fail("feel_radius_m must be in [0.01, 0.5] m");
  if (!InRange(max_slope_deg, 0.01, 90)) return fail("max_slope_deg must be in (0, 90] deg");
  if (!InRange(max_convex_per_m, 1e-3, 1e4)) return fail("max_convex_per_m must be in [0.001, 1e4] 1/m");
  if (!InRange(max_irregularity_deg, 0.01, 90)) return fail("max_irregularity_deg must be in (0, 90] deg");
  for (const auto& [name, w] : {std::pair{"distance_weight", distance_weight}, std::pair{"slope_weight", slope_weight},
                                std::pair{"irregularity_weight", irregularity_weight},
                                std::pair{"convex_weight", convex_weight}})
    if (!InRange(w, 0, 100)) return fail(std::string(name) + " must be in [0, 100]");
  if (!InRange(concave_weight, -100, 100)) return fail("concave_weight must be in [-100, 100]");
  if (!InRange(care_min, 0, 1)) return fail("care_min must be in [0, 1]");
  return true;
}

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
  return trail_walker.Check(why);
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

namespace {

// The 17-sample least-squares quadric of FeelFoot, its pseudo-inverse computed once per radius.
class FootFeeler {
 public:
  explicit FootFeeler(double radius) {
    Eigen::Matrix<double, kSamples, 6> A;
    for (int k = 0; k < kSamples; ++k) {
      const int ring = k == 0 ? 0 : (k - 1) / 8 + 1;  // 0: the spot, 1: outer, 2: inner circle.
      const double r = ring == 0 ? 0.0 : ring == 1 ? radius : 0.5 * radius;
      const double a = ((k - 1) % 8 + (ring == 2 ? 0.5 : 0.0)) * kPi / 4;
      dx_[k] = ring == 0 ? 0.0 : r * std::cos(a);
      dy_[k] = ring == 0 ? 0.0 : r * std::sin(a);
      A.row(k) << 1, dx_[k], dy_[k], 0.5 * dx_[k] * dx_[k], dx_[k] * dy_[k], 0.5 * dy_[k] * dy_[k];
      // Plane through one circle: g = sum h_k d_k / (4 r^2) (sum d_k d_k^T = 4 r^2 I, sum d_k = 0).
      if (ring > 0) ring_weight_[k] = 1.0 / (4 * r * r);
    }
    pinv_ = (A.transpose() * A).ldlt().solve(A.transpose());
    design_ = A;
  }

  FootFeel Feel(const Terrain& t, double x, double y) const {
    Eigen::Matrix<double, kSamples, 1> h;
    Eigen::Vector2d g_ring[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
    for (int k = 0; k < kSamples; ++k) {
      h[k] = t.Height(x + dx_[k], y + dy_[k]);
      if (k > 0) g_ring[(k - 1) / 8] += ring_weight_[k] * h[k] * Eigen::Vector2d(dx_[k], dy_[k]);
    }
    const Eigen::Matrix<double, 6, 1> q = pinv_ * h;
    FootFeel f;
    f.bumpiness_m = std::sqrt((design_ * q - h).squaredNorm() / kSamples);
    const Eigen::Vector2d g(q[1], q[2]);
    Eigen::Matrix2d H;
    H << q[3], q[4], q[4], q[5];
    PrincipalCurvatures(g, H, &f.kmin, &f.kmax);
    f.slope_deg = std::atan(g.norm()) * 180 / kPi;
    const Eigen::Vector3d n0 = Eigen::Vector3d(-g_ring[0].x(), -g_ring[0].y(), 1).normalized();
    const Eigen::Vector3d n1 = Eigen::Vector3d(-g_ring[1].x(), -g_ring[1].y(), 1).normalized();
    f.irregularity_deg = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) * 180 / kPi;
    return f;
  }

 private:
  static constexpr int kSamples = 17;
  double dx_[kSamples], dy_[kSamples], ring_weight_[kSamples] = {};
  Eigen::Matrix<double, 6, kSamples> pinv_;
  Eigen::Matrix<double, kSamples, 6> design_;
};

}  // namespace

FootFeel FeelFoot(const Terrain& terrain, double x, double y, double radius_m) {
  return FootFeeler(radius_m).Feel(terrain, x, y);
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
  ThrowIfInvalid(o, "");
  if (!(w.step_length_min_m >= 0.05 && w.step_length_max_m >= w.step_length_min_m && w.lateral_offset_m >= 0 &&
        w.phase_m >= 0))
    throw Error("footsteps: walker " + std::to_string(w.subject) + "/" + std::to_string(w.pass) +
                ": step lengths >= 0.05 m, lateral offset and phase >= 0 expected");
  Rng rng(seed, w.stream);
  std::vector<Foothold> out;
  const bool trail = terrain.definition().kind == "trail";
  const TrailWalkerOptions& tw = o.trail_walker;
  const double radius = trail ? tw.search_radius_m : o.search_radius_m;
  const double spacing = trail ? tw.search_spacing_m : o.search_spacing_m;
  const int reach = static_cast<int>(std::floor(radius / spacing + 1e-9));
  std::optional<FootFeeler> feeler;
  if (trail) feeler.emplace(tw.feel_radius_m);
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
    // The rough-trail walker's care for this step (drawn after the plan: the flat-seeking
    // walker's stream is unchanged).
    const double care = trail ? rng.Uniform(tw.care_min, 1.0) : 1.0;
    double best_cost = std::numeric_limits<double>::infinity();
    bool best_ok = false;
    double best_x = f.nominal.x(), best_y = f.nominal.y();
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const double dx = i * spacing, dy = j * spacing;
        const double dist = std::hypot(dx, dy);
        if (dist > radius + 1e-12) continue;
        const double x = f.nominal.x() + dx, y = f.nominal.y() + dy;
        bool ok;
        double cost;
        if (trail) {
          const FootFeel feel = feeler->Feel(terrain, x, y);
          const double convex = std::max(0.0, -feel.kmin), concave = std::max(0.0, feel.kmax);
          ok = feel.slope_deg <= tw.max_slope_deg && convex <= tw.max_convex_per_m &&
               feel.irregularity_deg <= tw.max_irregularity_deg;
          cost = tw.distance_weight * dist / std::max(radius, 1e-9) +
                 care * (tw.slope_weight * feel.slope_deg / tw.max_slope_deg +
                         tw.irregularity_weight * feel.irregularity_deg / tw.max_irregularity_deg +
                         (tw.convex_weight * convex + tw.concave_weight * concave) / tw.max_convex_per_m);
        } else {
          const SurfaceTruth t = terrain.Truth(x, y);
          const double kabs = std::max(std::abs(t.kmin), std::abs(t.kmax));
          const double rough = FootRoughness(terrain, x, y, o.foot_radius_m);
          ok = t.slope_deg <= o.max_slope_deg && kabs <= o.max_abs_curvature_per_m && rough <= o.max_roughness_m;
          cost = 0.5 * dist / std::max(o.search_radius_m, 1e-9) + t.slope_deg / o.max_slope_deg +
                 kabs / o.max_abs_curvature_per_m + rough / o.max_roughness_m;
        }
        // An acceptable (flat-enough) spot always beats one that is not; then the lower cost
        // (first wins ties).
        if ((ok && !best_ok) || (ok == best_ok && cost < best_cost)) {
          best_ok = ok;
          best_cost = cost;
          best_x = x;
          best_y = y;
        }
      }
    // The truth, and the flat-seeking walker's roughness (truth/footsteps.csv), at the spot.
    f.truth = terrain.Truth(best_x, best_y);
    f.roughness_m = FootRoughness(terrain, best_x, best_y, o.foot_radius_m);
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
