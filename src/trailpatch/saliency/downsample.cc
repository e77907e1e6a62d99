#include "trailpatch/saliency/downsample.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

inline bool ValidDepth(float z) { return z > 0.0f && z < std::numeric_limits<float>::infinity(); }

inline void SortPair(float& a, float& b) {
  const float lo = std::min(a, b), hi = std::max(a, b);
  a = lo;
  b = hi;
}

// Median of the valid values of a 2x2 block (see the header for the even / odd rule). Invalid
// values become +inf so a 5-comparator sorting network puts the valid ones first.
inline float Median4(float a, float b, float c, float d) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  const int n = int(ValidDepth(a)) + int(ValidDepth(b)) + int(ValidDepth(c)) + int(ValidDepth(d));
  if (!ValidDepth(a)) a = inf;
  if (!ValidDepth(b)) b = inf;
  if (!ValidDepth(c)) c = inf;
  if (!ValidDepth(d)) d = inf;
  SortPair(a, b);
  SortPair(c, d);
  SortPair(a, c);
  SortPair(b, d);
  SortPair(b, c);
  switch (n) {
    case 4:
      return 0.5f * (b + c);
    case 3:
      return b;
    case 2:
      return 0.5f * (a + b);
    case 1:
      return a;
    default:
      return kInvalidDepth;
  }
}

}  // namespace

const OptionTableOf<DownsampleOptions>& DownsampleOptions::Table() {
  static const auto t = OptionTableOf<DownsampleOptions>("downsample")
                            .Int("factor", &DownsampleOptions::factor, Range::Closed(1, 8));
  return t;
}

bool DownsampleOptions::Check(std::string* why) const { return Table().Check(*this, why); }

DepthImage MedianDownsample(const DepthImage& depth, const DownsampleOptions& options) {
  DepthImage out;
  MedianDownsample(depth, options, &out);
  return out;
}

void MedianDownsample(const DepthImage& depth, const DownsampleOptions& options, DepthImage* out) {
  ThrowIfInvalid(options, "DownsampleOptions");
  const int k = options.factor;
  if (depth.width < k || depth.height < k ||
      depth.data.size() != size_t(depth.width) * size_t(depth.height))
    ThrowError("", 0, "depth",
               "image of " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                   " px cannot be downsampled by " + std::to_string(k));
  const int W = depth.width / k, H = depth.height / k;
  out->width = W;
  out->height = H;
  out->data.resize(size_t(W) * H);
  if (k == 2) {
    for (int v = 0; v < H; ++v) {
      const float* r0 = &depth.data[size_t(2 * v) * depth.width];
      const float* r1 = r0 + depth.width;
      float* dst = &out->data[size_t(v) * W];
      for (int u = 0; u < W; ++u)
        dst[u] = Median4(r0[2 * u], r0[2 * u + 1], r1[2 * u], r1[2 * u + 1]);
    }
    return;
  }
  float block[64];
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      int n = 0;
      for (int dv = 0; dv < k; ++dv)
        for (int du = 0; du < k; ++du) {
          const float z = depth(k * u + du, k * v + dv);
          if (ValidDepth(z)) block[n++] = z;
        }
      float m = kInvalidDepth;
      if (n > 0) {
        std::sort(block, block + n);
        m = (n % 2 == 1) ? block[n / 2] : 0.5f * (block[n / 2 - 1] + block[n / 2]);
      }
      (*out)(u, v) = m;
    }
}

Intrinsics DownsampleIntrinsics(const Intrinsics& full, const DownsampleOptions& options) {
  ThrowIfInvalid(options, "DownsampleOptions");
  const int k = options.factor;
  Intrinsics d = full;
  d.width = full.width / k;
  d.height = full.height / k;
  d.fx = full.fx / k;
  d.fy = full.fy / k;
  // Output pixel u' is centred on input coordinate k u' + (k - 1) / 2 (header).
  d.cx = (full.cx - 0.5 * (k - 1)) / k;
  d.cy = (full.cy - 0.5 * (k - 1)) / k;
  return d;
}

}  // namespace trailpatch
