// CenterMode::kRay (issue 13): the vertex on the viewing ray through an anchor point.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr const auto& kCurvedTypes = test::kAllSurfaceTypes;

// Noise-free paraboloids, the anchor on the ray through the true vertex (at another depth): the
// fit is the truth, the vertex exactly where that ray meets the surface, with and without the
// Gaussian kernel, for the paraboloid's LM solve (surface order 2) and the jets (3, 4).
TEST(RayFit, NoiseFreeWithTheAnchorOnTheVertexRayIsExact) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 31);
  for (int order : {2, 3, 4})
  for (double kernel : {0.0, 0.03}) {
    FitOptions o = AccurateFitOptions();
    o.ray_kernel_m = kernel;
    o.surface_order = order;
    for (SurfaceType type : kCurvedTypes)
      for (int trial = 0; trial < 100; ++trial) {
        const Patch truth = test::RandomPatch(type, &rng);
        const auto points = SamplePatch(truth, 50, &rng);
        const Eigen::Vector3d anchor = truth.c * (0.5 + rng.Uniform());  // Same ray, any depth.
        const PatchFit fit = FitPatch(points.data(), points.size(), o, nullptr, &anchor);
        SCOPED_TRACE(::testing::Message() << "seed " << seed << " order " << order << " kernel "
                                          << kernel << " type " << SurfaceTypeName(type)
                                          << " trial " << trial);
        ASSERT_EQ(fit.status, FitStatus::kOk);
        EXPECT_EQ(fit.patch.surface, type);
        EXPECT_LT((fit.patch.c - truth.c).norm(), 1e-7);
        EXPECT_LT(test::AngleBetween(fit.patch.Normal(), truth.Normal()), 1e-6);
        EXPECT_NEAR(fit.patch.kmin(), truth.kmin(), 1e-5 * std::max(1.0, std::abs(truth.kmin())));
        EXPECT_NEAR(fit.patch.kmax(), truth.kmax(), 1e-5 * std::max(1.0, std::abs(truth.kmax())));
        // The cubic jet's second pass leaves O(tilt^2) of the quartic it lacks (a paraboloid
        // tilted from the jet's frame is no cubic graph): at most ~0.1 um here.
        EXPECT_LT(fit.residual_rms_m, order == 3 ? 1e-6 : 1e-9);
        EXPECT_FALSE(fit.center_on_centroid_line);
      }
  }
}

// Off the vertex (a spot on the side of a sphere, where a paraboloid is the osculating surface
// only approximately): the vertex stays on the anchor's ray and on the surface, where the
// centroid-line model puts it centimetres away.
TEST(RayFit, TheVertexStaysOnTheAnchorsRayOnAOneSidedNeighbourhood) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 32);
  const double R = 0.12;  // Sphere radius [m]: a rock top of curvature -8.3 1/m.
  const Eigen::Vector3d centre(0.0, 0.2, 1.6);
  // The spot: 35 deg off the sphere's top as seen from the sensor; points of the sphere within
  // 10 cm of it, only on the side the sensor sees and only beyond it (one-sided).
  const Eigen::Vector3d up = -centre.normalized();
  const Eigen::Vector3d side = up.cross(Eigen::Vector3d::UnitX()).normalized();
  const double a = 35.0 * M_PI / 180.0;
  const Eigen::Vector3d spot = centre + R * (std::cos(a) * up + std::sin(a) * side);
  std::vector<Eigen::Vector3d> pts;
  while (pts.size() < 50) {
    Eigen::Vector3d d;
    for (int i = 0; i < 3; ++i) d[i] = rng.Normal();
    d.normalize();
    const Eigen::Vector3d p = centre + R * d;
    if ((p - spot).norm() > 0.1 || d.dot(-p.normalized()) < 0.2) continue;  // Seen, near the spot.
    if ((p - spot).dot(side) < -0.01) continue;  // One-sided.
    pts.push_back(p);
  }
  const Eigen::Vector3d u = spot.normalized();
  FitOptions ray = AccurateFitOptions();
  const PatchFit fr = FitPatch(pts.data(), pts.size(), ray, nullptr, &spot);
  ASSERT_EQ(fr.status, FitStatus::kOk);
  EXPECT_LT((fr.patch.c - fr.patch.c.dot(u) * u).norm(), 1e-9) << "the vertex is on the ray";
  EXPECT_LT(std::abs((fr.patch.c - centre).norm() - R), 5e-4) << "and on the sphere";
  const Eigen::Vector3d n_true = (spot - centre).normalized();
  EXPECT_LT(test::AngleBetween(fr.patch.Normal(), n_true), 3.0 * M_PI / 180.0);
  FitOptions line;
  line.center = CenterMode::kCentroidLine;
  const PatchFit fl = FitPatch(pts.data(), pts.size(), line);
  ASSERT_EQ(fl.status, FitStatus::kOk);
  EXPECT_GT((fl.patch.c - spot).norm(), 0.02) << "the centroid line leaves the spot";
}

// The covariance of a ray fit: the vertex varies only along the ray; rank 6 (5 when circular),
// the jets' higher-order terms not counted. The jet's extra unknowns cost variance: its normal
// variance is larger than the paraboloid's on the same points.
TEST(RayFit, CovarianceMovesTheVertexAlongTheRayOnly) {
  Rng rng(test::BaseSeed(), 33);
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const auto points = test::AddKinectNoise(SamplePatch(truth, 100, &rng), &rng);
  double normal_variance[5] = {0, 0, 0, 0, 0};
  for (int order : {2, 3, 4}) {
    SCOPED_TRACE(::testing::Message() << "order " << order);
    FitOptions o = AccurateFitOptions();
    o.compute_covariance = true;
    o.surface_order = order;
    const PatchFit fit = FitPatch(points.data(), points.size(), o, nullptr, &truth.c);
    ASSERT_EQ(fit.status, FitStatus::kOk);
    ASSERT_TRUE(fit.has_covariance);
    EXPECT_EQ(fit.covariance_rank, 6);
    const Eigen::Matrix3d cc = fit.covariance.bottomRightCorner<3, 3>();
    const Eigen::Vector3d u = truth.c.normalized();
    const Eigen::Matrix3d across = (Eigen::Matrix3d::Identity() - u * u.transpose());
    EXPECT_LT((across * cc * across).norm(), 1e-12 * std::max(1e-30, cc.norm()) + 1e-20);
    EXPECT_GT(u.dot(cc * u), 0.0);
    normal_variance[order] = fit.NormalCovariance().trace();
    EXPECT_GT(normal_variance[order], 0.0);
  }
  EXPECT_GT(normal_variance[3], normal_variance[2]);
  EXPECT_GT(normal_variance[4], normal_variance[2]);
}

// Why the jets exist: a surface whose curvature changes across the patch, z = 1/2 (kx x^2 +
// ky y^2) + cubic + quartic terms in its frame at the vertex (a stone's flank: the curvature
// grows by several 1/m over 5 cm). Noise-free and seen from the side, with the anchor on the
// vertex's ray: the quartic jet gives the vertex's normal and curvatures to within what its
// second pass leaves (it is fitted in the first jet's frame, where the surface is quartic only
// up to that frame's tilt: ~1e-5 rad, ~1e-4 1/m), while the paraboloid (order 2, same kernel)
// is tilted by degrees and its curvature biased by the terms it lacks.
TEST(RayFit, TheQuarticJetIsExactWhereTheCurvatureChangesAndTheParaboloidIsNot) {
  Rng rng(test::BaseSeed(), 35);
  const Eigen::Vector3d c(0.15, 0.25, 1.6);  // Vertex [m], camera frame.
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.6, -1.0).normalized();  // Toward the sensor.
  Eigen::Matrix3d R;
  R.col(2) = n;
  R.col(0) = (Eigen::Vector3d::UnitX() - n.x() * n).normalized();
  R.col(1) = n.cross(R.col(0));
  const double kx = -6.0, ky = -3.0;  // [1/m] At the vertex.
  const double a3[4] = {-25.0, 10.0, -8.0, 15.0};            // x^3, x^2 y, x y^2, y^3 [1/m^2]
  const double a4[5] = {60.0, -20.0, 40.0, 10.0, 30.0};      // x^4 ... y^4 [1/m^3]
  auto height = [&](double x, double y) {
    return 0.5 * (kx * x * x + ky * y * y) + a3[0] * x * x * x + a3[1] * x * x * y +
           a3[2] * x * y * y + a3[3] * y * y * y + a4[0] * x * x * x * x +
           a4[1] * x * x * x * y + a4[2] * x * x * y * y + a4[3] * x * y * y * y +
           a4[4] * y * y * y * y;
  };
  std::vector<Eigen::Vector3d> pts;
  while (pts.size() < 100) {
    const double x = rng.Uniform(-0.08, 0.08), y = rng.Uniform(-0.08, 0.08);
    if (x * x + y * y > 0.08 * 0.08) continue;
    pts.push_back(c + R * Eigen::Vector3d(x, y, height(x, y)));
  }
  FitOptions jet = AccurateFitOptions();
  ASSERT_EQ(jet.surface_order, 4);
  const PatchFit fj = FitPatch(pts.data(), pts.size(), jet, nullptr, &c);
  ASSERT_EQ(fj.status, FitStatus::kOk);
  EXPECT_EQ(fj.iterations, 0) << "a jet, no LM";
  EXPECT_LT((fj.patch.c - c).norm(), 1e-7);
  EXPECT_LT(test::AngleBetween(fj.patch.Normal(), n), 2e-5);
  EXPECT_NEAR(fj.patch.kmin(), kx, 1e-3);
  EXPECT_NEAR(fj.patch.kmax(), ky, 1e-3);
  FitOptions parab = jet;
  parab.surface_order = 2;
  const PatchFit fp = FitPatch(pts.data(), pts.size(), parab, nullptr, &c);
  ASSERT_EQ(fp.status, FitStatus::kOk);
  EXPECT_GT(test::AngleBetween(fp.patch.Normal(), n), 0.5 * M_PI / 180.0);
  EXPECT_GT(std::abs(fp.patch.kmin() - kx) + std::abs(fp.patch.kmax() - ky), 0.5);
}

// fit.robust_c: flying pixels (the depth a Kinect reports between a stone's edge and the ground
// behind it, anywhere along the ray) inside the neighbourhood are no part of the surface under the
// foot. The quartic jet alone bends toward them; with Tukey weights from the first jet's residuals
// the second jet describes the surface the ray meets. The truth: a paraboloid (kmin -8, kmax -3
// 1/m) seen 40 deg off its normal, 1 mm noise, 100 points, 8 of them moved 1-5 cm along their
// rays toward the sensor.
TEST(RayFit, RobustJetIgnoresFlyingPixels) {
  const double kx = -8.0, ky = -3.0, deg = 180.0 / M_PI;
  const Eigen::Vector3d c(0.05, -0.1, 1.6);  // Vertex [m], camera frame.
  // The normal toward the sensor, 40 deg off the viewing direction.
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(40.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * -c.normalized());
  Eigen::Matrix3d R;
  R.col(2) = n;
  R.col(0) = (Eigen::Vector3d::UnitX() - n.x() * n).normalized();
  R.col(1) = n.cross(R.col(0));
  FitOptions robust = AccurateFitOptions();
  ASSERT_EQ(robust.robust_c, 3.0);
  FitOptions plain = robust;
  plain.robust_c = 0.0;
  // Sum of the normal error [deg] and both curvature errors [1/m].
  auto error = [&](const PatchFit& f) {
    return test::AngleBetween(f.patch.Normal(), n) * deg + std::abs(f.patch.kmin() - kx) +
           std::abs(f.patch.kmax() - ky);
  };
  std::vector<double> robust_err, plain_err, robust_vertex;
  for (int trial = 0; trial < 20; ++trial) {
    Rng rng(test::BaseSeed(), 3600 + trial);
    std::vector<Eigen::Vector3d> pts;
    while (pts.size() < 100) {
      const double x = rng.Uniform(-0.09, 0.09), y = rng.Uniform(-0.09, 0.09);
      if (x * x + y * y > 0.09 * 0.09) continue;
      const double z = 0.5 * (kx * x * x + ky * y * y) + 0.001 * rng.Normal();
      pts.push_back(c + R * Eigen::Vector3d(x, y, z));
    }
    for (int i = 0; i < 8; ++i) pts[i] *= 1.0 - rng.Uniform(0.01, 0.05) / pts[i].norm();
    const PatchFit fr = FitPatch(pts.data(), pts.size(), robust, nullptr, &c);
    const PatchFit fp = FitPatch(pts.data(), pts.size(), plain, nullptr, &c);
    ASSERT_EQ(fr.status, FitStatus::kOk);
    ASSERT_EQ(fp.status, FitStatus::kOk);
    robust_err.push_back(error(fr));
    plain_err.push_back(error(fp));
    robust_vertex.push_back((fr.patch.c - c).norm());
    EXPECT_LT(robust_vertex.back(), 0.005) << trial;  // Every time within 5 mm of the ray's hit.
  }
  std::sort(robust_err.begin(), robust_err.end());
  std::sort(plain_err.begin(), plain_err.end());
  std::sort(robust_vertex.begin(), robust_vertex.end());
  // Medians over the trials: the vertex within 1 mm, the errors within what 1 mm noise alone
  // leaves (1-2 deg + 1/m without any flying pixel) and well below the plain jet's (why the
  // option exists: measured ~4 times).
  EXPECT_LT(robust_vertex[10], 0.001);
  EXPECT_LT(robust_err[10], 2.5);
  EXPECT_GT(plain_err[10], 2.0 * robust_err[10])
      << "plain " << plain_err[10] << " robust " << robust_err[10];
  FitOptions neg = robust;
  neg.robust_c = -1.0;
  std::string why;
  EXPECT_FALSE(neg.Check(&why));
  EXPECT_NE(why.find("robust_c"), std::string::npos) << why;
}

TEST(RayFit, ANonFiniteAnchorIsNonFiniteInputAndOtherModesIgnoreTheAnchor) {
  Rng rng(test::BaseSeed(), 34);
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const auto points = SamplePatch(truth, 50, &rng);
  const Eigen::Vector3d bad(NAN, 0, 1);
  EXPECT_EQ(FitPatch(points.data(), points.size(), AccurateFitOptions(), nullptr, &bad).status,
            FitStatus::kNonFiniteInput);
  const Eigen::Vector3d elsewhere(0.3, -0.2, 1.0);
  const PatchFit with = FitPatch(points.data(), points.size(), FitOptions(), nullptr, &elsewhere);
  const PatchFit without = FitPatch(points.data(), points.size(), FitOptions());
  EXPECT_EQ(with.patch.c, without.patch.c);  // kAuto: the anchor plays no part.
  FitOptions neg = AccurateFitOptions();
  neg.ray_kernel_m = -1;
  std::string why;
  EXPECT_FALSE(neg.Check(&why));
  EXPECT_NE(why.find("ray_kernel_m"), std::string::npos) << why;
  for (int order : {1, 5}) {
    FitOptions bad = AccurateFitOptions();
    bad.surface_order = order;
    EXPECT_FALSE(bad.Check(&why));
    EXPECT_NE(why.find("fit.surface_order must be in 2..4"), std::string::npos) << why;
  }
  FitOptions jet_off_ray;  // kAuto with a jet: the free vertex fits the paraboloid alone.
  jet_off_ray.surface_order = 3;
  EXPECT_FALSE(jet_off_ray.Check(&why));
  EXPECT_NE(why.find("needs center ray"), std::string::npos) << why;
}

}  // namespace
}  // namespace trailpatch
