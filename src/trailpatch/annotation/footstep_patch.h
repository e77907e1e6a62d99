// The patch at an annotated footstep (ICRA 2014 Sec. IV-A: "we fit patches (algorithm steps 11
// and 12) at these locations"), as the annotator's live preview shows it and as the human-patch
// statistics use it:
//   stage I   the frame is preprocessed once (bilateral filter, 2x2 median: saliency/preprocess.h)
//   step 11   neighbourhood of at most n_f = 50 points of the full-resolution cloud (`patch_cloud`:
//             the unfiltered depth by default, the filtered C for the paper profile) within
//             r = 0.10 m of the footstep's point, not across depth jumps (saliency/neighbourhood.h)
//             (default: each point its 5x5 discontinuity-preserving mean depth)
//   step 12   paraboloid fit, then steps 13-15 validation (patch/fit.h); with CenterMode::kRay
//             (the default) the vertex lies on the footstep pixel's viewing ray, so the patch is
//             centred where the foot is
//   DoNG      angle between the fitted patch's normal and -g (Table I, "man" rows)
//   DoN       angle between the two step-7 normals at the footstep's downsampled pixel
// plus the patch boundary projected into the image, for drawing.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "trailpatch/patch/fit.h"
#include "trailpatch/pipeline/options.h"
#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/saliency/normals.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/saliency/saliency.h"
#include "trailpatch/sensor/frame.h"

namespace trailpatch {

struct FootstepPatchOptions {
  // Stage I, steps 11-15 and the DoN windows: the pipeline's own options (accurate profile by
  // default), so a footstep's patch is made as auto makes a seed's (StageFourOptions).
  PipelineOptions pipeline;
  // [px] When the footstep's own pixel has no valid depth, the nearest valid pixel within this
  // distance is the neighbourhood's centre (a click a pixel off a rock's edge still fits).
  int max_seed_search_px = 3;
  int boundary_samples = 72;  // Points of the drawn boundary polyline.

  bool Check(std::string* why = nullptr) const;
};

// Stage I of one frame, reused for every footstep on it.
struct PreparedFrame {
  size_t frame_index = 0;
  Intrinsics intrinsics;
  Eigen::Vector3d gravity_in_cam = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool has_gravity = false;
  PreprocessedFrame pre;
  IntegralMoments down_moments;
  // The unfiltered depth (patch_cloud kRaw), else empty; PatchDepthOf() picks the depth stage IV
  // reads (C's is pre.depth_m).
  DepthImage raw_depth_m;
  const DepthImage& PatchDepthOf(PatchCloud c) const {
    return c == PatchCloud::kRaw ? raw_depth_m : pre.depth_m;
  }
};
PreparedFrame PrepareFrame(const Frame& frame, const FootstepPatchOptions& options);
// The same into *out, reusing its buffers (per-thread loops).
void PrepareFrame(const Frame& frame, const FootstepPatchOptions& options, PreparedFrame* out);

struct FootstepPatch {
  bool has_seed = false;  // A valid point was found at / near the pixel.
  Eigen::Vector2i seed_pixel = Eigen::Vector2i(-1, -1);  // [px] Full resolution.
  Eigen::Vector3f seed_point = Eigen::Vector3f::Zero();   // [m] Camera frame.
  PatchFit fit;           // status kTooFewPoints without a seed.
  int neighbourhood_points = 0;
  bool has_patch_dong = false;  // Gravity known and the fit produced a patch.
  double patch_dong_deg = 0.0;  // [deg] angle(patch normal, -g): the patch DoNG.
  bool has_don = false;
  double don_deg = 0.0;   // [deg] angle(N, N_s) at the downsampled pixel.
  // [px] The boundary on the surface, projected (closed polyline); empty without a patch.
  std::vector<Eigen::Vector2d> boundary_px;
  std::string note;       // Why there is no seed / no DoN, for the status line.

  bool valid() const { return fit.status == FitStatus::kOk; }
};

// Steps 11-15 + DoN / DoNG at full-resolution pixel `pixel` of a prepared frame. `stream` picks
// the neighbourhood's random stream (e.g. the footstep id) so the result is reproducible.
FootstepPatch FitFootstepPatch(const PreparedFrame& frame, const Eigen::Vector2d& pixel,
                               uint64_t stream, const FootstepPatchOptions& options);

}  // namespace trailpatch
