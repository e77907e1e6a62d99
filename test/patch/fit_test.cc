// Known-answer, property and degenerate-input tests of FitPatch (Step 12); its bounds, residual,
// coverage and validation (Steps 13-15) are in fit_bounds_test.cc.
#include "trailpatch/patch/fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/geometry/so3.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

// FitNoise regression bounds: the percentiles measured with seed 20140531 (in brackets) x 1.5.
constexpr double kNoiseDkP50 = 0.93;          // [1/m] (0.618)
constexpr double kNoiseDkP90 = 2.0;           // [1/m] (1.349)
constexpr double kNoiseAngleP50 = 0.052;      // [rad] (0.0346) normal at the vertex
constexpr double kNoiseAngleP90 = 0.133;      // [rad] (0.0888)
constexpr double kNoiseDataAngleP50 = 0.020;  // [rad] (0.0136) normal over the centroid
constexpr double kNoiseDataAngleP90 = 0.045;  // [rad] (0.0300)

constexpr const auto& kAllTypes = test::kAllSurfaceTypes;

// Every numeric output of a fit is finite (the "never a NaN" contract).
void ExpectAllFinite(const PatchFit& fit) {
  EXPECT_TRUE(fit.patch.k.allFinite());
  EXPECT_TRUE(fit.patch.r.allFinite());
  EXPECT_TRUE(fit.patch.c.allFinite());
  EXPECT_TRUE(fit.patch.d.allFinite());
  EXPECT_TRUE(std::isfinite(fit.residual_rms_m));
  EXPECT_TRUE(std::isfinite(fit.algebraic_rms_m));
  EXPECT_TRUE(std::isfinite(fit.coverage));
  EXPECT_TRUE(fit.covariance.allFinite());
}

TEST(FitKnownAnswer, NoiseFreeEverySurfaceTypeAtRandomPoses) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 10);
  const FitOptions options;
  for (SurfaceType type : kAllTypes) {
    for (int trial = 0; trial < 200; ++trial) {
      const Patch truth = test::RandomPatch(type, &rng);
      const auto points = SamplePatch(truth, 50, &rng);
      const PatchFit fit = FitPatch(points, options);
      SCOPED_TRACE(std::string("seed ") + std::to_string(seed) + " type " + SurfaceTypeName(type) +
                   " trial " + std::to_string(trial));
      ASSERT_EQ(fit.status, FitStatus::kOk);
      EXPECT_EQ(fit.patch.surface, type);
      EXPECT_EQ(fit.patch.boundary, BoundaryForSurface(type));
      const double tol_min = 1e-6 * std::max(1.0, std::abs(truth.kmin()));
      const double tol_max = 1e-6 * std::max(1.0, std::abs(truth.kmax()));
      EXPECT_NEAR(fit.patch.kmin(), truth.kmin(), tol_min);
      EXPECT_NEAR(fit.patch.kmax(), truth.kmax(), tol_max);
      EXPECT_LT(test::AngleBetween(fit.patch.Normal(), truth.Normal()), 1e-6);
      EXPECT_LT(fit.residual_rms_m, 1e-9);
      EXPECT_LT(fit.algebraic_rms_m, 1e-9);
      // The centre is the vertex where it is determined (elliptic, hyperbolic, circular); it
      // lies on the surface always.
      if (type != SurfaceType::kPlane && type != SurfaceType::kCylindric) {
        EXPECT_LT((fit.patch.c - truth.c).norm(), 1e-7);
      }
      EXPECT_LT(std::abs(truth.ImplicitWorld(fit.patch.c)), 1e-9);
      // A plane is exact on the centroid line; every other type needs the free vertex.
      EXPECT_EQ(fit.center_on_centroid_line, type == SurfaceType::kPlane);
      EXPECT_LE(fit.iterations, 40);
    }
  }
}

TEST(FitKnownAnswer, PrincipalDirectionsAndCanonicalFrame) {
  Rng rng(test::BaseSeed(), 11);
  for (int trial = 0; trial < 100; ++trial) {
    const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
    const PatchFit fit = FitPatch(SamplePatch(truth, 60, &rng), FitOptions());
    ASSERT_TRUE(fit.ok());
    // Canonical order kx <= ky; the fitted x axis is the truth's axis of the same curvature.
    EXPECT_LE(fit.patch.k.x(), fit.patch.k.y());
    const Eigen::Matrix3d Rf = fit.patch.Rotation(), Rt = truth.Rotation();
    const int axis = std::abs(truth.k.x() - fit.patch.k.x()) < std::abs(truth.k.y() - fit.patch.k.x()) ? 0 : 1;
    EXPECT_NEAR(std::abs(Rf.col(0).dot(Rt.col(axis))), 1.0, 1e-9);
    // Of R and R Rz(pi) the smaller rotation is reported.
    Eigen::Matrix3d other = Rf;
    other.col(0) = -other.col(0);
    other.col(1) = -other.col(1);
    EXPECT_LE(fit.patch.r.norm(), LogSO3(other).norm() + 1e-12);
  }
  // Cylindric: the straight axis is x.
  for (int trial = 0; trial < 50; ++trial) {
    Patch truth = test::RandomPatch(SurfaceType::kCylindric, &rng);
    truth.k = {truth.k.y(), 0.0};  // Straight along y in the truth's frame.
    const PatchFit fit = FitPatch(SamplePatch(truth, 50, &rng), FitOptions());
    ASSERT_TRUE(fit.ok());
    EXPECT_LT(std::abs(fit.patch.k.x()), 1e-6);
    EXPECT_NEAR(std::abs(fit.patch.Rotation().col(0).dot(truth.Rotation().col(1))), 1.0, 1e-9);
  }
}

// Sign convention (paper Sec. II-A) and normal orientation, with surfaces built by hand.
TEST(FitKnownAnswer, BowlIsConcaveRockTopIsConvexNormalTowardSensor) {
  Rng rng(test::BaseSeed(), 12);
  for (double sign : {1.0, -1.0}) {
    std::vector<Eigen::Vector3d> pts;
    const double k = 5.0;
    for (int i = 0; i < 80; ++i) {
      const double x = rng.Uniform(-0.08, 0.08), y = rng.Uniform(-0.08, 0.08);
      // Sensor at the origin looking along +z. Bowl: rim nearer the sensor than the bottom.
      pts.push_back({x, y + 0.2, 1.2 - sign * 0.5 * k * (x * x + y * y)});
    }
    const PatchFit fit = FitPatch(pts, FitOptions());
    ASSERT_TRUE(fit.ok());
    EXPECT_NEAR(fit.patch.k.x(), sign * k, 1e-6);
    EXPECT_NEAR(fit.patch.k.y(), sign * k, 1e-6);
    EXPECT_EQ(fit.patch.surface, SurfaceType::kCircular);
    EXPECT_LT(test::AngleBetween(fit.patch.Normal(), {0, 0, -1}), 1e-7);
    EXPECT_GT(fit.patch.Normal().dot(-fit.patch.c), 0.0);
  }
  // The same bowl seen from the other side (sensor behind it): the normal flips to face the
  // sensor and so does the sign of the curvature.
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 80; ++i) {
    const double x = rng.Uniform(-0.08, 0.08), y = rng.Uniform(-0.08, 0.08);
    pts.push_back({x, y, 1.2 - 2.5 * (x * x + y * y)});
  }
  FitOptions behind;
  behind.viewpoint = {0, 0, 3.0};
  const PatchFit fit = FitPatch(pts, behind);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit.patch.kmax(), -5.0, 1e-6);
  EXPECT_LT(test::AngleBetween(fit.patch.Normal(), {0, 0, 1}), 1e-7);
}

// Kinect-like noise at 1-2 m: the curvature and normal error distributions of mixed patches
// (200 of each type, 50 points). The patch normal is the vertex's; with noise the vertex sits on
// the centroid line while the truth's is up to ~1 cm off it, so the surface normal over the data
// centroid is measured too. The bounds are the measured percentiles with a 1.5x margin: the test
// fails when the fit gets worse.
TEST(FitNoise, CurvatureErrorRegressionBounds) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 13);
  std::vector<double> dk, angle, data_angle, resid;
  int ok = 0, total = 0;
  // Unit normal of a patch's surface over a world point (its local xy).
  auto normal_over = [](const Patch& p, const Eigen::Vector3d& x) {
    const Eigen::Vector3d o = p.ToLocal(x);
    return Eigen::Vector3d(p.Rotation() *
                           Eigen::Vector3d(-p.k.x() * o.x(), -p.k.y() * o.y(), 1.0).normalized());
  };
  for (int trial = 0; trial < 1000; ++trial) {
    const SurfaceType type = kAllTypes[trial % 5];
    const Patch truth = test::RandomPatch(type, &rng);
    const auto points = test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng);
    const PatchFit fit = FitPatch(points, FitOptions());
    ++total;
    ExpectAllFinite(fit);
    if (!fit.ok()) continue;
    ++ok;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& p : points) m += p;
    m /= static_cast<double>(points.size());
    dk.push_back(std::max(std::abs(fit.patch.kmin() - truth.kmin()),
                          std::abs(fit.patch.kmax() - truth.kmax())));
    angle.push_back(test::AngleBetween(fit.patch.Normal(), truth.Normal()));
    data_angle.push_back(test::AngleBetween(normal_over(fit.patch, m), normal_over(truth, m)));
    resid.push_back(fit.residual_rms_m);
  }
  auto pct = [](std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(p * (v.size() - 1))];
  };
  std::printf("noise 1-2 m, 50 points: ok %d/%d; |dk| p50 %.3f p90 %.3f 1/m; vertex normal p50 %.4f "
              "p90 %.4f rad; normal over centroid p50 %.4f p90 %.4f rad; residual p50 %.5f m\n",
              ok, total, pct(dk, 0.5), pct(dk, 0.9), pct(angle, 0.5), pct(angle, 0.9),
              pct(data_angle, 0.5), pct(data_angle, 0.9), pct(resid, 0.5));
  EXPECT_EQ(ok, total) << "seed " << seed;
  EXPECT_LT(pct(dk, 0.5), kNoiseDkP50) << "seed " << seed;
  EXPECT_LT(pct(dk, 0.9), kNoiseDkP90) << "seed " << seed;
  EXPECT_LT(pct(angle, 0.5), kNoiseAngleP50) << "seed " << seed;
  EXPECT_LT(pct(angle, 0.9), kNoiseAngleP90) << "seed " << seed;
  EXPECT_LT(pct(data_angle, 0.5), kNoiseDataAngleP50) << "seed " << seed;
  EXPECT_LT(pct(data_angle, 0.9), kNoiseDataAngleP90) << "seed " << seed;
  // The Euclidean residual is the noise along the normal: about the axial sigma (2-5 mm here).
  EXPECT_GT(pct(resid, 0.5), 0.001);
  EXPECT_LT(pct(resid, 0.5), 0.005);
}

TEST(FitDegenerate, TooFewPoints) {
  for (size_t n : {0, 1, 5}) {
    std::vector<Eigen::Vector3d> pts;
    for (size_t i = 0; i < n; ++i) pts.push_back({0.01 * i, 0.02 * i * i, 1.0});
    const PatchFit fit = FitPatch(pts, FitOptions());
    EXPECT_EQ(fit.status, FitStatus::kTooFewPoints) << n;
    EXPECT_STREQ(FitStatusName(fit.status), "too_few_points");
    ExpectAllFinite(fit);
  }
  EXPECT_EQ(FitPatch(static_cast<const Eigen::Vector3d*>(nullptr), 0, FitOptions()).status, FitStatus::kTooFewPoints);
}

TEST(FitDegenerate, NonFiniteInput) {
  Rng rng(test::BaseSeed(), 14);
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    for (int coord = 0; coord < 3; ++coord) {
      auto pts = SamplePatch(truth, 50, &rng);
      pts[17][coord] = bad;
      const PatchFit fit = FitPatch(pts, FitOptions());
      EXPECT_EQ(fit.status, FitStatus::kNonFiniteInput);
      ExpectAllFinite(fit);
    }
  }
  // Non-finite point covariances too.
  const auto pts = SamplePatch(truth, 50, &rng);
  std::vector<Eigen::Matrix3d> cov(50, Eigen::Matrix3d::Identity() * 1e-6);
  cov[3](1, 1) = std::numeric_limits<double>::quiet_NaN();
  FitOptions weighted;
  weighted.weighted = true;
  EXPECT_EQ(FitPatch(pts.data(), pts.size(), weighted, cov.data()).status,
            FitStatus::kNonFiniteInput);
}

TEST(FitDegenerate, CoincidentCollinearAndUnderdetermined) {
  Rng rng(test::BaseSeed(), 15);
  // Coincident.
  std::vector<Eigen::Vector3d> same(50, Eigen::Vector3d(0.1, 0.2, 1.3));
  EXPECT_EQ(FitPatch(same, FitOptions()).status, FitStatus::kDegenerate);
  // Coincident up to float rounding.
  std::vector<Eigen::Vector3d> jitter;
  for (int i = 0; i < 50; ++i) jitter.push_back(Eigen::Vector3d(0.1, 0.2, 1.3) + 1e-8 * Eigen::Vector3d::Random());
  EXPECT_EQ(FitPatch(jitter, FitOptions()).status, FitStatus::kDegenerate);
  // Collinear, exactly and with 10 um of noise across a 20 cm line.
  for (double noise : {0.0, 1e-5}) {
    std::vector<Eigen::Vector3d> line;
    for (int i = 0; i < 50; ++i) {
      const double t = rng.Uniform(-0.1, 0.1);
      line.push_back(Eigen::Vector3d(0.3 * t, 0.1 + t, 1.5 - 0.5 * t) +
                     noise * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()));
    }
    const PatchFit fit = FitPatch(line, FitOptions());
    EXPECT_EQ(fit.status, FitStatus::kDegenerate) << noise;
    ExpectAllFinite(fit);
  }
  // Three distinct points repeated: a plane but no quadric.
  std::vector<Eigen::Vector3d> three;
  for (int i = 0; i < 30; ++i)
    three.push_back(i % 3 == 0 ? Eigen::Vector3d(0, 0, 1) : i % 3 == 1 ? Eigen::Vector3d(0.1, 0, 1)
                                                                     : Eigen::Vector3d(0, 0.1, 1));
  EXPECT_EQ(FitPatch(three, FitOptions()).status, FitStatus::kDegenerate);
  // All on one circle (a conic: the quadric graph is not pinned).
  std::vector<Eigen::Vector3d> ring;
  for (int i = 0; i < 40; ++i) {
    const double a = 2 * 3.14159265358979 * i / 40;
    ring.push_back({0.08 * std::cos(a), 0.08 * std::sin(a), 1.0});
  }
  EXPECT_EQ(FitPatch(ring, FitOptions()).status, FitStatus::kDegenerate);
}

// Two layers: a rock edge in front of the ground (a neighbourhood across a depth jump).
std::vector<Eigen::Vector3d> TwoLayers(double gap_m, Rng* rng) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 50; ++i) {
    const double x = rng->Uniform(-0.08, 0.08), y = rng->Uniform(-0.08, 0.08);
    const double z = 1.4 + (x > 0.02 ? gap_m : 0.0);
    pts.push_back({x, y, z});
  }
  return test::AddKinectNoise(pts, rng);
}

TEST(FitDegenerate, DepthJump) {
  Rng rng(test::BaseSeed(), 16);
  // At 1.4 m the axial noise is 2.5 mm: 6 cm is a clear jump, 4 cm borderline.
  for (double gap : {0.06, 0.1, 0.5}) {
    const PatchFit fit = FitPatch(TwoLayers(gap, &rng), FitOptions());
    EXPECT_EQ(fit.status, FitStatus::kDepthJump) << gap;
    EXPECT_STREQ(FitStatusName(fit.status), "depth_jump");
    ExpectAllFinite(fit);
  }
  // A 5 mm step is not a jump (the residual test judges it).
  EXPECT_NE(FitPatch(TwoLayers(0.005, &rng), FitOptions()).status, FitStatus::kDepthJump);
  // A single flying pixel far behind is not a jump either (fewer than 3 points beyond the gap).
  auto pts = TwoLayers(0.0, &rng);
  pts[0].z() += 0.5;
  EXPECT_NE(FitPatch(pts, FitOptions()).status, FitStatus::kDepthJump);
  // A continuous plane seen at 75 deg incidence spans 20 cm of depth without a gap.
  int jumps = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double a = 75.0 * 3.14159265358979 / 180.0;
    const Eigen::Vector3d n(0.0, -std::sin(a), -std::cos(a));
    Patch plane;
    Eigen::Matrix3d R;
    R.col(2) = n;
    R.col(0) = Eigen::Vector3d::UnitX();
    R.col(1) = n.cross(R.col(0));
    plane.r = LogSO3(R);
    plane.c = {0.0, 0.0, 1.5};
    plane.d = {0.1, 0.1};
    const PatchFit fit = FitPatch(test::AddKinectNoise(SamplePatch(plane, 50, &rng), &rng), FitOptions());
    jumps += fit.status == FitStatus::kDepthJump;
  }
  EXPECT_EQ(jumps, 0);
}

// Step 3's test is stated on the sorted depths along the viewing ray of the centroid: a gap of
// at least max(depth_jump_min_gap_m, depth_jump_gap_fraction * range) between consecutive depths
// with at least depth_jump_min_side_points on each side. The fit finds it without sorting; this
// reference sorts. Clusters of random sizes, spreads and gaps around the limit, with the default
// fraction (a few buckets) and a tiny one (the sorting path).
TEST(FitDegenerate, DepthJumpEqualsTheSortedDefinition) {
  Rng rng(test::BaseSeed(), 18);
  int jumps = 0, trials = 0;
  for (double fraction : {0.5, 0.2, 0.001}) {
    FitOptions o;
    o.depth_jump_gap_fraction = fraction;
    o.depth_jump_min_gap_m = fraction < 0.01 ? 0.002 : 0.02;
    for (int trial = 0; trial < 400; ++trial, ++trials) {
      std::vector<Eigen::Vector3d> pts;
      const int clusters = 1 + static_cast<int>(rng.Below(4));
      double z = 1.2;
      for (int c = 0; c < clusters; ++c) {
        const int m = 1 + static_cast<int>(rng.Below(30));
        const double spread = rng.Uniform(0.0, 0.05);
        for (int i = 0; i < m; ++i)
          pts.push_back({rng.Uniform(-0.08, 0.08), rng.Uniform(-0.08, 0.08), z + rng.Uniform(0, spread)});
        z += spread + rng.Uniform(0.0, 0.12);
      }
      if (pts.size() < 10) continue;
      // The reference, along the viewpoint's ray through the centroid (FitOptions::viewpoint 0).
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (const auto& p : pts) m += p;
      m /= static_cast<double>(pts.size());
      const Eigen::Vector3d v = m.normalized();
      std::vector<double> s;
      for (const auto& p : pts) s.push_back((p - m).dot(v));
      std::sort(s.begin(), s.end());
      const double limit = std::max(o.depth_jump_min_gap_m, fraction * (s.back() - s.front()));
      const size_t side = static_cast<size_t>(o.depth_jump_min_side_points);
      bool jump = false;
      for (size_t j = side - 1; j + side < s.size(); ++j) jump |= s[j + 1] - s[j] >= limit;
      jumps += jump;
      EXPECT_EQ(FitPatch(pts, o).status == FitStatus::kDepthJump, jump)
          << "fraction " << fraction << " trial " << trial;
    }
  }
  // Both answers occur often enough for the comparison to mean something.
  EXPECT_GT(jumps, trials / 10);
  EXPECT_LT(jumps, trials * 9 / 10);
}

TEST(FitDegenerate, NotConvergedKeepsOutputsFinite) {
  Rng rng(test::BaseSeed(), 17);
  const Patch truth = test::RandomPatch(SurfaceType::kHyperbolic, &rng);
  FitOptions one;
  one.max_iterations = 1;
  one.max_free_iterations = 1;
  one.center = CenterMode::kFree;
  const PatchFit fit = FitPatch(test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng), one);
  EXPECT_EQ(fit.status, FitStatus::kNotConverged);
  EXPECT_STREQ(FitStatusName(fit.status), "not_converged");
  ExpectAllFinite(fit);
}

// The stopping rules of fit.h step 5 on their own. With the step, gradient and cost rules
// switched off, a solve can only end by running into the floor of double rounding, where no step
// lowers the cost and LM rejects every step up to lambda = 1e32: that is a stall, converged, not
// a failure (and the answer is the minimum).
TEST(FitStopping, ACostThatNoLongerFallsIsConverged) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 27);
  FitOptions off;
  off.center = CenterMode::kCentroidLine;
  off.step_tolerance = 1e-300;
  off.cost_tolerance = 0.0;
  off.gradient_tolerance = 0.0;
  off.max_iterations = 200;
  FitOptions defaults;
  defaults.center = CenterMode::kCentroidLine;
  for (int trial = 0; trial < 50; ++trial) {
    const Patch truth = test::RandomPatch(kAllTypes[trial % 5], &rng);
    const auto pts = test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng);
    const PatchFit floor = FitPatch(pts, off);
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    ASSERT_EQ(floor.status, FitStatus::kOk);
    EXPECT_LT(floor.iterations, 200);
    // The defaults stop earlier, at the same surface to far below its noise.
    const PatchFit fit = FitPatch(pts, defaults);
    ASSERT_TRUE(fit.ok());
    EXPECT_LE(fit.iterations, floor.iterations);
    EXPECT_NEAR(fit.patch.kmin(), floor.patch.kmin(), 1e-3);
    EXPECT_NEAR(fit.patch.kmax(), floor.patch.kmax(), 1e-3);
    EXPECT_LT(test::AngleBetween(fit.patch.Normal(), floor.patch.Normal()), 1e-4);
  }
}

// Kinect depth comes in disparity steps: depth z is quantised to multiples of
// dz = 2.85e-3 z^2 m (1/8 px disparity, 7.5 cm baseline, f = 525 px: 2.9 mm at 1 m, 11 mm at
// 2 m), along the ray. Fits of quantised neighbourhoods must converge like noisy ones.
TEST(FitStopping, DisparityQuantisedNeighbourhoodsConverge) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 28);
  int ok = 0, not_converged = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Patch truth = test::RandomPatch(kAllTypes[trial % 5], &rng);
    std::vector<Eigen::Vector3d> pts;
    for (const auto& p : test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng)) {
      const double step = 2.85e-3 * p.z() * p.z();
      pts.push_back(p * (std::round(p.z() / step) * step / p.z()));
    }
    for (CenterMode mode : {CenterMode::kAuto, CenterMode::kCentroidLine}) {
      FitOptions options;
      options.center = mode;
      const PatchFit fit = FitPatch(pts, options);
      ExpectAllFinite(fit);
      ok += fit.ok();
      not_converged += fit.status == FitStatus::kNotConverged;
    }
  }
  std::printf("disparity-quantised 50-point patches: ok %d, not_converged %d\n", ok, not_converged);
  EXPECT_GE(ok, 0.99 * (ok + not_converged)) << "seed " << seed;
}

TEST(FitDegenerate, HugeAndTinyCoordinatesStayFinite) {
  Rng rng(test::BaseSeed(), 18);
  for (double scale : {1e-3, 1e3, 1e6}) {
    Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
    truth.c *= scale;
    truth.d *= scale;
    truth.k /= scale;
    const PatchFit fit = FitPatch(SamplePatch(truth, 50, &rng), FitOptions());
    ExpectAllFinite(fit);
    EXPECT_TRUE(fit.ok()) << scale;
  }
  // Random garbage: any status, never a NaN.
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<Eigen::Vector3d> pts;
    const int n = 6 + static_cast<int>(rng.Below(60));
    for (int i = 0; i < n; ++i)
      pts.push_back({rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(0.5, 3)});
    FitOptions options;
    options.compute_covariance = trial % 2 == 0;
    options.weighted = trial % 3 == 0;
    ExpectAllFinite(FitPatch(pts, options));
  }
}

TEST(FitOptionsTest, CheckNamesTheField) {
  std::string why;
  EXPECT_TRUE(FitOptions().Check(&why));
  FitOptions o;
  o.curvature_tolerance_per_m = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("curvature_tolerance_per_m"), std::string::npos);
  o = FitOptions();
  o.boundary_probability = 1.0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("boundary_probability"), std::string::npos);
  o = FitOptions();
  o.coverage_cells_per_axis = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("coverage_cells_per_axis"), std::string::npos);
  o = FitOptions();
  o.noise.focal_px = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("noise.focal_px"), std::string::npos);
  ValidationOptions v;
  EXPECT_TRUE(v.Check(&why));
  v.min_curvature_per_m = 30;
  EXPECT_FALSE(v.Check(&why));
  EXPECT_NE(why.find("min_curvature_per_m"), std::string::npos);
}

}  // namespace
}  // namespace trailpatch
