// Step 4: the 2x2 median downsample, its intrinsics and pixel-centre convention, and Stage I.
#include "trailpatch/saliency/downsample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "scenes.h"
#include "test_util.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

const float nan = kInvalidDepth;

// One 2x2 block -> one pixel.
float Block(float a, float b, float c, float d) {
  DepthImage in(2, 2);
  in(0, 0) = a;
  in(1, 0) = b;
  in(0, 1) = c;
  in(1, 1) = d;
  const DepthImage out = MedianDownsample(in);
  EXPECT_EQ(out.width, 1);
  EXPECT_EQ(out.height, 1);
  return out(0, 0);
}

TEST(MedianDownsample, KnownAnswersForEveryValidCount) {
  EXPECT_FLOAT_EQ(Block(1, 2, 3, 10), 2.5f);           // 4 valid: mean of the middle two.
  EXPECT_FLOAT_EQ(Block(10, 3, 2, 1), 2.5f);           // Order does not matter.
  EXPECT_FLOAT_EQ(Block(1, nan, 5, 3), 3.0f);          // 3 valid: the middle one.
  EXPECT_FLOAT_EQ(Block(nan, 4, nan, 2), 3.0f);        // 2 valid: their mean.
  EXPECT_FLOAT_EQ(Block(nan, nan, 7, nan), 7.0f);      // 1 valid: itself.
  EXPECT_TRUE(std::isnan(Block(nan, nan, nan, nan)));  // None: NaN.
  EXPECT_FLOAT_EQ(Block(0.0f, -1.0f, 2, std::numeric_limits<float>::infinity()),
                  2.0f);  // <= 0, inf invalid.
}

TEST(MedianDownsample, EveryBlockOfARandomImageIsItsMedian) {
  Rng rng(test::BaseSeed(), 11);
  DepthImage in(64, 40);
  for (float& z : in.data) z = rng.Uniform() < 0.3 ? nan : static_cast<float>(rng.Uniform(0.5, 4));
  const DepthImage out = MedianDownsample(in);
  ASSERT_EQ(out.width, 32);
  ASSERT_EQ(out.height, 20);
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 32; ++u) {
      std::vector<double> vals;
      for (int dv = 0; dv < 2; ++dv)
        for (int du = 0; du < 2; ++du)
          if (std::isfinite(in(2 * u + du, 2 * v + dv))) vals.push_back(in(2 * u + du, 2 * v + dv));
      if (vals.empty()) {
        EXPECT_TRUE(std::isnan(out(u, v)));
      } else {
        EXPECT_NEAR(out(u, v), test::Median(vals), 1e-6) << u << "," << v;
      }
    }
}

TEST(MedianDownsample, OddSizesDropTheLastRowAndColumn) {
  DepthImage in(5, 3, 1.0f);
  in(4, 0) = 9.0f;  // In the dropped column.
  const DepthImage out = MedianDownsample(in);
  EXPECT_EQ(out.width, 2);
  EXPECT_EQ(out.height, 1);
  EXPECT_FLOAT_EQ(out(1, 0), 1.0f);
}

TEST(MedianDownsample, LargerFactorsUseTheSameRule) {
  DownsampleOptions o;
  o.factor = 3;
  DepthImage in(3, 3, nan);
  const float vals[] = {5, 1, 4, 2};
  for (int i = 0; i < 4; ++i) in.data[2 * i] = vals[i];
  EXPECT_FLOAT_EQ(MedianDownsample(in, o)(0, 0), 3.0f);  // (2 + 4) / 2
}

TEST(MedianDownsample, RaysFollowThePixelCentreConvention) {
  const Intrinsics full;  // 640x480, f 525, c (320, 240)
  const Intrinsics d = DownsampleIntrinsics(full);
  EXPECT_EQ(d.width, 320);
  EXPECT_EQ(d.height, 240);
  EXPECT_DOUBLE_EQ(d.fx, 262.5);
  EXPECT_DOUBLE_EQ(d.fy, 262.5);
  EXPECT_DOUBLE_EQ(d.cx, 159.75);  // (320 - 0.5) / 2
  EXPECT_DOUBLE_EQ(d.cy, 119.75);
  // D's pixel (u, v) looks along C's ray through (2u + 0.5, 2v + 0.5), the centre of its block.
  for (const auto& uv :
       {Eigen::Vector2i(0, 0), Eigen::Vector2i(159, 119), Eigen::Vector2i(319, 239)}) {
    const Eigen::Vector2f c = FullResolutionPixel(uv.x(), uv.y());
    EXPECT_FLOAT_EQ(c.x(), 2 * uv.x() + 0.5f);
    const Eigen::Vector3f a = d.Backproject(uv.x(), uv.y(), 1.0f);
    const Eigen::Vector3f b = full.Backproject(c.x(), c.y(), 1.0f);
    EXPECT_LT((a - b).norm(), 1e-6f);
    EXPECT_EQ(DownsampledPixel(2 * uv.x() + 1, 2 * uv.y(), 2), uv);
  }
  // A fronto-parallel plane: every D point is exactly the back-projection of its block centre.
  const DepthImage plane(640, 480, 1.7f);
  const DepthImage dd = MedianDownsample(plane);
  const OrganizedCloud cd = BackProject(dd, d);
  for (int v = 0; v < 240; v += 17)
    for (int u = 0; u < 320; u += 13)
      EXPECT_LT((cd.at(u, v) - full.Backproject(2 * u + 0.5f, 2 * v + 0.5f, 1.7f)).norm(), 1e-5f);
}

TEST(MedianDownsample, BadInputIsAnError) {
  DownsampleOptions o;
  o.factor = 0;
  EXPECT_FALSE(o.Check());
  EXPECT_THROW(MedianDownsample(DepthImage(4, 4, 1.0f), o), Error);
  EXPECT_THROW(MedianDownsample(DepthImage(1, 4, 1.0f)), Error);
}

TEST(Preprocess, ProducesCAndDWithTheirIntrinsics) {
  const Intrinsics k;
  Rng rng(test::BaseSeed(), 12);
  DepthImage in = test::PlaneDepth(k, Eigen::Vector3d(0, -0.7, -0.7).normalized(), -1.0, 5.0);
  test::AddNoise(&in, 0.002, &rng);
  const PreprocessedFrame f = Preprocess(in, k);
  EXPECT_EQ(f.cloud.width, 640);
  EXPECT_EQ(f.down_cloud.width, 320);
  EXPECT_EQ(f.down_cloud.height, 240);
  EXPECT_DOUBLE_EQ(f.down_intrinsics.cx, 159.75);
  // C is the filtered depth back-projected; D is its median downsample back-projected.
  const DepthImage filtered = BilateralFilterDepth(in);
  const DepthImage down = MedianDownsample(filtered);
  for (size_t i = 0; i < filtered.size(); i += 997) {
    if (std::isnan(filtered.data[i])) {
      EXPECT_TRUE(std::isnan(f.cloud.points[i].z()));
    } else {
      EXPECT_EQ(f.cloud.points[i].z(), filtered.data[i]);
    }
  }
  for (size_t i = 0; i < down.size(); i += 101)
    if (!std::isnan(down.data[i])) {
      EXPECT_EQ(f.down_cloud.points[i].z(), down.data[i]);
    }
  // Without C (the pipeline's call, into a reused frame that held one): the rest is the same.
  PreprocessedFrame g = f;
  Preprocess(in, k, PreprocessOptions{}, &g, /*full_cloud=*/false);
  EXPECT_TRUE(g.cloud.empty());
  EXPECT_EQ(g.depth_m.data.size(), f.depth_m.data.size());
  EXPECT_EQ(0, std::memcmp(g.depth_m.data.data(), f.depth_m.data.data(),
                           f.depth_m.data.size() * sizeof(float)));
  ASSERT_EQ(g.down_cloud.points.size(), f.down_cloud.points.size());
  EXPECT_EQ(0, std::memcmp(g.down_cloud.points.data(), f.down_cloud.points.data(),
                           f.down_cloud.points.size() * sizeof(Eigen::Vector3f)));
  // Wrong size for the intrinsics: an error naming the field.
  try {
    Preprocess(DepthImage(320, 240, 1.0f), k);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos);
  }
}

}  // namespace
}  // namespace trailpatch
