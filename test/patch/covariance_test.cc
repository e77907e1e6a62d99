// Step 10 (IROS 2011): the predicted covariance of the fitted parameters against the Monte-Carlo
// spread over noise draws from the same point covariances (the Kinect model), within 20% on the
// diagonal, for the unweighted fit (sandwich form) and the weighted one.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/geometry/so3.h"
#include "trailpatch/patch/fit.h"

namespace trailpatch {
namespace {

// A convex elliptic rock top 1.5 m from the sensor, tilted 30 deg, whose frame is the smallest
// rotation taking e_z to its normal (|r| = 150 deg, well away from the pi cut of the rotation
// vector, so r has a covariance at all).
Patch MonteCarloTruth() {
  Patch p;
  p.surface = SurfaceType::kElliptic;
  p.boundary = BoundaryType::kEllipse;
  p.k = {-6.0, -3.0};
  p.c = {0.1, 0.2, 1.5};
  const Eigen::Vector3d to_sensor = -p.c.normalized();
  const Eigen::Vector3d axis = to_sensor.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.5236, axis) * to_sensor;
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
  p.r = LogSO3(R);
  p.d = {0.09, 0.08};
  return p;
}

struct Moments {
  Eigen::Matrix<double, 11, 1> mean = Eigen::Matrix<double, 11, 1>::Zero();
  Eigen::Matrix<double, 11, 11> cov = Eigen::Matrix<double, 11, 11>::Zero();
};

// (kx, ky, r, c, normal) of a fit.
Eigen::Matrix<double, 11, 1> Params(const PatchFit& fit) {
  Eigen::Matrix<double, 11, 1> v;
  v << fit.patch.k, fit.patch.r, fit.patch.c, fit.patch.Normal();
  return v;
}

void CheckMonteCarlo(bool weighted) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, weighted ? 51 : 50);
  const Patch truth = MonteCarloTruth();
  {
    Eigen::Matrix3d flipped = truth.Rotation();
    flipped.col(0) = -flipped.col(0);
    flipped.col(1) = -flipped.col(1);
    ASSERT_LT(truth.r.norm() + 0.2, LogSO3(flipped).norm());
  }
  const std::vector<Eigen::Vector3d> clean = SamplePatch(truth, 50, &rng);
  FitOptions options;
  options.center = CenterMode::kCentroidLine;
  options.compute_covariance = true;
  options.weighted = weighted;
  const PatchFit predicted = FitPatch(clean, options);
  ASSERT_TRUE(predicted.ok());
  ASSERT_TRUE(predicted.has_covariance);
  EXPECT_EQ(predicted.covariance_rank, 6);
  Eigen::Matrix<double, 11, 11> pred = Eigen::Matrix<double, 11, 11>::Zero();
  pred.topLeftCorner<8, 8>() = predicted.covariance;
  pred.bottomRightCorner<3, 3>() = predicted.NormalCovariance();

  const int draws = 2000;
  std::vector<Eigen::Matrix<double, 11, 1>> samples;
  for (int d = 0; d < draws; ++d) {
    const PatchFit fit = FitPatch(test::AddKinectNoise(clean, &rng, options.noise), options);
    ASSERT_TRUE(fit.ok()) << "seed " << seed << " draw " << d;
    ASSERT_EQ(fit.patch.surface, SurfaceType::kElliptic);
    samples.push_back(Params(fit));
  }
  Moments m;
  for (const auto& s : samples) m.mean += s / draws;
  for (const auto& s : samples) m.cov += (s - m.mean) * (s - m.mean).transpose() / (draws - 1);

  const char* names[11] = {"kx", "ky", "rx", "ry", "rz", "cx", "cy", "cz", "nx", "ny", "nz"};
  for (int i = 0; i < 11; ++i) {
    const double ratio = m.cov(i, i) / pred(i, i);
    std::printf("%s %-2s  predicted sd %.3e  Monte-Carlo sd %.3e  variance ratio %.3f\n",
                weighted ? "weighted  " : "unweighted", names[i], std::sqrt(pred(i, i)),
                std::sqrt(m.cov(i, i)), ratio);
    EXPECT_NEAR(ratio, 1.0, 0.2) << names[i] << " seed " << seed;
  }
  // The fit is unbiased to well within its spread.
  EXPECT_LT(std::abs(m.mean[0] - predicted.patch.k.x()), 0.2 * std::sqrt(pred(0, 0)));
  EXPECT_LT(std::abs(m.mean[1] - predicted.patch.k.y()), 0.2 * std::sqrt(pred(1, 1)));
}

TEST(Covariance, UnweightedMatchesMonteCarloWithin20Percent) { CheckMonteCarlo(false); }
TEST(Covariance, WeightedMatchesMonteCarloWithin20Percent) { CheckMonteCarlo(true); }

TEST(Covariance, WeightingByTheTrueNoiseDoesNotHurt) {
  // Generalised least squares with the right weights has the smaller covariance (Gauss-Markov).
  Rng rng(test::BaseSeed(), 52);
  const Patch truth = MonteCarloTruth();
  const auto clean = SamplePatch(truth, 50, &rng);
  FitOptions u, w;
  u.center = w.center = CenterMode::kCentroidLine;
  u.compute_covariance = w.compute_covariance = true;
  w.weighted = true;
  const PatchFit fu = FitPatch(clean, u), fw = FitPatch(clean, w);
  ASSERT_TRUE(fu.ok() && fw.ok());
  EXPECT_LE(fw.covariance(0, 0), fu.covariance(0, 0) * 1.0001);
  EXPECT_LE(fw.covariance(1, 1), fu.covariance(1, 1) * 1.0001);
}

TEST(Covariance, GivenPointCovariancesScaleTheResult) {
  Rng rng(test::BaseSeed(), 53);
  const Patch truth = MonteCarloTruth();
  const auto pts = SamplePatch(truth, 50, &rng);
  FitOptions options;
  options.compute_covariance = true;
  std::vector<Eigen::Matrix3d> a(pts.size(), 1e-6 * Eigen::Matrix3d::Identity());
  std::vector<Eigen::Matrix3d> b(pts.size(), 4e-6 * Eigen::Matrix3d::Identity());
  const PatchFit fa = FitPatch(pts.data(), pts.size(), options, a.data());
  const PatchFit fb = FitPatch(pts.data(), pts.size(), options, b.data());
  ASSERT_TRUE(fa.has_covariance && fb.has_covariance);
  EXPECT_LT((fb.covariance - 4.0 * fa.covariance).cwiseAbs().maxCoeff(),
            1e-9 * fb.covariance.cwiseAbs().maxCoeff());
  // Symmetric and positive semi-definite.
  EXPECT_LT((fa.covariance - fa.covariance.transpose()).cwiseAbs().maxCoeff(), 1e-20);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> es(fa.covariance);
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-12 * es.eigenvalues().maxCoeff());
}

TEST(Covariance, GaugeDirectionsAreReportedAsRankDeficient) {
  // A circular patch does not determine its turn about the normal.
  Rng rng(test::BaseSeed(), 54);
  Patch truth = MonteCarloTruth();
  truth.k = {-4.0, -4.0};
  FitOptions options;
  options.compute_covariance = true;
  options.center = CenterMode::kCentroidLine;
  const PatchFit fit = FitPatch(SamplePatch(truth, 50, &rng), options);
  ASSERT_TRUE(fit.ok());
  EXPECT_EQ(fit.patch.surface, SurfaceType::kCircular);
  EXPECT_EQ(fit.covariance_rank, 5);
  EXPECT_TRUE(fit.covariance.allFinite());
  // No covariance unless asked.
  EXPECT_FALSE(FitPatch(SamplePatch(truth, 50, &rng), FitOptions()).has_covariance);
}

}  // namespace
}  // namespace trailpatch
