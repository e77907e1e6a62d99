#include "trailpatch/sensor/organized_cloud.h"

#include <cmath>

namespace trailpatch {

void BackProject(const DepthImage& depth, const Intrinsics& k, OrganizedCloud* out) {
  out->width = depth.width;
  out->height = depth.height;
  out->points.resize(depth.size());
  const PixelBackProjector project(k);
  for (int v = 0; v < depth.height; ++v) {
    const float* row = &depth.data[size_t(v) * depth.width];
    Eigen::Vector3f* dst = &out->points[size_t(v) * depth.width];
    const float yv = project.RowFactor(v);
    for (int u = 0; u < depth.width; ++u) dst[u] = project.Point(u, yv, row[u]);
  }
}

OrganizedCloud BackProject(const DepthImage& depth, const Intrinsics& k) {
  OrganizedCloud c;
  BackProject(depth, k, &c);
  return c;
}

DepthImage RawToMetres(const RawDepthImage& raw, double depth_scale_m) {
  DepthImage d(raw.width, raw.height);
  const float s = static_cast<float>(depth_scale_m);
  for (size_t i = 0; i < raw.size(); ++i)
    d.data[i] = raw.data[i] == 0 ? kInvalidDepth : static_cast<float>(raw.data[i]) * s;
  return d;
}

}  // namespace trailpatch
