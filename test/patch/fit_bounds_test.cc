// Known-answer and property tests of the fit's bounds (Step 7), Euclidean residual and coverage
// (Steps 8-9), validation (Steps 13-15) and initial guess (Step 4); fit_test.cc has the fit itself.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr const auto& kAllTypes = test::kAllSurfaceTypes;

// Step 7: with many Gaussian points the bounds contain the boundary probability of them.
TEST(FitBounds, ContainTheRequestedProbability) {
  Rng rng(test::BaseSeed(), 22);
  for (SurfaceType type : {SurfaceType::kElliptic, SurfaceType::kCylindric, SurfaceType::kCircular}) {
    Patch truth = test::RandomPatch(type, &rng);
    if (type == SurfaceType::kCircular) truth.k = {-3.0, -3.0};
    if (type == SurfaceType::kElliptic) truth.k = {-3.0, -6.0};
    const double sx = 0.03, sy = type == SurfaceType::kCircular ? 0.03 : 0.02;
    std::vector<Eigen::Vector3d> pts;
    const Eigen::Matrix3d R = truth.Rotation();
    for (int i = 0; i < 20000; ++i)
      pts.push_back(R * truth.ExplicitLocal({sx * rng.Normal(), sy * rng.Normal()}) + truth.c);
    const PatchFit fit = FitPatch(pts, FitOptions());
    ASSERT_TRUE(fit.ok()) << SurfaceTypeName(type);
    ASSERT_EQ(fit.patch.surface, type);
    const Eigen::Matrix3d Rt = fit.patch.Rotation().transpose();
    int inside = 0, inside_x = 0, inside_y = 0;
    for (const auto& p : pts) {
      const Eigen::Vector2d u = (Rt * (p - fit.patch.c)).head<2>();
      inside += fit.patch.Contains(u);
      inside_x += std::abs(u.x()) <= fit.patch.d.x();
      inside_y += std::abs(u.y()) <= fit.patch.d.y();
    }
    const double n = pts.size();
    if (type == SurfaceType::kCylindric) {
      EXPECT_NEAR(inside_x / n, 0.95, 0.006);  // Per axis (1.96 sigma).
      EXPECT_NEAR(inside_y / n, 0.95, 0.006);
    } else {
      EXPECT_NEAR(inside / n, 0.95, 0.006) << SurfaceTypeName(type);
    }
  }
  EXPECT_NEAR(EllipseQuantile(0.95), 5.991464547, 1e-8);
  EXPECT_NEAR(RectangleQuantile(0.95), 1.959963985, 1e-8);
  EXPECT_NEAR(RectangleQuantile(0.5), 0.6744897502, 1e-9);
}

// Step 8 residual: the true distance, not the algebraic value.
TEST(FitResidual, EuclideanResidualIsTheTrueDistance) {
  Rng rng(test::BaseSeed(), 23);
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const Eigen::Matrix3d R = truth.Rotation();
  // Points displaced exactly 3 mm along the surface normal at their foot point.
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d u = SampleInBoundary(truth, &rng);
    const Eigen::Vector3d s = truth.ExplicitLocal(u);
    const Eigen::Vector3d n = Eigen::Vector3d(-truth.k.x() * u.x(), -truth.k.y() * u.y(), 1).normalized();
    const double side = i % 2 ? 1.0 : -1.0;
    pts.push_back(R * (s + side * 0.003 * n) + truth.c);
  }
  EXPECT_NEAR(EuclideanResidualRms(truth, pts.data(), pts.size()), 0.003, 1e-12);
}

// Step 9 coverage on known layouts.
TEST(FitCoverage, GridCountsGoodCells) {
  Patch p;
  p.boundary = BoundaryType::kRectangle;
  p.d = {0.1, 0.1};
  std::vector<Eigen::Vector3d> pts;
  // 4x4 grid of cells of 5 cm (explicit, not the default 3x3): cell (0,0) gets 5 points, (3,3) 4.
  for (int i = 0; i < 5; ++i) pts.push_back({-0.09, -0.09 + 0.001 * i, 0});
  for (int i = 0; i < 4; ++i) pts.push_back({0.09, 0.09 - 0.001 * i, 0});
  pts.push_back({0.5, 0.0, 0.0});  // Outside the bounds: ignored.
  Coverage c = ComputeCoverage(p, pts.data(), pts.size(), 4, 5);
  EXPECT_EQ(c.cells, 16);
  EXPECT_EQ(c.good_cells, 1);
  EXPECT_DOUBLE_EQ(c.fraction, 1.0 / 16);
  // An ellipse counts only the cells whose centre is inside: 12 of the 4x4.
  p.boundary = BoundaryType::kEllipse;
  c = ComputeCoverage(p, pts.data(), pts.size(), 4, 5);
  EXPECT_EQ(c.cells, 12);
  EXPECT_EQ(c.good_cells, 0);  // Cell (0,0) is a corner, outside the ellipse.
  // Zero-size bounds: no cells, coverage 0.
  p.d = {0.0, 0.1};
  EXPECT_EQ(ComputeCoverage(p, pts.data(), pts.size(), 4, 5).cells, 0);
}

TEST(FitCoverage, WellSampledPassesOutlierInflatedBoundsFail) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 24);
  const ValidationOptions validation;
  int rejected = 0;
  const int trials = 1000;
  for (int trial = 0; trial < trials; ++trial) {
    const Patch truth = test::RandomPatch(kAllTypes[trial % 5], &rng);
    const auto pts = test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng);
    const PatchFit fit = FitPatch(pts, FitOptions());
    ASSERT_TRUE(fit.ok());
    rejected += fit.coverage < validation.min_coverage;
  }
  std::printf("well-sampled 50-point patches rejected by coverage: %d / %d\n", rejected, trials);
  EXPECT_LE(rejected, trials / 100) << "seed " << seed;
  // 44 points in a 2 cm cluster and 6 spread to 15 cm: moments inflate the bounds far beyond the
  // data, most cells are empty.
  int caught = 0;
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 44; ++i) pts.push_back({rng.Uniform(-0.01, 0.01), rng.Uniform(-0.01, 0.01), 1.5});
    for (int i = 0; i < 6; ++i) {
      const double a = rng.Uniform(0, 6.283);
      pts.push_back({0.15 * std::cos(a), 0.15 * std::sin(a), 1.5});
    }
    const PatchFit fit = FitAndValidatePatch(pts.data(), pts.size(), FitOptions(), validation);
    caught += fit.status == FitStatus::kRejectedCoverage;
  }
  EXPECT_GE(caught, 95);
  // 4 x 4 cells would reject good patches (the reason for the 3 x 3 default).
  FitOptions four;
  four.coverage_cells_per_axis = 4;
  int rejected4 = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Patch truth = test::RandomPatch(kAllTypes[trial % 5], &rng);
    rejected4 += FitPatch(test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng), four).coverage <
                 validation.min_coverage;
  }
  EXPECT_GT(rejected4, 3);
}

TEST(FitValidation, PaperOrderAndThresholds) {
  PatchFit fit;
  fit.status = FitStatus::kOk;
  fit.patch.k = {-2.0, 3.0};
  fit.residual_rms_m = 0.002;
  fit.coverage = 0.5;
  const ValidationOptions v;
  EXPECT_EQ(ValidatePatch(fit, v), FitStatus::kOk);
  PatchFit bad = fit;
  bad.patch.k = {-14.0, 3.0};  // Step 13: kmin < -13.6.
  bad.residual_rms_m = 0.02;
  EXPECT_EQ(ValidatePatch(bad, v), FitStatus::kRejectedCurvature);
  bad.patch.k = {-2.0, 20.0};
  EXPECT_EQ(ValidatePatch(bad, v), FitStatus::kRejectedCurvature);
  bad.patch.k = fit.patch.k;
  EXPECT_EQ(ValidatePatch(bad, v), FitStatus::kRejectedResidual);  // Step 14: > 1 cm.
  bad.residual_rms_m = 0.002;
  bad.coverage = 0.1;
  EXPECT_EQ(ValidatePatch(bad, v), FitStatus::kRejectedCoverage);
  ValidationOptions paper = v;
  paper.check_coverage = false;
  EXPECT_EQ(ValidatePatch(bad, paper), FitStatus::kOk);
  bad.status = FitStatus::kDepthJump;
  EXPECT_EQ(ValidatePatch(bad, v), FitStatus::kDepthJump);
  EXPECT_STREQ(FitStatusName(FitStatus::kRejectedCurvature), "rejected_curvature");
  EXPECT_STREQ(FitStatusName(FitStatus::kRejectedResidual), "rejected_residual");
  EXPECT_STREQ(FitStatusName(FitStatus::kRejectedCoverage), "rejected_coverage");
  // A 6 cm step (depth-jump test off) makes a bad residual through the whole fit.
  Rng rng(test::BaseSeed(), 25);
  std::vector<Eigen::Vector3d> step;
  for (int i = 0; i < 50; ++i) {
    const double x = rng.Uniform(-0.08, 0.08), y = rng.Uniform(-0.08, 0.08);
    step.push_back({x, y, 1.4 + (x > 0 ? 0.06 : 0.0)});  // RMS ~ step / 4 after the fit.
  }
  FitOptions no_jump;
  no_jump.depth_jump_min_gap_m = 1.0;
  EXPECT_EQ(FitAndValidatePatch(step.data(), step.size(), no_jump, v).status,
            FitStatus::kRejectedResidual);
}

TEST(FitInitialGuess, IsCloseOnNoiseFreeData) {
  Rng rng(test::BaseSeed(), 26);
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const auto pts = SamplePatch(truth, 50, &rng);
  const PatchFit guess = InitialPatchGuess(pts.data(), pts.size(), FitOptions());
  ASSERT_TRUE(guess.ok());
  EXPECT_EQ(guess.iterations, 0);
  EXPECT_LT(test::AngleBetween(guess.patch.Normal(), truth.Normal()), 0.2);
  EXPECT_NEAR(guess.patch.kmin(), truth.kmin(), 0.3 * std::abs(truth.kmin()) + 0.5);
}

}  // namespace
}  // namespace trailpatch
