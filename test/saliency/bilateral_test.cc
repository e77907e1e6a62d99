// Step 3: the bilateral filter. Known answers, NaN handling, edge preservation, and PCL's
// FastBilateralFilter as the oracle away from invalid pixels.
#include "trailpatch/saliency/bilateral.h"

#include <gtest/gtest.h>
#include <pcl/filters/fast_bilateral.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <string>

#include "scenes.h"
#include "test_util.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

TEST(Bilateral, ConstantDepthIsAFixedPoint) {
  const DepthImage in(64, 48, 1.5f);
  const DepthImage out = BilateralFilterDepth(in);
  ASSERT_EQ(out.width, 64);
  ASSERT_EQ(out.height, 48);
  for (const float z : out.data) EXPECT_NEAR(z, 1.5f, 1e-6f);
}

TEST(Bilateral, InvalidPixelsStayInvalidAndOnlyThey) {
  Rng rng(test::BaseSeed(), 1);
  const Intrinsics k;
  DepthImage in = test::PlaneDepth(k, Eigen::Vector3d(0, -0.6, -0.8).normalized(), -1.2);
  test::AddNoise(&in, 0.003, &rng);
  int holes = 0;
  for (float& z : in.data)
    if (rng.Uniform() < 0.05) {
      z = kInvalidDepth;
      ++holes;
    }
  in(10, 10) = std::numeric_limits<float>::infinity();  // Non-finite and non-positive values
  in(11, 10) = 0.0f;                                    // are invalid too.
  in(12, 10) = -1.0f;
  const DepthImage out = BilateralFilterDepth(in);
  ASSERT_GT(holes, 1000);
  for (size_t i = 0; i < in.size(); ++i) {
    const bool valid = std::isfinite(in.data[i]) && in.data[i] > 0;
    EXPECT_EQ(std::isnan(out.data[i]), !valid) << "pixel " << i;
    if (valid) {
      EXPECT_TRUE(std::isfinite(out.data[i]));
    }
  }
}

TEST(Bilateral, SmoothsNoiseAndKeepsA30CmStep) {
  Rng rng(test::BaseSeed(), 2);
  DepthImage clean(200, 100, 1.0f);
  for (int v = 0; v < 100; ++v)
    for (int u = 100; u < 200; ++u) clean(u, v) = 1.3f;
  DepthImage noisy = clean;
  test::AddNoise(&noisy, 0.004, &rng);
  const DepthImage out = BilateralFilterDepth(noisy);
  double err_in = 0, err_out = 0;
  int n = 0;
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 200; ++u) {
      // The range kernel weight across a 30 cm step is exp(-0.3^2 / (2 0.05^2)) = 1.5e-8: every
      // pixel keeps the depth of its own side, right up to the edge.
      EXPECT_NEAR(out(u, v), clean(u, v), 0.006) << u << "," << v;
      err_in += std::pow(noisy(u, v) - clean(u, v), 2);
      err_out += std::pow(out(u, v) - clean(u, v), 2);
      ++n;
    }
  EXPECT_LT(std::sqrt(err_out / n), 0.3 * std::sqrt(err_in / n));  // Noise is reduced.
}

// Both filters on the same cloud; compares z away from invalid pixels and shows PCL's NaN move.
void CompareWithPcl(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const std::string& what) {
  const DepthImage depth = test::DepthOf(*cloud);
  const DepthImage ours = BilateralFilterDepth(depth);
  pcl::FastBilateralFilter<pcl::PointXYZ> filter;  // PCL defaults = our defaults (15 px, 5 cm).
  filter.setInputCloud(cloud);
  pcl::PointCloud<pcl::PointXYZ> pcl_out;
  filter.filter(pcl_out);
  ASSERT_EQ(pcl_out.size(), cloud->size());
  const Image<uint8_t> far = test::FarFromInvalid(depth, 2 * 15);
  std::vector<double> diff;
  int invalid = 0, moved = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    if (!std::isfinite(depth.data[i])) {
      ++invalid;
      EXPECT_TRUE(std::isnan(ours.data[i]));
      moved += std::isfinite(pcl_out.points[i].z);
      continue;
    }
    if (far.data[i]) diff.push_back(std::abs(double(ours.data[i]) - pcl_out.points[i].z));
  }
  ASSERT_GT(diff.size(), 1000u) << what;
  EXPECT_LT(test::Median(diff), 1e-3) << what;          // The bar: 1 mm.
  EXPECT_LT(test::Quantile(diff, 0.99), 1e-4) << what;  // In fact: the same arithmetic.
  // Documented difference: PCL writes the frame's maximum depth into every invalid pixel before
  // filtering, so they come out with a finite (fake) depth; ours stay NaN.
  if (invalid > 0) {
    EXPECT_EQ(moved, invalid) << what;
  }
}

TEST(Bilateral, MatchesPclFastBilateralOnRealFrames) {
  for (const char* name :
       {"frame_20121214T142255.814212.pcd", "frame_20121214T142256.332395.pcd"}) {
    const std::string path =
        test::RequireShared(std::string("pcl-testdata/test/grabber_sequences/pcd/") + name);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    ASSERT_EQ(pcl::io::loadPCDFile(path, *cloud), 0) << path;
    ASSERT_EQ(cloud->width, 640u);
    ASSERT_EQ(cloud->height, 480u);
    CompareWithPcl(cloud, name);
  }
}

TEST(Bilateral, MatchesPclFastBilateralOnASyntheticFrame) {
  Rng rng(test::BaseSeed(), 3);
  const Intrinsics k;
  DepthImage d = test::SphereDepth(k, Eigen::Vector3d(0.1, 0.05, 1.6), 0.35, kInvalidDepth);
  const DepthImage floor =
      test::PlaneDepth(k, Eigen::Vector3d(0, -0.7, -0.7).normalized(), -1.0, 4.0);
  for (size_t i = 0; i < d.size(); ++i)
    if (!std::isfinite(d.data[i]) || floor.data[i] < d.data[i]) d.data[i] = floor.data[i];
  test::AddNoise(&d, 0.003, &rng);
  for (int v = 300; v < 340; ++v)
    for (int u = 500; u < 560; ++u) d(u, v) = kInvalidDepth;  // A hole.
  CompareWithPcl(test::ToPcl(BackProject(d, k)), "sphere on a floor");
}

// Widths that are not a multiple of 4 exercise the scalar tail of the 4-pixel slice loop. With
// no invalid pixel PCL computes the same thing, except next to the grid's high ends: PCL sizes its
// grid with floor((W - 1) / sigma_s) + 5 cells, so the last splat cell can sit one cell from the
// end, and its blur never writes that end cell, truncating the kernel there; ours pads with
// zeros. That touches the last ~2 sigma_s columns / rows and the deepest ~2 sigma_r of depth.
TEST(Bilateral, MatchesPclEverywhereWithoutInvalidPixels) {
  Rng rng(test::BaseSeed(), 4);
  for (const int w : {643, 97, 6}) {
    Intrinsics k;
    k.width = w;
    k.height = 53;
    k.cx = w / 2.0;
    k.cy = 26;
    DepthImage d = test::PlaneDepth(k, Eigen::Vector3d(0.2, -0.6, -0.7).normalized(), -1.0, 50.0);
    for (int v = 0; v < k.height; ++v)
      for (int u = w / 2; u < w; ++u) d(u, v) += 0.25f;  // A step, to keep the range kernel busy.
    test::AddNoise(&d, 0.004, &rng);
    const auto cloud = test::ToPcl(BackProject(d, k));
    pcl::FastBilateralFilter<pcl::PointXYZ> filter;
    filter.setInputCloud(cloud);
    pcl::PointCloud<pcl::PointXYZ> pcl_out;
    filter.filter(pcl_out);
    const DepthImage ours = BilateralFilterDepth(d);
    const float zmax = *std::max_element(d.data.begin(), d.data.end());
    double inner = 0, edge = 0;
    int inner_n = 0;
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < w; ++u) {
        const double e = std::abs(double(ours(u, v)) - pcl_out.at(u, v).z);
        const bool near_end = u >= w - 30 || v >= k.height - 30 || d(u, v) > zmax - 0.1f;
        (near_end ? edge : inner) = std::max(near_end ? edge : inner, e);
        inner_n += !near_end;
      }
    if (inner_n > 0) {
      EXPECT_LT(inner, 1e-5) << "width " << w;
    }
    EXPECT_LT(edge, 3e-3) << "width " << w;
  }
}

TEST(Bilateral, BadOptionsAndHugeGridsAreErrors) {
  const DepthImage in(8, 8, 1.0f);
  BilateralOptions o;
  o.sigma_s_px = 0.0;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("sigma_s_px"), std::string::npos);
  EXPECT_THROW(BilateralFilterDepth(in, o), Error);
  // A corrupt depth value would need a grid of billions of cells: an error, not an allocation.
  DepthImage bad(640, 480, 1.0f);
  bad(3, 3) = 3e7f;
  try {
    BilateralFilterDepth(bad);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_r_m"), std::string::npos) << e.what();
  }
}

TEST(Bilateral, EmptyAndAllInvalidImages) {
  EXPECT_TRUE(BilateralFilterDepth(DepthImage()).empty());
  const DepthImage out = BilateralFilterDepth(DepthImage(5, 4, kInvalidDepth));
  ASSERT_EQ(out.size(), 20u);
  for (const float z : out.data) EXPECT_TRUE(std::isnan(z));
}

}  // namespace
}  // namespace trailpatch
