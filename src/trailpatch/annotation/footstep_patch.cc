#include "trailpatch/annotation/footstep_patch.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/pipeline/patch_at_point.h"
#include "trailpatch/saliency/downsample.h"
#include "trailpatch/util/error.h"

namespace trailpatch {

bool FootstepPatchOptions::Check(std::string* why) const {
  if (!pipeline.Check(why)) return false;
  if (max_seed_search_px < 0 || max_seed_search_px > 50) {
    if (why) *why = "max_seed_search_px must be in [0, 50]";
    return false;
  }
  if (boundary_samples < 8 || boundary_samples > 10000) {
    if (why) *why = "boundary_samples must be in [8, 10000]";
    return false;
  }
  return true;
}

void PrepareFrame(const Frame& frame, const FootstepPatchOptions& options, PreparedFrame* p) {
  p->frame_index = frame.index;
  p->intrinsics = frame.intrinsics;
  p->has_gravity = frame.has_gravity() && frame.gravity_in_cam.allFinite();
  p->gravity_in_cam = p->has_gravity
                          ? Eigen::Vector3d(frame.gravity_in_cam.normalized())
                          : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Preprocess(frame.depth_m, frame.intrinsics, options.pipeline.preprocess, &p->pre);
  p->down_moments.Build(p->pre.down_cloud);
  if (options.pipeline.patch_cloud == PatchCloud::kRaw)
    p->raw_depth_m = frame.depth_m;
  else
    p->raw_depth_m = DepthImage();
}

PreparedFrame PrepareFrame(const Frame& frame, const FootstepPatchOptions& options) {
  PreparedFrame p;
  PrepareFrame(frame, options, &p);
  return p;
}

FootstepPatch FitFootstepPatch(const PreparedFrame& frame, const Eigen::Vector2d& pixel,
                               uint64_t stream, const FootstepPatchOptions& options) {
  FootstepPatch out;
  const DepthImage& depth = frame.PatchDepthOf(options.pipeline.patch_cloud);
  if (depth.width != frame.intrinsics.width || depth.height != frame.intrinsics.height)
    throw Error(std::string("footstep patch: the frame was prepared without the ") +
                PatchCloudName(options.pipeline.patch_cloud) + " depth");
  const int u0 = static_cast<int>(std::floor(pixel.x() + 0.5));  // Pixel centres at integers.
  const int v0 = static_cast<int>(std::floor(pixel.y() + 0.5));
  // The seed: the footstep's pixel of C, else the nearest valid pixel within the search radius
  // (ties broken in raster order, so the choice is deterministic).
  const int r = options.max_seed_search_px;
  int best_d2 = r * r + 1;
  for (int v = v0 - r; v <= v0 + r; ++v)
    for (int u = u0 - r; u <= u0 + r; ++u) {
      if (u < 0 || v < 0 || u >= depth.width || v >= depth.height) continue;
      const int d2 = (u - u0) * (u - u0) + (v - v0) * (v - v0);
      if (d2 >= best_d2 || !(std::isfinite(depth(u, v)) && depth(u, v) > 0.0f)) continue;
      best_d2 = d2;
      out.seed_pixel = Eigen::Vector2i(u, v);
    }
  if (out.seed_pixel.x() < 0) {
    out.note = "no valid depth within " + std::to_string(r) + " px of the pixel";
    return out;
  }
  out.has_seed = true;
  const PatchAtPointOptions stage4 = StageFourOptions(options.pipeline);
  out.seed_point = SmoothedPoint(depth, frame.intrinsics, out.seed_pixel.x(), out.seed_pixel.y(),
                                 stage4.smoothing_px, stage4.neighbourhood);

  // Steps 11-15 (pipeline/patch_at_point.h). The anchor (kRay): the footstep pixel's viewing ray
  // (not the seed pixel's, which may have moved to the nearest valid depth).
  const Intrinsics& in = frame.intrinsics;
  const Eigen::Vector3d anchor((pixel.x() - in.cx) / in.fx, (pixel.y() - in.cy) / in.fy, 1.0);
  PointPatch pp = PatchAtPoint(depth, in, out.seed_point, anchor, frame.gravity_in_cam, stream,
                               stage4);
  out.neighbourhood_points = pp.neighbourhood_points;
  out.fit = std::move(pp.fit);
  out.has_patch_dong = pp.has_patch_dong;
  out.patch_dong_deg = pp.patch_dong_deg;
  if (pp.has_patch) {
    for (const Eigen::Vector3d& p : PatchBoundary(out.fit.patch, options.boundary_samples)) {
      double pu = 0, pv = 0;
      if (frame.intrinsics.Project(p, &pu, &pv))
        out.boundary_px.emplace_back(pu, pv);
    }
  }

  // DoN at the downsampled pixel (step 8's measure), when gravity is known (the saliency
  // evaluation needs it for the fixation point).
  if (frame.has_gravity) {
    const int factor = options.pipeline.preprocess.downsample.factor;
    const Eigen::Vector2i d = DownsampledPixel(out.seed_pixel.x(), out.seed_pixel.y(), factor);
    const OrganizedCloud& down = frame.pre.down_cloud;
    if (d.x() < down.width && d.y() < down.height) {
      const Seed s = EvaluatePixel(down, frame.pre.down_intrinsics, frame.down_moments,
                                   frame.gravity_in_cam, d.x(), d.y(), options.pipeline.saliency);
      if (std::isfinite(s.don_deg)) {
        out.has_don = true;
        out.don_deg = s.don_deg;
      } else {
        out.note = std::string("no DoN: ") + ToString(s.fate);
      }
    }
  } else {
    out.note = "no gravity for this frame: DoN and DoNG unknown";
  }
  return out;
}

}  // namespace trailpatch
