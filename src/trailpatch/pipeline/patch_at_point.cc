#include "trailpatch/pipeline/patch_at_point.h"

#include "trailpatch/geometry/angles.h"

namespace trailpatch {

PatchAtPointOptions StageFourOptions(const PipelineOptions& o) {
  PatchAtPointOptions s;
  s.neighbourhood = o.neighbourhood;
  s.neighbourhood.seed = o.seed;
  s.smoothing_px = o.patch_smoothing_px;
  s.fit = o.fit;
  s.validation = o.validation;
  return s;
}

PointPatch PatchAtPoint(const DepthImage& depth, const Intrinsics& intrinsics,
                        const Eigen::Vector3f& centre, const Eigen::Vector3d& anchor,
                        const Eigen::Vector3d& gravity_in_cam, uint64_t stream,
                        const PatchAtPointOptions& options, std::vector<Eigen::Vector3d>* scratch) {
  PointPatch out;
  // Step 11.
  const Neighbourhood nb = FindNeighbourhood(depth, intrinsics, centre, stream,
                                             options.neighbourhood, options.smoothing_px);
  out.neighbourhood_points = static_cast<int>(nb.points.size());
  std::vector<Eigen::Vector3d> local;
  std::vector<Eigen::Vector3d>& pts = scratch ? *scratch : local;
  pts.resize(nb.points.size());
  for (size_t i = 0; i < pts.size(); ++i) pts[i] = nb.points[i].cast<double>();
  // Steps 12-15.
  out.fit = FitAndValidatePatch(pts.data(), pts.size(), options.fit, options.validation, nullptr,
                                &anchor);
  out.has_patch = FitHasPatch(out.fit.status);
  if (out.has_patch && gravity_in_cam.allFinite()) {
    out.has_patch_dong = true;
    out.patch_dong_deg = AngleDeg(out.fit.patch.Normal(), -gravity_in_cam);
  }
  return out;
}

}  // namespace trailpatch
