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

constexpr SurfaceType kCurvedTypes[] = {SurfaceType::kElliptic, SurfaceType::kHyperbolic,
                                        SurfaceType::kCylindric, SurfaceType::kCircular,
                                        SurfaceType::kPlane};

// Noise-free paraboloids, the anchor on the ray through the true vertex (at another depth): the
// fit is the truth, the vertex exactly where that ray meets the surface, with and without the
// Gaussian kernel.
TEST(RayFit, NoiseFreeWithTheAnchorOnTheVertexRayIsExact) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 31);
  for (double kernel : {0.0, 0.025}) {
    FitOptions o = AccurateFitOptions();
    o.ray_kernel_m = kernel;
    for (SurfaceType type : kCurvedTypes)
      for (int trial = 0; trial < 100; ++trial) {
        const Patch truth = test::RandomPatch(type, &rng);
        const auto points = SamplePatch(truth, 50, &rng);
        const Eigen::Vector3d anchor = truth.c * (0.5 + rng.Uniform());  // Same ray, any depth.
        const PatchFit fit = FitPatch(points.data(), points.size(), o, nullptr, &anchor);
        SCOPED_TRACE(::testing::Message() << "seed " << seed << " kernel " << kernel << " type "
                                          << SurfaceTypeName(type) << " trial " << trial);
        ASSERT_EQ(fit.status, FitStatus::kOk);
        EXPECT_EQ(fit.patch.surface, type);
        EXPECT_LT((fit.patch.c - truth.c).norm(), 1e-7);
        EXPECT_LT(test::AngleBetween(fit.patch.Normal(), truth.Normal()), 1e-6);
        EXPECT_NEAR(fit.patch.kmin(), truth.kmin(), 1e-5 * std::max(1.0, std::abs(truth.kmin())));
        EXPECT_NEAR(fit.patch.kmax(), truth.kmax(), 1e-5 * std::max(1.0, std::abs(truth.kmax())));
        EXPECT_LT(fit.residual_rms_m, 1e-9);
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

// The covariance of a ray fit: the vertex varies only along the ray; rank 6 (5 when circular).
TEST(RayFit, CovarianceMovesTheVertexAlongTheRayOnly) {
  Rng rng(test::BaseSeed(), 33);
  FitOptions o = AccurateFitOptions();
  o.compute_covariance = true;
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const auto points = test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng);
  const PatchFit fit = FitPatch(points.data(), points.size(), o, nullptr, &truth.c);
  ASSERT_TRUE(fit.has_covariance);
  EXPECT_EQ(fit.covariance_rank, 6);
  const Eigen::Matrix3d cc = fit.covariance.bottomRightCorner<3, 3>();
  const Eigen::Vector3d u = truth.c.normalized();
  const Eigen::Matrix3d across = (Eigen::Matrix3d::Identity() - u * u.transpose());
  EXPECT_LT((across * cc * across).norm(), 1e-12 * std::max(1e-30, cc.norm()) + 1e-20);
  EXPECT_GT(u.dot(cc * u), 0.0);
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
}

}  // namespace
}  // namespace trailpatch
