// `trailpatch accuracy`: patches of `auto` (P.json) and `human` (H.json) against the analytic
// truth of a `trailpatch synth` recording (issue 13: "how wrong is a patch on a rock?").
//
// Frames: a patch's centre c and normal n are in the camera frame of its frame; the truth pose
// world_from_cam (truth/poses.csv) maps them to the world, where the terrain z = h(x, y) lives.
//
// Reference point r and what is measured there (every angle by atan2(|a x b|, a . b), exact to
// ~1e-16 rad also for nearly parallel vectors, where acos(a . b) loses half the digits):
//   auto  (status "valid" only: what the pipeline outputs). r = the foot of the perpendicular
//         from c to the surface: Newton on F(x, y) = |(x, y, h(x, y)) - c|^2 / 2 from c's (x, y)
//         (full Hessian I + grad h grad h^T + (h - c_z) Hess h; Gauss-Newton when that is not
//         positive definite) until a step is below `foot_tolerance_m`. For a centre on the
//         surface r is the centre's (x, y); for one d off it, r differs from the point below c
//         by ~ d sin(slope) horizontally, and r is the point whose normal and curvature the
//         patch should have. vertex_mm = |c - r| (exact point-to-surface distance, not the
//         first-order |c_z - h| n_z).
//   human (every footstep patch with a fit: valid or rejected by validation, steps 13-15).
//         r = the first hit of the annotated pixel's ray from the true camera pose
//         (Terrain::IntersectRay; pixel centres at integer (u, v), the recording's intrinsics).
//         vertex_mm = |c - r| (distance of the vertex to that point: the fit centres the patch
//         on its neighbourhood's centroid line, which a one-sided neighbourhood moves along the
//         surface); surface_mm = |c - foot of the perpendicular from c| as for auto (how far the
//         vertex is off the surface).
// At r, with SurfaceTruth t = Terrain::Truth(r_x, r_y):
//   normal_deg = angle(R n, t.normal); kmin_abs = |kmin - t.kmin|, kmax_abs = |kmax - t.kmax|
//   [1/m]; surface_mm = the vertex's distance from the surface (auto: = vertex_mm); dong_deg = |patch DoNG - t.slope_deg| with the patch DoNG as the file has it
//   (auto "patch_dong_deg", human "dong_deg": the fitted normal against the recording's -g, so
//   the IMU's gravity error is part of it).
// Classes from the truth's principal curvatures at r (paper sign: convex negative), tau > 0:
//   ground   |kmin| <= tau and |kmax| <= tau       rock_top  kmax < -tau (convex both ways)
//   ridge    kmin < -tau and |kmax| <= tau         gap       kmax > tau and kmin >= -tau
//   saddle   kmin < -tau and kmax > tau
// (a partition: every kmin <= kmax falls in exactly one). Per class and for "all": n, and the
// median, p90 and max of every error; quantiles by linear interpolation (stats Quantile, type 7).
// A patch whose truth cannot be found (ray without a hit, Newton not converged) is skipped,
// counted and listed with the reason, never silently dropped.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

struct AccuracyOptions {
  double tau_per_m = 2.0;           // [1/m] Curvature threshold of the classes (> 0).
  int foot_max_iterations = 50;     // Newton steps for the foot of the perpendicular (>= 1).
  double foot_tolerance_m = 1e-13;  // [m] Newton stops when a step is shorter (> 0).
  double ray_max_range_m = 20.0;    // [m] Human: the ray is searched over (0, range] (> 0).
  double ray_tolerance_m = 1e-10;   // [m] Human: IntersectRay's height tolerance (> 0).

  bool Check(std::string* why = nullptr) const;
  Json ToJson() const;
};

enum class TerrainClass { kGround, kRockTop, kRidge, kGap, kSaddle };
constexpr int kTerrainClasses = 5;
const char* TerrainClassName(TerrainClass c);  // ground, rock_top, ridge, gap, saddle
TerrainClass ClassifyCurvature(double kmin, double kmax, double tau_per_m);

enum class AccuracyMetric { kNormalDeg, kDongDeg, kKminAbs, kKmaxAbs, kVertexMm, kSurfaceMm };
constexpr int kAccuracyMetrics = 6;
// normal_deg, dong_deg, kmin_abs, kmax_abs, vertex_mm, surface_mm
const char* AccuracyMetricKey(AccuracyMetric m);

// One evaluated patch.
struct PatchAccuracy {
  long frame = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // [px] Seed (auto) / annotated pixel (human).
  long footstep_id = 0;                             // Human only (0 for auto).
  bool valid = true;                                // Status "valid" (auto: always).
  SurfaceTruth truth;                               // At the reference point r.
  TerrainClass terrain_class = TerrainClass::kGround;
  std::array<double, kAccuracyMetrics> error{};     // Indexed by AccuracyMetric.
  // (c - foot) . (true normal at the foot) [mm]: > 0 above the surface, |.| = surface_mm.
  double signed_surface_mm = 0;
};

struct SkippedPatch {
  long frame = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  long footstep_id = 0;
  std::string reason;
};

struct ErrorStats {
  double median = 0, p90 = 0, max = 0;
};
struct ClassAccuracy {
  size_t n = 0;        // Patches in the class.
  size_t n_valid = 0;  // Of them with status "valid" (human; auto: = n).
  std::array<ErrorStats, kAccuracyMetrics> metrics{};  // Meaningless when n = 0.
};

struct AccuracyReport {
  std::string kind;                    // "auto" or "human".
  std::string file;                    // The patch file.
  std::vector<PatchAccuracy> patches;  // In file order.
  std::vector<SkippedPatch> skipped;
  // Auto: patches not "valid" (rejected or fit_failed); human: the file's "failed" footsteps
  // plus any fit_failed patch. Not evaluated, by definition.
  size_t not_evaluated = 0;
  // Indexed by TerrainClass, then "all" at kTerrainClasses. Filled by Summarize().
  std::array<ClassAccuracy, kTerrainClasses + 1> classes{};

  void Summarize();
  Json ToJson() const;
  // "| class | n | normal [deg] | ... |" with median / p90 cells.
  std::string Markdown() const;
};

// The truth a patch is measured against (exposed for tests and other evaluations).
// Foot of the perpendicular from `p` (world) to the terrain: false when Newton did not converge.
bool FootOfPerpendicular(const Terrain& terrain, const Eigen::Vector3d& p,
                         const AccuracyOptions& options, Eigen::Vector3d* foot);
// First hit of pixel (u, v)'s ray from the camera at world_from_cam; false when there is none.
bool PixelRayHit(const Terrain& terrain, const Eigen::Isometry3d& world_from_cam,
                 const Intrinsics& intrinsics, const Eigen::Vector2d& pixel,
                 const AccuracyOptions& options, Eigen::Vector3d* hit);

// Evaluate a parsed P.json / H.json. Throws Error naming `file` and the field for a malformed
// file or a patch frame outside the truth's poses.
AccuracyReport EvaluateAutoAccuracy(const Json& automatic, const std::string& file,
                                    const SynthTruth& truth, const AccuracyOptions& options);
AccuracyReport EvaluateHumanAccuracy(const Json& human, const std::string& file,
                                     const SynthTruth& truth, const Intrinsics& intrinsics,
                                     const AccuracyOptions& options);

// The whole command: reads the recording (intrinsics, content hash) and its truth/, the given
// files (each must name this recording's content hash in input.content_hash), evaluates them.
struct AccuracyResult {
  AccuracyOptions options;
  std::string recording, content_hash;
  std::optional<AccuracyReport> automatic, human;
  std::string auto_hash, human_hash;  // File content hashes of the inputs.

  // {"tool": "trailpatch accuracy", "version", "input", "options", "auto", "human"}; see README.
  Json ToJson(const std::string& version) const;
  std::string Markdown() const;
};
// Empty paths are left out; at least one is required. Throws Error on bad input.
AccuracyResult RunAccuracy(const std::string& recording_dir, const std::string& auto_path,
                           const std::string& human_path, const AccuracyOptions& options);

}  // namespace trailpatch
