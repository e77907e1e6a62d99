// Organized PCD clouds as a recording's frames: the pinhole intrinsics that reproduce a cloud's
// x, y from its z (the decoder itself is codec/pcd_codec.h).
#pragma once

#include <cstddef>
#include <string>

#include "trailpatch/codec/pcd_codec.h"
#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch {

// Pinhole intrinsics that reproduce an organized cloud's x, y from its z: least squares over the
// valid points of x/z = (u - cx)/fx and y/z = (v - cy)/fy (two independent line fits).
struct PcdIntrinsicsFit {
  bool ok = false;
  Intrinsics intrinsics;  // width/height = the cloud's.
  size_t points_used = 0;
  double rms_px = 0.0;    // [px] RMS reprojection residual of the valid points.
  std::string note;       // Why not, when !ok.
};
// Needs at least `min_points` valid points spread over >= 2 rows and columns.
PcdIntrinsicsFit EstimatePcdIntrinsics(const PcdCloud& cloud, size_t min_points = 100);

}  // namespace trailpatch
