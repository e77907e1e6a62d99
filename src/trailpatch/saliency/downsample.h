// Step 4 (paper Sec. III, Stage I): 640x480 -> 320x240 by a 2x2 median.
//
// Each output pixel is the median of the VALID depths of its factor x factor input block
// (invalid = NaN / non-finite / <= 0): with an even count the mean of the two middle values,
// with an odd count the middle one, so for 2x2 blocks: 4 valid -> mean of the middle two,
// 3 -> the middle, 2 -> their mean, 1 -> itself, 0 -> NaN. A block straddling a depth step with
// two pixels on each side therefore gets a depth between the two surfaces (as any even median
// does); such seeds usually fail DoN (step 8) because their windows mix both surfaces.
//
// Pixel-centre convention (sensor/intrinsics.h: pixel (u, v) has its centre at integer (u, v)):
// output pixel (u', v') covers input pixels factor*u' .. factor*u' + factor - 1, whose centre is
// at input coordinate factor*u' + (factor - 1) / 2 (2u' + 0.5 for 2x2). The downsampled
// intrinsics keep that ray: fx' = fx / factor, cx' = (cx - (factor - 1) / 2) / factor
// (2x2: cx' = (cx - 0.5) / 2, so 320 -> 159.75 for a Kinect). An odd last row / column of the
// input is dropped (output size = floor(W / factor) x floor(H / factor)).
#pragma once

#include <Eigen/Core>
#include <string>

#include "trailpatch/codec/image.h"
#include "trailpatch/util/option_table.h"
#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch {

struct DownsampleOptions {
  int factor = 2;  // [px] Block side; the paper's 2x2 (640x480 -> 320x240). 1..8.
  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<DownsampleOptions>& Table();  // Names, units, ranges (util/option_table.h).
};

// Throws Error for bad options or an input smaller than one block.
DepthImage MedianDownsample(const DepthImage& depth, const DownsampleOptions& options = {});
void MedianDownsample(const DepthImage& depth, const DownsampleOptions& options, DepthImage* out);

// Intrinsics of the downsampled image (see the convention above).
Intrinsics DownsampleIntrinsics(const Intrinsics& full, const DownsampleOptions& options = {});

// Where downsampled pixel (u', v')'s centre lies in full-resolution pixel coordinates:
// (factor u' + (factor - 1) / 2, factor v' + (factor - 1) / 2); (2u' + 0.5, 2v' + 0.5) for 2x2.
inline Eigen::Vector2f FullResolutionPixel(int u_down, int v_down, int factor = 2) {
  const float half = 0.5f * static_cast<float>(factor - 1);
  return {static_cast<float>(factor * u_down) + half, static_cast<float>(factor * v_down) + half};
}
// The downsampled pixel whose block contains full-resolution pixel (u, v).
inline Eigen::Vector2i DownsampledPixel(int u_full, int v_full, int factor = 2) {
  return {u_full / factor, v_full / factor};
}

}  // namespace trailpatch
