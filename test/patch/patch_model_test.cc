// The patch model on its own (patch.h): surface types and their boundaries, implicit vs explicit
// form, frame changes, boundary functions, sampling, and the exact point-to-paraboloid distance
// against a brute-force search.
#include "trailpatch/patch/patch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/geometry/so3.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

TEST(PatchModel, ClassifySurfaceFollowsTheTable) {
  const double tol = 0.1;
  EXPECT_EQ(ClassifySurface(0.05, -0.09, tol), SurfaceType::kPlane);
  EXPECT_EQ(ClassifySurface(0.05, 3.0, tol), SurfaceType::kCylindric);
  EXPECT_EQ(ClassifySurface(-3.0, 0.0, tol), SurfaceType::kCylindric);
  EXPECT_EQ(ClassifySurface(2.0, 2.05, tol), SurfaceType::kCircular);
  EXPECT_EQ(ClassifySurface(-2.0, -5.0, tol), SurfaceType::kElliptic);
  EXPECT_EQ(ClassifySurface(2.0, 5.0, tol), SurfaceType::kElliptic);
  EXPECT_EQ(ClassifySurface(-2.0, 5.0, tol), SurfaceType::kHyperbolic);
  // The default keeps real rock curvature (0.5 1/m: a 2 m radius boulder) out of plane.
  EXPECT_EQ(ClassifySurface(0.5, 0.8, tol), SurfaceType::kElliptic);
  EXPECT_EQ(BoundaryForSurface(SurfaceType::kCylindric), BoundaryType::kRectangle);
  EXPECT_EQ(BoundaryForSurface(SurfaceType::kCircular), BoundaryType::kCircle);
  for (SurfaceType t : {SurfaceType::kElliptic, SurfaceType::kHyperbolic, SurfaceType::kPlane})
    EXPECT_EQ(BoundaryForSurface(t), BoundaryType::kEllipse);
  for (SurfaceType t : {SurfaceType::kElliptic, SurfaceType::kHyperbolic, SurfaceType::kCylindric,
                        SurfaceType::kCircular, SurfaceType::kPlane}) {
    SurfaceType back;
    ASSERT_TRUE(ParseSurfaceType(SurfaceTypeName(t), &back));
    EXPECT_EQ(back, t);
  }
  for (BoundaryType b : {BoundaryType::kEllipse, BoundaryType::kCircle, BoundaryType::kRectangle}) {
    BoundaryType back;
    ASSERT_TRUE(ParseBoundaryType(BoundaryTypeName(b), &back));
    EXPECT_EQ(back, b);
  }
  SurfaceType s;
  EXPECT_FALSE(ParseSurfaceType("saddle", &s));
  BoundaryType b;
  EXPECT_FALSE(ParseBoundaryType("square", &b));
}

TEST(PatchModel, ExplicitPointsSatisfyTheImplicitFormInBothFrames) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 30);
  for (int trial = 0; trial < 500; ++trial) {
    const Patch p = test::RandomPatch(static_cast<SurfaceType>(trial % 5), &rng);
    const Eigen::Vector2d u = SampleInBoundary(p, &rng);
    ASSERT_TRUE(p.Contains(u)) << "seed " << seed;
    const Eigen::Vector3d w = p.ExplicitWorld(u);
    EXPECT_NEAR(p.ImplicitLocal(p.ExplicitLocal(u)), 0.0, 1e-15);
    EXPECT_NEAR(p.ImplicitWorld(w), 0.0, 1e-12);
    EXPECT_LT((p.ToLocal(w).head<2>() - u).norm(), 1e-12);
    EXPECT_LT((p.ToWorld(p.ToLocal(w)) - w).norm(), 1e-12);
    // Sign: points on the normal's (sensor's) side are negative (Eq. 1 as printed).
    EXPECT_LT(p.ImplicitWorld(w + 0.01 * p.Normal()), 0.0);
    EXPECT_GT(p.ImplicitWorld(w - 0.01 * p.Normal()), 0.0);
  }
}

TEST(PatchModel, BoundaryFunctionAndArea) {
  Patch p;
  p.d = {0.2, 0.1};
  p.boundary = BoundaryType::kEllipse;
  EXPECT_DOUBLE_EQ(p.BoundaryFunction({0.2, 0.0}), 0.0);
  EXPECT_DOUBLE_EQ(p.BoundaryFunction({0.0, 0.0}), -1.0);
  EXPECT_TRUE(p.Contains({0.1, 0.05}));
  EXPECT_FALSE(p.Contains({0.15, 0.08}));
  EXPECT_NEAR(p.Area(), 3.14159265358979 * 0.02, 1e-12);
  p.boundary = BoundaryType::kRectangle;
  EXPECT_TRUE(p.Contains({0.15, 0.08}));
  EXPECT_FALSE(p.Contains({0.21, 0.0}));
  EXPECT_DOUBLE_EQ(p.Area(), 0.08);
  // A zero half-size admits only its axis; never NaN.
  p.d = {0.0, 0.1};
  EXPECT_TRUE(p.Contains({0.0, 0.05}));
  EXPECT_FALSE(p.Contains({1e-9, 0.0}));
  EXPECT_EQ(p.BoundaryFunction({1e-9, 0.0}), std::numeric_limits<double>::infinity());
  std::string why;
  p.boundary = BoundaryType::kCircle;
  EXPECT_FALSE(p.Check(&why));
  EXPECT_NE(why.find("circle"), std::string::npos);
  p.d = {0.1, 0.1};
  EXPECT_TRUE(p.Check(&why));
  p.c.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(p.Check(&why));
  EXPECT_EQ(why.rfind("center", 0), 0u);
}

TEST(PatchModel, SamplingIsUniformOverTheBoundary) {
  Rng rng(test::BaseSeed(), 31);
  for (BoundaryType b : {BoundaryType::kEllipse, BoundaryType::kRectangle}) {
    Patch p;
    p.boundary = b;
    p.d = {0.2, 0.1};
    // Uniform: the fraction in the inner half-size region is its area fraction (1/4).
    int inner = 0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d u = SampleInBoundary(p, &rng);
      ASSERT_TRUE(p.Contains(u));
      Patch half = p;
      half.d = p.d / 2;
      inner += half.Contains(u);
    }
    EXPECT_NEAR(inner / static_cast<double>(n), 0.25, 0.01) << BoundaryTypeName(b);
  }
}

// Brute force: the distance from q to the surface over a fine grid of u, refined by a local
// search, as an independent check of the Lagrange/Newton solution.
double BruteDistance(const Eigen::Vector2d& k, const Eigen::Vector3d& q) {
  auto dist2 = [&](double x, double y) {
    const Eigen::Vector3d s(x, y, 0.5 * (k.x() * x * x + k.y() * y * y));
    return (s - q).squaredNorm();
  };
  double bx = q.x(), by = q.y(), best = dist2(bx, by);
  const double span = 0.5;
  for (int i = -200; i <= 200; ++i) {
    for (int j = -200; j <= 200; ++j) {
      const double x = q.x() + span * i / 200.0, y = q.y() + span * j / 200.0;
      const double d = dist2(x, y);
      if (d < best) best = d, bx = x, by = y;
    }
  }
  for (double h = span / 200.0; h > 1e-13; h *= 0.5) {
    bool moved = true;
    while (moved) {
      moved = false;
      for (const auto& step : {Eigen::Vector2d(h, 0), Eigen::Vector2d(-h, 0), Eigen::Vector2d(0, h),
                               Eigen::Vector2d(0, -h)}) {
        const double d = dist2(bx + step.x(), by + step.y());
        if (d < best) best = d, bx += step.x(), by += step.y(), moved = true;
      }
    }
  }
  return std::sqrt(best);
}

TEST(PatchModel, DistanceToParaboloidMatchesBruteForce) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 32);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector2d k(rng.Uniform(-15, 15), trial % 4 == 0 ? 0.0 : rng.Uniform(-15, 15));
    // Points up to 10 cm off the surface over a 10 cm patch (inside and far outside the
    // curvature centres).
    const Eigen::Vector3d q(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(-0.15, 0.15));
    Eigen::Vector3d closest;
    const double d = DistanceToParaboloid(k, q, &closest);
    const double brute = BruteDistance(k, q);
    ASSERT_TRUE(std::isfinite(d));
    EXPECT_NEAR(d, brute, 1e-9) << "seed " << seed << " trial " << trial;
    EXPECT_NEAR((q - closest).norm(), d, 1e-12);
    EXPECT_NEAR(0.5 * (k.x() * closest.x() * closest.x() + k.y() * closest.y() * closest.y()),
                closest.z(), 1e-12);
  }
  // Exact cases: on the surface, over the vertex, a plane, and the ring of a sphere-like bowl
  // seen from beyond its centre of curvature (closest points form a circle off the axis).
  EXPECT_NEAR(DistanceToParaboloid({3, -2}, {0.1, 0.2, 0.5 * (3 * 0.01 - 2 * 0.04)}), 0.0, 1e-15);
  EXPECT_NEAR(DistanceToParaboloid({3, 4}, {0, 0, -0.01}), 0.01, 1e-15);
  EXPECT_NEAR(DistanceToParaboloid({0, 0}, {0.3, -0.2, 0.02}), 0.02, 1e-15);
  const double k = 10.0, h = 0.3;  // q on the axis, above the centre of curvature (0.1).
  const double ring = DistanceToParaboloid({k, k}, {0, 0, h});
  EXPECT_NEAR(ring, BruteDistance({k, k}, {0, 0, h}), 1e-9);
  EXPECT_LT(ring, h);
}

// PatchBoundary: a closed counter-clockwise polyline on the surface, on the boundary.
TEST(PatchModel, BoundaryPolylineLiesOnTheBoundaryAndTheSurface) {
  Rng rng(test::BaseSeed(), 49);
  for (SurfaceType type : {SurfaceType::kElliptic, SurfaceType::kCylindric, SurfaceType::kCircular}) {
    const Patch p = test::RandomPatch(type, &rng);
    const std::vector<Eigen::Vector3d> rim = PatchBoundary(p, 72);
    ASSERT_EQ(rim.size(), 72u) << SurfaceTypeName(type);  // Rectangle: 4 sides of 72 / 4.
    double area2 = 0.0;  // Twice the signed area of the local polygon: > 0 counter-clockwise.
    for (size_t i = 0; i < rim.size(); ++i) {
      const Eigen::Vector3d q = p.ToLocal(rim[i]);
      const Eigen::Vector3d r = p.ToLocal(rim[(i + 1) % rim.size()]);
      EXPECT_NEAR(p.BoundaryFunction(q.head<2>()), 0.0, 1e-9);
      EXPECT_NEAR(p.ImplicitLocal(q), 0.0, 1e-9);
      area2 += q.x() * r.y() - r.x() * q.y();
    }
    EXPECT_GT(area2, 0.0);
  }
}

}  // namespace
}  // namespace trailpatch
