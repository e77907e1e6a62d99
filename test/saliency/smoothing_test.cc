// FindNeighbourhood's smoothing_px (the accurate profile's light denoising of stage IV's points).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_util.h"
#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

const Intrinsics kFull;  // 640x480, f 525.

// The depth image of the 3D plane n . p = d, exact at every pixel.
DepthImage Plane(const Eigen::Vector3d& n, double d) {
  DepthImage img(kFull.width, kFull.height);
  for (int v = 0; v < kFull.height; ++v)
    for (int u = 0; u < kFull.width; ++u) {
      const Eigen::Vector3d ray((u - kFull.cx) / kFull.fx, (v - kFull.cy) / kFull.fy, 1.0);
      img(u, v) = static_cast<float>(d / n.dot(ray));
    }
  return img;
}

TEST(NeighbourhoodSmoothing, ZeroIsTheUnsmoothedSearchBitForBit) {
  Rng rng(test::BaseSeed(), 1);
  DepthImage d = Plane(Eigen::Vector3d(0, -0.7, -0.7).normalized(), -1.2);
  for (float& z : d.data) z += static_cast<float>(rng.Normal(0.0, 0.004));
  const Eigen::Vector3f c = BackProject(d, kFull).at(320, 240);
  const Neighbourhood a = FindNeighbourhood(d, kFull, c, 7);
  const Neighbourhood b = FindNeighbourhood(d, kFull, c, 7, NeighbourhoodOptions(), 0);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]);
}

// The same pixels are chosen; each point stays on its pixel's ray; on an exact plane the smoothed
// points stay on it to a few micrometres (a plane's depth is 1 / (linear in the pixel), so a box
// mean of it is off by its second difference: 3 um here); with iid noise their spread about it
// falls by ~2h+1.
TEST(NeighbourhoodSmoothing, KeepsPixelsAndRaysStaysOnAPlaneAndDividesTheNoise) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.7, -0.7).normalized();
  const double dist = -1.2;
  const DepthImage exact = Plane(n, dist);
  Rng rng(test::BaseSeed(), 2);
  DepthImage noisy = exact;
  for (float& z : noisy.data) z += static_cast<float>(rng.Normal(0.0, 0.004));
  const Eigen::Vector3f c = BackProject(exact, kFull).at(300, 260);
  NeighbourhoodOptions o;
  o.max_points = 400;
  for (int h : {1, 2}) {
    const Neighbourhood raw = FindNeighbourhood(noisy, kFull, c, 3, o, 0);
    const Neighbourhood sm = FindNeighbourhood(noisy, kFull, c, 3, o, h);
    ASSERT_EQ(raw.pixels, sm.pixels);
    double raw2 = 0, sm2 = 0;
    for (size_t i = 0; i < sm.points.size(); ++i) {
      const Eigen::Vector3d p = sm.points[i].cast<double>();
      const Eigen::Vector3d ray((sm.pixels[i].x() - kFull.cx) / kFull.fx,
                                (sm.pixels[i].y() - kFull.cy) / kFull.fy, 1.0);
      EXPECT_LT((p - p.z() * ray).norm(), 1e-6);
      raw2 += std::pow(n.dot(raw.points[i].cast<double>()) - dist, 2);
      sm2 += std::pow(n.dot(p) - dist, 2);
    }
    const double ratio = std::sqrt(raw2 / sm2);
    EXPECT_GT(ratio, 0.8 * (2 * h + 1)) << "h " << h;
    EXPECT_LT(ratio, 1.2 * (2 * h + 1)) << "h " << h;
    const Neighbourhood clean = FindNeighbourhood(exact, kFull, c, 3, o, h);
    for (const Eigen::Vector3f& p : clean.points)
      EXPECT_LT(std::abs(n.dot(p.cast<double>()) - dist), 1e-5);
  }
}

// A 10 cm depth step: points next to it keep their own side's depth (no averaging across it).
TEST(NeighbourhoodSmoothing, NeverAveragesAcrossADepthStep) {
  DepthImage d(kFull.width, kFull.height, 1.0f);
  for (int v = 0; v < kFull.height; ++v)
    for (int u = 330; u < kFull.width; ++u) d(u, v) = 1.1f;
  for (int h : {1, 2, 3}) {
    for (int u = 325; u <= 335; ++u) {
      const Eigen::Vector3f p = SmoothedPoint(d, kFull, u, 240, h, NeighbourhoodOptions());
      EXPECT_EQ(p.z(), u < 330 ? 1.0f : 1.1f) << "u " << u << " h " << h;
    }
  }
  // Invalid pixels neither count nor receive a value.
  d(100, 100) = NAN;
  EXPECT_TRUE(std::isnan(SmoothedPoint(d, kFull, 100, 100, 2, NeighbourhoodOptions()).z()));
  EXPECT_EQ(SmoothedPoint(d, kFull, 101, 100, 2, NeighbourhoodOptions()).z(), 1.0f);
  EXPECT_THROW(FindNeighbourhood(d, kFull, Eigen::Vector3f(0, 0, 1), 1, NeighbourhoodOptions(),
                                 kMaxSmoothingPx + 1),
               Error);
}

}  // namespace
}  // namespace trailpatch
