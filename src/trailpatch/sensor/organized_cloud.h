// An organized point cloud: one 3D point per depth pixel, in the camera optical frame [m].
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch {

struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;  // Row-major; all-NaN where the depth is invalid.

  bool empty() const { return points.empty(); }
  const Eigen::Vector3f& at(int u, int v) const { return points[size_t(v) * width + u]; }
  Eigen::Vector3f& at(int u, int v) { return points[size_t(v) * width + u]; }
};

// The back-projection of one pixel, as BackProject does it (float; its y factor hoisted per
// row): code that back-projects pixels one at a time gets BackProject's points bit for bit.
class PixelBackProjector {
 public:
  explicit PixelBackProjector(const Intrinsics& k)
      : ifx_(static_cast<float>(1.0 / k.fx)),
        ify_(static_cast<float>(1.0 / k.fy)),
        cx_(static_cast<float>(k.cx)),
        cy_(static_cast<float>(k.cy)) {}
  float RowFactor(int v) const { return (static_cast<float>(v) - cy_) * ify_; }
  // Pixel (u, v) at depth z, with row_factor = RowFactor(v); all-NaN when z is NaN.
  Eigen::Vector3f Point(int u, float row_factor, float z) const {
    if (std::isnan(z)) return Eigen::Vector3f::Constant(kInvalidDepth);
    return Eigen::Vector3f((static_cast<float>(u) - cx_) * ifx_ * z, row_factor * z, z);
  }

 private:
  float ifx_, ify_, cx_, cy_;
};

// Back-projects every pixel (NaN stays NaN). depth.width/height must equal the intrinsics'.
OrganizedCloud BackProject(const DepthImage& depth, const Intrinsics& intrinsics);
void BackProject(const DepthImage& depth, const Intrinsics& intrinsics, OrganizedCloud* out);

// Decodes raw sensor depth (0 = invalid) to metres.
DepthImage RawToMetres(const RawDepthImage& raw, double depth_scale_m);

}  // namespace trailpatch
