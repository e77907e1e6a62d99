// FitPatch's API properties: results independent of the thread count and of the point type,
// and kAuto's fallback to the centroid line on nearly flat noisy patches (fit.h, step 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr const auto& kAllTypes = test::kAllSurfaceTypes;

// Results do not depend on the thread count: the same inputs give byte-identical fits.
TEST(FitDeterminism, ThreadCountDoesNotChangeResults) {
  Rng rng(test::BaseSeed(), 19);
  std::vector<std::vector<Eigen::Vector3d>> hoods;
  for (int i = 0; i < 200; ++i)
    hoods.push_back(test::AddKinectNoise(SamplePatch(test::RandomPatch(kAllTypes[i % 5], &rng), 50, &rng), &rng));
  FitOptions options;
  options.compute_covariance = true;
  auto run = [&](int threads) {
    std::vector<PatchFit> out(hoods.size());
    ParallelFor(hoods.size(), threads, [&](size_t i) { out[i] = FitPatch(hoods[i], options); });
    return out;
  };
  const auto a = run(1), b = run(2), c = run(4);
  for (size_t i = 0; i < hoods.size(); ++i) {
    for (const auto* other : {&b, &c}) {
      const PatchFit& x = a[i];
      const PatchFit& y = (*other)[i];
      EXPECT_EQ(x.status, y.status);
      EXPECT_EQ(x.iterations, y.iterations);
      EXPECT_EQ(std::memcmp(x.patch.k.data(), y.patch.k.data(), sizeof(double) * 2), 0);
      EXPECT_EQ(std::memcmp(x.patch.r.data(), y.patch.r.data(), sizeof(double) * 3), 0);
      EXPECT_EQ(std::memcmp(x.patch.c.data(), y.patch.c.data(), sizeof(double) * 3), 0);
      EXPECT_EQ(std::memcmp(x.patch.d.data(), y.patch.d.data(), sizeof(double) * 2), 0);
      EXPECT_EQ(std::memcmp(x.covariance.data(), y.covariance.data(), sizeof(double) * 64), 0);
      EXPECT_EQ(x.residual_rms_m, y.residual_rms_m);
    }
  }
}

TEST(FitApi, FloatPointsGiveTheDoubleResult) {
  Rng rng(test::BaseSeed(), 20);
  const auto pts = test::RockNeighbourhood(7);
  std::vector<Eigen::Vector3f> f;
  std::vector<Eigen::Vector3d> d;
  for (const auto& p : pts) {
    f.push_back(p.cast<float>());
    d.push_back(f.back().cast<double>());
  }
  const PatchFit a = FitPatch(f, FitOptions()), b = FitPatch(d, FitOptions());
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.patch.k, b.patch.k);
  EXPECT_EQ(a.patch.c, b.patch.c);
  // More than the stack buffer (64 points) takes the heap path and agrees with the math.
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const PatchFit big = FitPatch(SamplePatch(truth, 500, &rng), FitOptions());
  ASSERT_TRUE(big.ok());
  EXPECT_NEAR(big.patch.kmin(), truth.kmin(), 1e-6 * std::abs(truth.kmin()));
}

TEST(FitCenter, NearlyFlatNoisyPatchFallsBackToTheCentroidLine) {
  Rng rng(test::BaseSeed(), 21);
  int fallbacks = 0;
  for (int trial = 0; trial < 100; ++trial) {
    Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
    truth.k = {0.2, 0.3};
    const auto pts = test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng);
    const PatchFit fit = FitPatch(pts, FitOptions());
    ASSERT_TRUE(fit.ok());
    fallbacks += fit.center_on_centroid_line;
    // Wherever the vertex went, the patch centre stays over the data.
    const Eigen::Vector3d centroid = [&] {
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (const auto& p : pts) m += p;
      return Eigen::Vector3d(m / pts.size());
    }();
    const Eigen::Vector3d o = fit.patch.ToLocal(centroid);
    EXPECT_LT(o.head<2>().norm(), 0.5 * 0.1);
    EXPECT_LT(test::AngleBetween(fit.patch.Normal(), truth.Normal()), 0.1);
  }
  EXPECT_GT(fallbacks, 0);
  // kCentroidLine always constrains; kFree never does.
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const auto pts = SamplePatch(truth, 50, &rng);
  FitOptions line;
  line.center = CenterMode::kCentroidLine;
  const PatchFit on = FitPatch(pts, line);
  ASSERT_TRUE(on.ok());
  EXPECT_TRUE(on.center_on_centroid_line);
  CenterMode parsed;
  EXPECT_TRUE(ParseCenterMode("centroid_line", &parsed));
  EXPECT_EQ(parsed, CenterMode::kCentroidLine);
  EXPECT_FALSE(ParseCenterMode("middle", &parsed));
}

}  // namespace
}  // namespace trailpatch
