// The automatic salient-patch pipeline (paper Sec. III): from a depth frame and gravity to a
// sparse set of validated foot-sized patches, with every seed's fate recorded.
//   Stage I    steps 1-4   Preprocess(): bilateral filter (NaN stay NaN), 2x2 median downsample.
//   Stage II   steps 5-6   fixation point and the R-ball of seeds.
//   Stage III  steps 7-9   two-scale integral-image normals, DoN and DoNG tests.
//   Stage IV   steps 10-15 random subsample to n_s, neighbourhoods, fit, curvature / residual /
//                          coverage validation.
// ProcessFrame() is a pure function of (frame, options): randomness comes from
// Rng(options.seed, stream) with streams derived from the frame index and the seed's position,
// so the result does not depend on which thread ran it or in what order.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "trailpatch/patch/fit.h"
#include "trailpatch/pipeline/options.h"
#include "trailpatch/pipeline/patch_at_point.h"
#include "trailpatch/saliency/saliency.h"
#include "trailpatch/sensor/frame.h"

namespace trailpatch {

struct AutoPatch {
  size_t frame = 0;
  Eigen::Vector2f pixel = Eigen::Vector2f::Zero();  // [px] Seed, full resolution.
  Eigen::Vector3f seed_point = Eigen::Vector3f::Zero();  // [m] D's point of the seed.
  // Its status is the patch's (patch/status.h): "fit_status" in JSON, its verdict "status".
  PatchFit fit;
  // The saliency measures at the seed: what steps 8-9 tested, so every valid patch lies within
  // phi_d and phi_g by construction (the paper's footnote 10 for the "auto" rows of Table I).
  double seed_don_deg = 0;    // [deg] angle(N, N_s), step 8 ("don_deg" in P.json).
  double seed_dong_deg = 0;   // [deg] angle(N, -g), step 9: the seed DoNG ("dong_deg").
  double patch_dong_deg = 0;  // [deg] angle(fitted patch normal, -g): the patch DoNG; 0 when the fit failed.
  int neighbourhood_points = 0;
};

struct StageTimings {
  double stage1_ms = 0, stage2_3_ms = 0, stage4_ms = 0, total_ms = 0;
  // The first frame ProcessFrame ran on its thread: the per-thread buffers were allocated (and
  // their pages faulted in) during it, so its times are not the steady state.
  bool warmup = false;
};

struct FrameResult {
  size_t frame = 0;
  double timestamp_s = 0;
  bool processed = false;   // False when the frame has no gravity (nothing can be measured).
  std::string skip_reason;  // Why not processed.
  Eigen::Vector3d gravity_in_cam = Eigen::Vector3d::Zero();
  GravitySource gravity_source = GravitySource::kNone;
  Eigen::Vector3d fixation_point = Eigen::Vector3d::Zero();
  SaliencyCounts counts;     // Steps 6-9.
  int subsampled_out = 0;    // Step 10: seeds dropped by the random subsample.
  int no_neighbourhood = 0;  // Step 11: seeds with no valid full-resolution point near them.
  std::vector<AutoPatch> patches;  // Steps 11-15, in seed raster order.
  StageTimings timings;      // Wall clock; NOT part of the deterministic JSON.

  StatusCounts Counts() const;  // The patches by verdict.
};

// Throws Error for bad options. A frame without gravity comes back with processed = false.
FrameResult ProcessFrame(const Frame& frame, const PipelineOptions& options);

}  // namespace trailpatch
