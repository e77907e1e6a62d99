// The analytic terrain: known answers (bowl, dome, trough, saddle), derivatives and curvatures
// against finite differences and an independent normal-curvature sweep, the bounds the renderer
// relies on, the JSON round trip, and errors for bad definitions.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>

#include "synth_test_util.h"
#include "test_util.h"
#include "trailpatch/io/synth_json.h"
#include "trailpatch/synth/terrain.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr double kPi = 3.14159265358979323846;

Terrain OneRock(double height, double a, double b, double theta = 0.0) {
  TerrainDefinition d;
  d.kind = "rocks";
  d.rocks.push_back({0.3, -0.2, a, b, theta, height});
  return Terrain(d);
}

TEST(TerrainTest, FlatIsThePlaneZ0) {
  const Terrain t;
  const SurfaceTruth s = t.Truth(1.7, -3.2);
  EXPECT_EQ(s.point.z(), 0.0);
  EXPECT_EQ(s.normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(s.kmin, 0.0);
  EXPECT_EQ(s.kmax, 0.0);
  EXPECT_EQ(s.slope_deg, 0.0);
}

// Paper sign convention: a rock top (convex) has negative curvatures, a pit (bowl) positive ones.
// At the centre of H (1 - q)^3 the gradient vanishes and Hess = -6 H diag(1/a^2, 1/b^2).
TEST(TerrainTest, RockTopIsConvexPitIsConcave) {
  const double H = 0.1, a = 0.3, b = 0.2;
  const SurfaceTruth top = OneRock(H, a, b).Truth(0.3, -0.2);
  EXPECT_NEAR(top.point.z(), H, 1e-15);
  EXPECT_NEAR(top.kmin, -6 * H / (b * b), 1e-12);
  EXPECT_NEAR(top.kmax, -6 * H / (a * a), 1e-12);
  EXPECT_NEAR(std::abs(top.dir_kmin.y()), 1.0, 1e-12);  // Tightest bend across the minor axis.
  const SurfaceTruth pit = OneRock(-H, a, b).Truth(0.3, -0.2);
  EXPECT_NEAR(pit.kmin, 6 * H / (a * a), 1e-12);
  EXPECT_NEAR(pit.kmax, 6 * H / (b * b), 1e-12);
  EXPECT_GT(pit.kmin, 0);
}

// A bowl z = k r^2 / 2 gives +k: check with the pit's second-order behaviour at its centre and
// with PrincipalCurvatures directly.
TEST(TerrainTest, BowlGivesPlusK) {
  double kmin, kmax;
  PrincipalCurvatures(Eigen::Vector2d::Zero(), 2.5 * Eigen::Matrix2d::Identity(), &kmin, &kmax);
  EXPECT_DOUBLE_EQ(kmin, 2.5);
  EXPECT_DOUBLE_EQ(kmax, 2.5);
  // A tilted cylinder z = g x + k y^2 / 2 at y = 0: curvature k / sqrt(1 + g^2)... along y the
  // first fundamental form is 1, the second k / W: kmax = k / W, kmin = 0.
  const double g = 0.7;
  Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
  H(1, 1) = 3.0;
  PrincipalCurvatures(Eigen::Vector2d(g, 0), H, &kmin, &kmax);
  EXPECT_NEAR(kmin, 0.0, 1e-15);
  EXPECT_NEAR(kmax, 3.0 / std::sqrt(1 + g * g), 1e-14);
}

TEST(TerrainTest, WaveTroughAndSaddle) {
  TerrainDefinition d;
  d.kind = "rocks";
  const double A = 0.03, L = 2.0, k = 2 * kPi / L;
  // Trough of a wave along x at x = 3L/4 (sin = -1): concave across the crests, flat along them.
  d.waves.push_back({A, L, 0.0, 0.0});
  {
    const SurfaceTruth s = Terrain(d).Truth(0.75 * L, 0.4);
    EXPECT_NEAR(s.point.z(), -A, 1e-15);
    EXPECT_NEAR(s.kmax, A * k * k, 1e-12);
    EXPECT_NEAR(s.kmin, 0.0, 1e-12);
    EXPECT_NEAR(std::abs(s.dir_kmax.x()), 1.0, 1e-9);
  }
  // Plus a crest along y at y = L/4: a saddle, kmin = -A k^2, kmax = +A k^2.
  d.waves.push_back({A, L, kPi / 2, 0.0});
  const SurfaceTruth s = Terrain(d).Truth(0.75 * L, 0.25 * L);
  EXPECT_NEAR(s.kmin, -A * k * k, 1e-12);
  EXPECT_NEAR(s.kmax, A * k * k, 1e-12);
}

// The waves' fast sincos against libm over a wide range of arguments.
TEST(TerrainTest, WaveMatchesLibmSine) {
  TerrainDefinition d;
  d.kind = "rocks";
  d.waves.push_back({1.0, 0.37, 0.3, 1.1});
  const Terrain t(d);
  const double k = 2 * kPi / 0.37;
  Rng rng(test::BaseSeed(), 11);
  for (int i = 0; i < 20000; ++i) {
    const double x = rng.Uniform(-3000, 3000), y = rng.Uniform(-50, 50);
    const double arg = k * (std::cos(0.3) * x + std::sin(0.3) * y) + 1.1;
    const TerrainPoint p = t.Evaluate(x, y, true);
    ASSERT_NEAR(p.height_m, std::sin(arg), 1e-13) << "x=" << x << " y=" << y;
    ASSERT_NEAR(p.gradient.x(), k * std::cos(arg) * std::cos(0.3), 1e-11);
  }
}

// Derivatives against central differences, curvatures against an independent sweep of normal
// curvatures II(v, v) / I(v, v) over tangent directions, on random points of every kind.
void CheckAgainstFiniteDifferences(const Terrain& t, uint64_t seed, double x0, double x1) {
  Rng rng(seed, 5);
  const double h = 1e-6;
  for (int i = 0; i < 1500; ++i) {
    const double x = rng.Uniform(x0, x1), y = rng.Uniform(-2.5, 2.5);
    SCOPED_TRACE("seed " + std::to_string(seed) + " point " + std::to_string(i) + " (" +
                 std::to_string(x) + ", " + std::to_string(y) + ")");
    const TerrainPoint p = t.Evaluate(x, y, true);
    ASSERT_EQ(p.height_m, t.Height(x, y));
    const double gx = (t.Height(x + h, y) - t.Height(x - h, y)) / (2 * h);
    const double gy = (t.Height(x, y + h) - t.Height(x, y - h)) / (2 * h);
    ASSERT_NEAR(p.gradient.x(), gx, 1e-6 * (1 + std::abs(gx)));
    ASSERT_NEAR(p.gradient.y(), gy, 1e-6 * (1 + std::abs(gy)));
    const TerrainPoint px1 = t.Evaluate(x + h, y, false), px0 = t.Evaluate(x - h, y, false);
    const TerrainPoint py1 = t.Evaluate(x, y + h, false), py0 = t.Evaluate(x, y - h, false);
    Eigen::Matrix2d Hfd;
    Hfd.col(0) = (px1.gradient - px0.gradient) / (2 * h);
    Hfd.col(1) = (py1.gradient - py0.gradient) / (2 * h);
    const double scale = 1 + p.hessian.norm();
    ASSERT_NEAR((p.hessian - Hfd).norm(), 0.0, 1e-4 * scale);
    ASSERT_EQ(p.hessian(0, 1), p.hessian(1, 0));

    const SurfaceTruth s = t.Truth(x, y);
    const Eigen::Vector3d nfd = Eigen::Vector3d(-gx, -gy, 1).normalized();
    ASSERT_NEAR((s.normal - nfd).norm(), 0.0, 1e-6);
    ASSERT_GT(s.normal.z(), 0.0);
    ASSERT_NEAR(s.normal.norm(), 1.0, 1e-12);
    double kmin_fd, kmax_fd;
    PrincipalCurvatures(Eigen::Vector2d(gx, gy), 0.5 * (Hfd + Hfd.transpose()), &kmin_fd, &kmax_fd);
    ASSERT_NEAR(s.kmin, kmin_fd, 1e-4 * scale);
    ASSERT_NEAR(s.kmax, kmax_fd, 1e-4 * scale);
    // Sweep: normal curvature of the graph along parameter direction v.
    const double W = std::sqrt(1 + p.gradient.squaredNorm());
    double lo = 1e300, hi = -1e300;
    for (int k = 0; k < 1800; ++k) {
      const Eigen::Vector2d v(std::cos(k * kPi / 1800), std::sin(k * kPi / 1800));
      const double I = v.squaredNorm() + std::pow(p.gradient.dot(v), 2);
      const double kn = v.dot(p.hessian * v) / W / I;
      lo = std::min(lo, kn);
      hi = std::max(hi, kn);
    }
    ASSERT_LE(s.kmin, s.kmax);
    ASSERT_NEAR(s.kmin, lo, 1e-5 * scale);
    ASSERT_NEAR(s.kmax, hi, 1e-5 * scale);
    // Principal directions: unit tangents along which the normal curvature is kmin / kmax.
    for (const auto& [dir, kappa] : {std::pair{s.dir_kmin, s.kmin}, std::pair{s.dir_kmax, s.kmax}}) {
      ASSERT_NEAR(dir.norm(), 1.0, 1e-12);
      ASSERT_NEAR(dir.dot(s.normal), 0.0, 1e-12);
      const Eigen::Vector2d v = dir.head<2>();
      const double kn = v.dot(p.hessian * v) / W / (v.squaredNorm() + std::pow(p.gradient.dot(v), 2));
      ASSERT_NEAR(kn, kappa, 1e-6 * scale);
    }
    ASSERT_NEAR(s.slope_deg, std::acos(s.normal.z()) * 180 / kPi, 1e-9);
  }
}

TEST(TerrainTest, DerivativesAndCurvaturesMatchFiniteDifferences) {
  for (const std::string kind : {"rocks", "steps", "slope", "trail"}) {
    SCOPED_TRACE(kind);
    TerrainOptions o;
    o.kind = kind;
    o.x_min_m = -1;
    o.x_max_m = 8;
    o.wave_count = 2;  // Exercise the waves too.
    CheckAgainstFiniteDifferences(Terrain(GenerateTerrain(o, test::BaseSeed())), test::BaseSeed(), 0, 7);
  }
}

// The renderer's correctness rests on these: |grad h| <= SlopeBound(box) and
// ||Hess h||_2 <= HessianBound(box) everywhere in the box.
TEST(TerrainTest, BoxBoundsHold) {
  for (const std::string kind : {"rocks", "steps", "slope", "trail"}) {
    TerrainOptions o;
    o.kind = kind;
    o.x_min_m = -1;
    o.x_max_m = 8;
    o.wave_count = 1;
    const Terrain t(GenerateTerrain(o, test::BaseSeed() + 1));
    Rng rng(test::BaseSeed(), 7);
    for (int b = 0; b < 400; ++b) {
      const double size = rng.Uniform(0.005, 0.5);
      const double x0 = rng.Uniform(0, 7), y0 = rng.Uniform(-2.5, 2.5);
      const double slope = t.SlopeBound(x0, x0 + size, y0, y0 + size);
      const double hess = t.HessianBound(x0, x0 + size, y0, y0 + size);
      // The global bound is the largest sum over the rocks covering one cell, which a large box
      // on the densely packed trail collects more than: there it is checked point by point.
      if (kind != "trail") ASSERT_LE(slope, t.SlopeBound() + 1e-9) << kind << " box " << b;
      for (int k = 0; k < 50; ++k) {
        const TerrainPoint p = t.Evaluate(x0 + rng.Uniform() * size, y0 + rng.Uniform() * size, true);
        ASSERT_LE(p.gradient.norm(), slope * (1 + 1e-9) + 1e-12) << kind << " box " << b;
        ASSERT_LE(p.gradient.norm(), t.SlopeBound() * (1 + 1e-9) + 1e-12) << kind << " box " << b;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(p.hessian);
        ASSERT_LE(es.eigenvalues().cwiseAbs().maxCoeff(), hess * (1 + 1e-9) + 1e-12) << kind << " box " << b;
      }
    }
  }
}

TEST(TerrainTest, IntersectRayKnownAnswers) {
  // Flat ground: t = o_z / -d_z.
  const Terrain flat;
  const Eigen::Vector3d o(0.2, 0.1, 1.3), d = Eigen::Vector3d(1, 0.2, -0.6).normalized();
  double t;
  ASSERT_TRUE(flat.IntersectRay(o, d, 0, 10, &t));
  EXPECT_NEAR(t, 1.3 / 0.6 * Eigen::Vector3d(1, 0.2, -0.6).norm(), 1e-9);
  EXPECT_FALSE(flat.IntersectRay(o, Eigen::Vector3d(1, 0, 0.1).normalized(), 0, 10, &t));
  EXPECT_FALSE(flat.IntersectRay(o, d, 0, 1.0, &t));  // Beyond t_max.
  // A dome in the way: a ray aimed at the ground behind it hits the dome first.
  const Terrain rock = OneRock(0.2, 0.25, 0.25);
  const Eigen::Vector3d cam(-1.0, -0.2, 0.45), ground(1.0, -0.2, 0.0);
  const Eigen::Vector3d dir = (ground - cam).normalized();
  ASSERT_TRUE(rock.IntersectRay(cam, dir, 0, 5, &t));
  EXPECT_LT(t, (ground - cam).norm() - 0.3);
  const Eigen::Vector3d hit = cam + t * dir;
  EXPECT_NEAR(hit.z(), rock.Height(hit.x(), hit.y()), 1e-9);
  EXPECT_LT(hit.x(), 0.3);  // On the near side of the dome.
}

TEST(TerrainTest, GenerateRespectsRangesAndKinds) {
  TerrainOptions o;
  o.kind = "rocks";
  const TerrainDefinition rocks = GenerateTerrain(o, 3);
  EXPECT_EQ(rocks.kind, "rocks");
  EXPECT_GT(rocks.rocks.size(), 100u);
  for (const Rock& r : rocks.rocks) {
    EXPECT_GE(r.radius_major_m, o.rock_radius_min_m);
    EXPECT_LE(r.radius_major_m, o.rock_radius_max_m);
    EXPECT_LE(r.radius_minor_m, r.radius_major_m);
    EXPECT_GE(r.height_m, 0.03);
    EXPECT_LE(r.height_m, 0.25);
  }
  EXPECT_GT(rocks.spline.nx, 0);
  o.kind = "flat";
  const TerrainDefinition flat = GenerateTerrain(o, 3);
  EXPECT_TRUE(flat.rocks.empty() && flat.waves.empty() && flat.steps.empty() && flat.spline.nx == 0);
  o.kind = "slope";
  const TerrainDefinition slope = GenerateTerrain(o, 3);
  EXPECT_NEAR(slope.grade_x, std::tan(10 * kPi / 180), 1e-15);
  EXPECT_LT(slope.rocks.size(), rocks.rocks.size());
  o.kind = "steps";
  const TerrainDefinition steps = GenerateTerrain(o, 3);
  ASSERT_GT(steps.steps.size(), 5u);
  for (size_t i = 1; i < steps.steps.size(); ++i) EXPECT_GT(steps.steps[i].x_m, steps.steps[i - 1].x_m + 0.79);
  // Deterministic in the seed.
  o.kind = "rocks";
  EXPECT_EQ(TerrainDefinitionToJson(GenerateTerrain(o, 3)), TerrainDefinitionToJson(rocks));
  EXPECT_NE(TerrainDefinitionToJson(GenerateTerrain(o, 4)), TerrainDefinitionToJson(rocks));
}

// The trail profile Z(x) + G(x) phi(y): cubic B-splines reproduce quadratics, so controls
// Z_i = k s^2 / 2 (i^2 - 1/3) give Z = k/2 (x - x0)^2 exactly inside the control range (the
// basis has variance 1/3); a constant G_i = c gives the cross-slope c phi(y) with
// phi = y - 2 y^3 / (3 Y^2) + y^5 / (5 Y^4) for |y| <= Y, +-8 Y / 15 beyond.
TEST(TerrainTest, TrailProfileKnownAnswer) {
  TerrainDefinition d;
  d.kind = "trail";
  const double k = 0.8, s = 1.5, c = 0.05, Y = 3.0, x0 = -4.0;
  d.profile.x0_m = x0;
  d.profile.spacing_m = s;
  d.profile.cross_reach_m = Y;
  for (int i = 0; i < 12; ++i) {
    d.profile.heights_m.push_back(0.5 * k * s * s * (i * i - 1.0 / 3));
    d.profile.cross_slopes.push_back(c);
  }
  const Terrain t(d);
  Rng rng(test::BaseSeed(), 31);
  for (int n = 0; n < 2000; ++n) {
    // Cells [1, 10) have all four controls in range.
    const double x = x0 + s * rng.Uniform(1.0, 9.999), y = rng.Uniform(-8, 8);
    const double u = std::clamp(y / Y, -1.0, 1.0);
    const double phi = Y * (u - 2 * std::pow(u, 3) / 3 + std::pow(u, 5) / 5);
    const TerrainPoint p = t.Evaluate(x, y, true);
    ASSERT_NEAR(p.height_m, 0.5 * k * (x - x0) * (x - x0) + c * phi, 1e-12) << x << " " << y;
    ASSERT_NEAR(p.gradient.x(), k * (x - x0), 1e-12);
    ASSERT_NEAR(p.gradient.y(), c * (1 - u * u) * (1 - u * u), 1e-14);
    ASSERT_NEAR(p.hessian(0, 0), k, 1e-11);
    ASSERT_NEAR(p.hessian(0, 1), 0.0, 1e-12);
    ASSERT_NEAR(p.hessian(1, 1), -4 * c * u / Y * (1 - u * u), 1e-14);
  }
  EXPECT_NEAR(t.Evaluate(x0 + 5 * s, 2 * Y, false).height_m, 0.5 * k * 25 * s * s + c * 8 * Y / 15, 1e-12);
  // Beyond the controls the profile levels out (clamped controls): flat far before and after.
  EXPECT_NEAR(t.Evaluate(x0 - 10 * s, 0.3, false).gradient.x(), 0.0, 1e-12);
  EXPECT_NEAR(t.Evaluate(x0 + 20 * s, 0.3, false).gradient.x(), 0.0, 1e-12);
  // Bounds: |grad| <= hypot(D1(Z) + D1(G) Y, max |G|) with D1(Z) = k s (n - 1.5) here.
  EXPECT_LE(std::abs(t.Evaluate(x0 + 9.9 * s, 0, false).gradient.x()), t.SlopeBound());
  EXPECT_LE(t.SlopeBound(), std::hypot(k * s * 10.5 + 1e-9, c) + 1e-9);
}

// Kind "trail": grades and cross-slopes that change along the trail, sharp rock tops, ridges
// (convex across, nearly straight along), concave ground between packed stones, sharp ledges.
TEST(TerrainTest, TrailHasGradesRockTopsRidgesAndConcaveGaps) {
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  TerrainOptions o = test::TerrainOver("trail", 20);
  const TerrainDefinition d = GenerateTerrain(o, seed);
  ASSERT_FALSE(d.profile.empty());
  // Grades along the centre line and cross-slopes from the profile alone.
  TerrainDefinition profile_only;
  profile_only.kind = "trail";
  profile_only.profile = d.profile;
  const Terrain profile(profile_only);
  double grade_max = 0, cross_max = 0, grade_min = 90;
  for (double x = 0; x < 18; x += 0.05) {
    const Eigen::Vector2d g = profile.Evaluate(x, 0, false).gradient;
    grade_max = std::max(grade_max, std::abs(std::atan(g.x())) * 180 / kPi);
    grade_min = std::min(grade_min, std::abs(std::atan(g.x())) * 180 / kPi);
    cross_max = std::max(cross_max, std::abs(std::atan(g.y())) * 180 / kPi);
  }
  // The B-spline rounds the control grades' peaks off a little.
  EXPECT_GE(grade_max, 0.6 * o.trail.grade_max_deg);
  EXPECT_LE(grade_max, o.trail.grade_max_deg + 1e-9);
  EXPECT_LT(grade_min, grade_max - 3.0);  // The grade changes along the trail.
  EXPECT_GE(cross_max, 1.5);
  EXPECT_LE(cross_max, o.trail.cross_slope_max_deg + 1e-9);
  // Ledges: sharp-ish step edges.
  ASSERT_GE(d.steps.size(), 4u);
  for (const StepEdge& e : d.steps) {
    EXPECT_LE(e.width_m, o.trail.ledge_width_max_m);
    EXPECT_GE(std::abs(e.rise_m), o.trail.ledge_rise_min_m);
  }
  // Curvatures on a 1 cm grid of the walking band.
  const Terrain t(d);
  size_t n = 0, tops = 0, ridge = 0, concave = 0;
  for (double x = 0; x < 12; x += 0.01)
    for (double y = -0.5; y <= 0.5; y += 0.01) {
      const SurfaceTruth s = t.Truth(x, y);
      ++n;
      tops += s.kmin <= -15 && s.kmax < 0;                  // Rock tops, radius <= 6.7 cm.
      ridge += s.kmin <= -5 && std::abs(s.kmax) <= 1.0;    // Cylinder-like crests.
      concave += s.kmax >= 5;                               // Between packed stones.
    }
  EXPECT_GT(tops, n / 200) << tops << " of " << n;
  EXPECT_GT(ridge, n / 500) << ridge << " of " << n;
  EXPECT_GT(concave, n / 10) << concave << " of " << n;
  // Ridges are elongated domes: on the crest of each, convex across and nearly straight along.
  size_t crests = 0;
  for (const Rock& r : d.rocks) {
    if (r.radius_minor_m > o.trail.ridge_aspect_max * r.radius_major_m + 1e-12) continue;
    TerrainDefinition one;
    one.kind = "trail";
    one.rocks = {r};
    const SurfaceTruth s = Terrain(one).Truth(r.x_m, r.y_m);
    EXPECT_NEAR(s.kmin, -6 * r.height_m / (r.radius_minor_m * r.radius_minor_m), 1e-9);
    EXPECT_LE(s.kmin, -5.0);
    EXPECT_LT(std::abs(s.kmax), 0.2 * std::abs(s.kmin));
    ++crests;
  }
  EXPECT_GT(crests, 20u);
}

TEST(TerrainTest, TrailGenerationIsDeterministic) {
  TerrainOptions o = test::TerrainOver("trail", 12);
  const Json a = TerrainDefinitionToJson(GenerateTerrain(o, 5));
  EXPECT_EQ(TerrainDefinitionToJson(GenerateTerrain(o, 5)), a);
  EXPECT_NE(TerrainDefinitionToJson(GenerateTerrain(o, 6)), a);
  EXPECT_EQ(a["kind"], "trail");
}

TEST(TerrainTest, TrailOptionErrorsNameTheField) {
  std::string why;
  TerrainOptions o;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.trail.stone_radius_max_m = 0.01;  // Below the minimum.
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("terrain.trail.stone_radius_min_m"), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  try {
    GenerateTerrain(o, 1);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("terrain.trail.stone_radius_min_m"), std::string::npos) << e.what();
  }
  TerrainOptions wide;
  wide.trail.ledge_spacing_min_m = 0.05;  // Closer than 10 ledge widths.
  EXPECT_FALSE(wide.Check(&why));
  EXPECT_NE(why.find("terrain.trail.ledge_spacing_min_m"), std::string::npos) << why;
  TerrainOptions steep;
  steep.trail.grade_max_deg = 60;
  EXPECT_FALSE(steep.Check(&why));
  EXPECT_NE(why.find("terrain.trail.grade_max_deg"), std::string::npos) << why;
  // A definition whose profile lists differ in length.
  TerrainDefinition d;
  d.kind = "trail";
  d.profile.heights_m = {0, 0.1, 0.2};
  d.profile.cross_slopes = {0, 0.1};
  EXPECT_FALSE(d.Check(&why));
  EXPECT_NE(why.find("profile.cross_slopes"), std::string::npos) << why;
  EXPECT_THROW(Terrain{d}, Error);
}

// a and b evaluate bit-identically at 5000 random points of [-3, x_max] x [-4, 4].
void ExpectSameEvaluations(const Terrain& a, const Terrain& b, double x_max, Rng* rng) {
  for (int i = 0; i < 5000; ++i) {
    const double x = rng->Uniform(-3, x_max), y = rng->Uniform(-4, 4);
    const TerrainPoint pa = a.Evaluate(x, y, true), pb = b.Evaluate(x, y, true);
    ASSERT_EQ(pa.height_m, pb.height_m) << "at " << x << ", " << y;
    ASSERT_EQ(pa.gradient, pb.gradient);
    ASSERT_EQ(pa.hessian, pb.hessian);
  }
}

TEST(TerrainTest, JsonRoundTripIsBitExact) {
  TerrainOptions o;
  o.kind = "steps";
  o.wave_count = 2;
  const Terrain t(GenerateTerrain(o, 9));
  const std::string path = test::ScratchDir("terrain_json") + "/terrain.json";
  t.WriteJsonFile(path);
  const Terrain back = Terrain::ReadJsonFile(path);
  Rng rng(1);
  ExpectSameEvaluations(t, back, 25, &rng);
}

// The trail kind (a profile: format_version 2) round-trips bit for bit; a terrain without a
// profile is still written as version 1, byte for byte as before version 2.
TEST(TerrainTest, TrailJsonRoundTripIsBitExactAndVersioned) {
  TerrainOptions o = test::TerrainOver("trail", 15);
  const Terrain t(GenerateTerrain(o, 11));
  const std::string dir = test::ScratchDir("terrain_json_trail");
  t.WriteJsonFile(dir + "/terrain.json");
  const Json j = ReadJsonFile(dir + "/terrain.json");
  EXPECT_EQ(j["format_version"], 2);
  EXPECT_EQ(j["kind"], "trail");
  ASSERT_TRUE(j.contains("profile"));
  const Terrain back = Terrain::ReadJsonFile(dir + "/terrain.json");
  EXPECT_EQ(TerrainToJson(back), TerrainToJson(t));
  Rng rng(test::BaseSeed(), 3);
  ExpectSameEvaluations(t, back, 18, &rng);
  EXPECT_EQ(back.SlopeBound(), t.SlopeBound());
  EXPECT_EQ(back.HessianBound(1, 1.2, -0.1, 0.1), t.HessianBound(1, 1.2, -0.1, 0.1));
  // Without a profile: version 1, no "profile" key.
  o.kind = "rocks";
  const Json rocks = TerrainToJson(Terrain(GenerateTerrain(o, 11)));
  EXPECT_EQ(rocks["format_version"], 1);
  EXPECT_FALSE(rocks.contains("profile"));
}

std::string ErrorOf(const std::string& json_text) {
  const std::string path = test::ScratchDir("terrain_bad") + "/terrain.json";
  std::ofstream(path) << json_text;
  try {
    Terrain::ReadJsonFile(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TerrainTest, BadDefinitionsGiveOneLineErrors) {
  TerrainDefinition d;
  d.kind = "rocks";
  d.rocks.push_back({0, 0, 0.2, 0.1, 0, 0.1});
  Json j = TerrainToJson(Terrain(d));
  {
    Json bad = j;
    bad["rocks"][0].erase("radius_minor_m");
    const std::string e = ErrorOf(bad.dump());
    EXPECT_NE(e.find("rocks[0].radius_minor_m"), std::string::npos) << e;
    EXPECT_NE(e.find("terrain.json"), std::string::npos) << e;
  }
  {
    Json bad = j;
    bad["rocks"][0]["radius_minor_m"] = 0.5;  // Minor > major.
    const std::string e = ErrorOf(bad.dump());
    EXPECT_NE(e.find("radius_minor_m <= radius_major_m"), std::string::npos) << e;
  }
  {
    Json bad = j;
    bad["spline"]["nx"] = 100000000;  // Would be a huge allocation.
    bad["spline"]["ny"] = 100000000;
    const std::string e = ErrorOf(bad.dump());
    EXPECT_NE(e.find("spline"), std::string::npos) << e;
  }
  {
    Json bad = j;
    bad["kind"] = "lava";
    EXPECT_NE(ErrorOf(bad.dump()).find("lava"), std::string::npos);
  }
  {
    Json bad = j;
    bad["format_version"] = 7;
    EXPECT_NE(ErrorOf(bad.dump()).find("format_version"), std::string::npos);
  }
  {
    Json bad = j;  // Version 1 has no profile.
    bad["profile"] = {{"x0_m", 0}, {"spacing_m", 1}, {"cross_reach_m", 4}, {"heights_m", {0, 1}}, {"cross_slopes", {0, 0}}};
    const std::string e = ErrorOf(bad.dump());
    EXPECT_NE(e.find("profile"), std::string::npos) << e;
    bad["format_version"] = 2;  // Version 2 reads it.
    EXPECT_EQ(ErrorOf(bad.dump()), "");
    bad["profile"]["cross_slopes"] = {0};
    EXPECT_NE(ErrorOf(bad.dump()).find("profile.cross_slopes"), std::string::npos);
    bad.erase("profile");  // Version 2 requires it.
    EXPECT_NE(ErrorOf(bad.dump()).find("profile"), std::string::npos);
  }
  {
    Json bad = j;
    bad["rocks"][0]["x_m"] = "near";
    EXPECT_NE(ErrorOf(bad.dump()).find("rocks[0].x_m"), std::string::npos);
  }
  EXPECT_NE(ErrorOf("{\"format\": ").find("invalid JSON"), std::string::npos);
  // Steps closer than 10 widths.
  TerrainDefinition s;
  s.kind = "steps";
  s.steps = {{1.0, 0.1, 0.05}, {1.2, 0.1, 0.05}};
  std::string why;
  EXPECT_FALSE(s.Check(&why));
  EXPECT_NE(why.find("steps[1]"), std::string::npos) << why;
  EXPECT_THROW(Terrain{s}, Error);
}

}  // namespace
}  // namespace trailpatch
