// Plain row-major images. OpenCV stays inside the codecs; the rest of trailpatch sees these.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace trailpatch {

template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;  // Row-major, width * height.

  Image() = default;
  Image(int w, int h, const T& fill = T()) : width(w), height(h), data(size_t(w) * h, fill) {}

  bool empty() const { return data.empty(); }
  size_t size() const { return data.size(); }
  T& operator()(int u, int v) { return data[size_t(v) * width + u]; }
  const T& operator()(int u, int v) const { return data[size_t(v) * width + u]; }
  bool Contains(int u, int v) const { return u >= 0 && v >= 0 && u < width && v < height; }
};

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8& o) const { return r == o.r && g == o.g && b == o.b; }
};

using DepthImage = Image<float>;       // Metres along the optical axis (z); NaN where invalid.
using RawDepthImage = Image<uint16_t>;  // Sensor units (see depth_scale_m); 0 where invalid.
using RgbImage = Image<Rgb8>;

constexpr float kInvalidDepth = std::numeric_limits<float>::quiet_NaN();

}  // namespace trailpatch
