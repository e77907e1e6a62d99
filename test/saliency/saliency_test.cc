// Stages II-III: the fixation point (step 5), seeds (step 6), DoN / DoNG (steps 8-9) with known
// answers, per-step counts, and EvaluatePixel agreeing with ComputeSaliency.
#include "trailpatch/saliency/saliency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "scenes.h"
#include "test_util.h"
#include "trailpatch/saliency/downsample.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

const Intrinsics kDown = DownsampleIntrinsics(Intrinsics{});

Eigen::Vector3d GravityPitchedDown(double pitch_deg) {
  const double p = pitch_deg * M_PI / 180;
  return {0, std::cos(p), std::sin(p)};
}

TEST(Fixation, KnownAnswerForACameraPitched45DegDown) {
  const Eigen::Vector3d g = GravityPitchedDown(45);
  const Eigen::Vector3d f = FixationPoint(g, FixationOptions{});
  const double s = std::sqrt(0.5);
  // f = 1.0 (0, s, s) + 1.2 (0, -s, s): ahead along the ground, 1 m below the camera.
  EXPECT_NEAR(f.x(), 0.0, 1e-12);
  EXPECT_NEAR(f.y(), -0.2 * s, 1e-12);
  EXPECT_NEAR(f.z(), 2.2 * s, 1e-12);
  EXPECT_NEAR(f.dot(g), 1.0, 1e-12);                                 // l_d below the camera,
  EXPECT_NEAR((f - f.dot(g) * g).norm(), 1.2, 1e-12);                // l_f away horizontally,
  EXPECT_GT((f - f.dot(g) * g).dot(Eigen::Vector3d(0, 0, 1)), 0.0);  // in front.
}

TEST(Fixation, PointsAheadForAnyPitchAndRoll) {
  Rng rng(test::BaseSeed(), 31);
  for (int i = 0; i < 100; ++i) {
    const double pitch = rng.Uniform(0.1, 1.4), roll = rng.Uniform(-0.5, 0.5);
    const Eigen::Vector3d g =
        (Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()) * GravityPitchedDown(pitch * 180 / M_PI))
            .normalized();
    const Eigen::Vector3d f = FixationPoint(g, FixationOptions{});
    const Eigen::Vector3d horizontal = f - f.dot(g) * g;
    EXPECT_NEAR(f.dot(g), 1.0, 1e-9);
    // The paper's [1 0 0] x g is not normalised: with camera roll (g_x != 0) the forward offset
    // is l_f |[1 0 0] x g| = l_f sqrt(1 - g_x^2). We keep the formula as printed.
    EXPECT_NEAR(horizontal.norm(), 1.2 * std::sqrt(1 - g.x() * g.x()), 1e-9);
    EXPECT_GT(horizontal.z(), 0.0);  // Forward means the camera's viewing side.
  }
}

TEST(Fixation, BadGravityIsAnError) {
  EXPECT_THROW(FixationPoint(Eigen::Vector3d(0, 2, 0), FixationOptions{}), Error);
  EXPECT_THROW(FixationPoint(Eigen::Vector3d::Constant(NAN), FixationOptions{}), Error);
  FixationOptions o;
  o.roi_radius_m = 0;
  EXPECT_FALSE(o.Check());
}

// The ground as D sees it: a plane 1 m below a camera pitched 40 deg down, tilted by tilt_deg
// about the camera's x axis (so its slope relative to gravity is tilt_deg).
DepthImage TiltedGround(double tilt_deg, double noise_m, Rng* rng) {
  const Eigen::Vector3d g = GravityPitchedDown(40);
  const Eigen::Vector3d up =
      Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d::UnitX()) * -g;
  DepthImage d = test::PlaneDepth(kDown, up, -1.0, 6.0);  // up . p = -1: 1 m below the camera.
  if (noise_m > 0) test::AddNoise(&d, noise_m, rng);
  return d;
}

TEST(Saliency, SeedsArePointsWithinRofTheFixationPoint) {
  Rng rng(test::BaseSeed(), 32);
  const DepthImage d = TiltedGround(5, 0.002, &rng);
  const OrganizedCloud c = BackProject(d, kDown);
  const Eigen::Vector3d g = GravityPitchedDown(40);
  const SaliencyResult r = ComputeSaliency(c, kDown, g);
  const Eigen::Vector3f f = FixationPoint(g, FixationOptions{}).cast<float>();
  size_t expected = 0, valid = 0;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      if (!std::isfinite(c.at(u, v).z())) continue;
      ++valid;
      expected += (c.at(u, v) - f).squaredNorm() <= 0.49f;
    }
  ASSERT_GT(expected, 10000u);
  EXPECT_EQ(r.seeds.size(), expected);
  EXPECT_EQ(r.counts.valid_points, static_cast<int>(valid));
  EXPECT_EQ(r.counts.roi_seeds, static_cast<int>(expected));
  for (const Seed& s : r.seeds) {
    EXPECT_LE(s.fixation_distance_m, 0.7f + 1e-6f);
    EXPECT_EQ(s.point, c.at(s.pixel.x(), s.pixel.y()));
  }
  const SaliencyCounts& n = r.counts;
  EXPECT_EQ(n.roi_seeds, n.no_normal + n.removed_don + n.removed_dong + n.kept);
  EXPECT_EQ(static_cast<int>(r.kept.size()), n.kept);
}

TEST(Saliency, PlaneTilted20DegHasDong20AndDon0) {
  Rng rng(test::BaseSeed(), 33);
  const DepthImage d = TiltedGround(20, 0.0, &rng);
  const OrganizedCloud c = BackProject(d, kDown);
  const SaliencyResult r = ComputeSaliency(c, kDown, GravityPitchedDown(40));
  ASSERT_GT(r.seeds.size(), 5000u);
  int measured = 0;
  for (const Seed& s : r.seeds) {
    if (s.fate == SeedFate::kNoNormal) continue;  // Only at the image border.
    ++measured;
    EXPECT_NEAR(s.dong_deg, 20.0f, 0.05f);
    EXPECT_LT(s.don_deg, 0.05f);
    EXPECT_EQ(s.fate, SeedFate::kKept);  // 20 < 35 and 0 < 15.
  }
  EXPECT_GT(measured, 5000);
  EXPECT_EQ(r.counts.removed_dong, 0);
  EXPECT_EQ(r.counts.removed_don, 0);
}

TEST(Saliency, SlopesSteeperThanPhiGAreRemovedAtStep9) {
  Rng rng(test::BaseSeed(), 34);
  const DepthImage d = TiltedGround(40, 0.001, &rng);
  const OrganizedCloud c = BackProject(d, kDown);
  const SaliencyResult r = ComputeSaliency(c, kDown, GravityPitchedDown(40));
  ASSERT_GT(r.counts.roi_seeds, 1000);
  EXPECT_EQ(r.counts.kept, 0);
  EXPECT_EQ(r.counts.removed_dong, r.counts.roi_seeds - r.counts.no_normal - r.counts.removed_don);
  EXPECT_GT(r.counts.removed_dong, 1000);
  for (const Seed& s : r.seeds)
    if (s.fate == SeedFate::kDong) {
      EXPECT_NEAR(s.dong_deg, 40.0f, 1.0f);
    }
  // A looser phi_g keeps them.
  SaliencyOptions loose;
  loose.dong_max_deg = 45;
  EXPECT_EQ(ComputeSaliency(c, kDown, GravityPitchedDown(40), loose).counts.removed_dong, 0);
}

// A ridge: two half-planes meeting along a line at +-45 deg from level (a 90 deg rock edge).
// Away from the ridge both windows see one face (DoN ~ 0); near it N straddles the ridge more
// than N_s does (DoN up to ~22 deg): step 8 removes a band along the ridge and nothing far away.
TEST(Saliency, DonRemovesSeedsAlongARidgeOnly) {
  const Eigen::Vector3d g = GravityPitchedDown(40);
  const Eigen::Vector3d up = -g, ahead(0, -std::sin(40 * M_PI / 180), std::cos(40 * M_PI / 180));
  const Eigen::Vector3d ridge_point =
      FixationPoint(g, FixationOptions{});  // The ridge runs through f.
  const double slope = 45 * M_PI / 180;
  // Faces: normals tilted +-45 deg about the `ahead` axis (the ridge runs forward).
  const Eigen::Vector3d n_left = Eigen::AngleAxisd(slope, ahead) * up;
  const Eigen::Vector3d n_right = Eigen::AngleAxisd(-slope, ahead) * up;
  DepthImage d(kDown.width, kDown.height, kInvalidDepth);
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      const Eigen::Vector3d ray = test::Ray(kDown, u, v);
      // The roof (a solid below both planes): a ray from above enters it at the farther hit.
      double t = -1;
      for (const Eigen::Vector3d& n : {n_left, n_right}) {
        const double nd = n.dot(ray);
        if (nd < 0) t = std::max(t, n.dot(ridge_point) / nd);
      }
      if (t > 0 && t < 6) d(u, v) = static_cast<float>(t);
    }
  const OrganizedCloud c = BackProject(d, kDown);
  SaliencyOptions o;
  o.dong_max_deg = 60;  // Faces are 45 deg steep: let them pass step 9.
  const SaliencyResult r = ComputeSaliency(c, kDown, g, o);
  ASSERT_GT(r.counts.removed_don, 100);
  const Eigen::Vector3d across = ahead.cross(up).normalized();  // Horizontal, across the ridge.
  for (const Seed& s : r.seeds) {
    if (s.fate == SeedFate::kNoNormal) continue;
    const double dist = std::abs((s.point.cast<double>() - ridge_point).dot(across));
    if (s.fate == SeedFate::kDon) {
      EXPECT_LT(dist, 0.2) << "removed by DoN far from the ridge";
      EXPECT_GT(s.don_deg, 15.0f);
    }
    if (dist > 0.25) {
      EXPECT_LT(s.don_deg, 1.0f);
      EXPECT_NEAR(s.dong_deg, 45.0f, 1.0f);
      EXPECT_EQ(s.fate, SeedFate::kKept);
    }
  }
}

TEST(Saliency, SparseWindowsAreRemovedAtStep7NotZeroed) {
  Rng rng(test::BaseSeed(), 35);
  DepthImage d = TiltedGround(0, 0.001, &rng);
  for (float& z : d.data)
    if (rng.Uniform() < 0.85) z = kInvalidDepth;  // 15% valid: below min_valid_fraction.
  const OrganizedCloud c = BackProject(d, kDown);
  const SaliencyResult r = ComputeSaliency(c, kDown, GravityPitchedDown(40));
  ASSERT_GT(r.counts.roi_seeds, 1000);
  EXPECT_EQ(r.counts.no_normal, r.counts.roi_seeds);
  for (const Seed& s : r.seeds) {
    EXPECT_EQ(s.fate, SeedFate::kNoNormal);
    EXPECT_TRUE(std::isnan(s.don_deg));
    EXPECT_TRUE(std::isnan(s.normal.x()) || std::isnan(s.normal_small.x()));
  }
  SaliencyOptions o;
  o.normals.min_valid_fraction = 0.05;
  EXPECT_LT(ComputeSaliency(c, kDown, GravityPitchedDown(40), o).counts.no_normal,
            r.counts.roi_seeds / 10);
}

TEST(Saliency, EvaluatePixelAgreesWithComputeSaliency) {
  Rng rng(test::BaseSeed(), 36);
  DepthImage d = TiltedGround(10, 0.003, &rng);
  // A rock sitting 5 cm above the ground at the fixation point, 20 cm radius.
  const Eigen::Vector3d g0 = GravityPitchedDown(40);
  const DepthImage rock =
      test::SphereDepth(kDown, FixationPoint(g0, FixationOptions{}) - 0.05 * g0, 0.2);
  for (size_t i = 0; i < d.size(); ++i)
    if (std::isfinite(rock.data[i]) && rock.data[i] < d.data[i]) d.data[i] = rock.data[i];
  const OrganizedCloud c = BackProject(d, kDown);
  const IntegralMoments m(c);
  const Eigen::Vector3d g = GravityPitchedDown(40);
  const SaliencyResult r = ComputeSaliency(c, kDown, m, g, SaliencyOptions{});
  ASSERT_GT(r.seeds.size(), 1000u);
  int fates[6] = {};
  for (size_t i = 0; i < r.seeds.size(); i += 7) {
    const Seed& s = r.seeds[i];
    const Seed e = EvaluatePixel(c, kDown, m, g, s.pixel.x(), s.pixel.y());
    ++fates[static_cast<int>(s.fate)];
    EXPECT_EQ(e.fate, s.fate);
    // Bitwise: the same lanes of the same solver.
    EXPECT_EQ(std::memcmp(e.normal.data(), s.normal.data(), sizeof(float) * 3), 0);
    EXPECT_EQ(std::memcmp(e.normal_small.data(), s.normal_small.data(), sizeof(float) * 3), 0);
    EXPECT_EQ(std::memcmp(&e.don_deg, &s.don_deg, sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(&e.dong_deg, &s.dong_deg, sizeof(float)), 0);
  }
  EXPECT_GT(fates[static_cast<int>(SeedFate::kKept)], 0);
  EXPECT_GT(fates[static_cast<int>(SeedFate::kDon)] + fates[static_cast<int>(SeedFate::kDong)], 0);
  // Outside the ROI and on invalid pixels.
  EXPECT_EQ(EvaluatePixel(c, kDown, m, g, 5, 5).fate, SeedFate::kOutsideRoi);
  OrganizedCloud holes = c;
  holes.at(100, 100) = Eigen::Vector3f::Constant(NAN);
  EXPECT_EQ(EvaluatePixel(holes, kDown, IntegralMoments(holes), g, 100, 100).fate,
            SeedFate::kNoPoint);
  EXPECT_THROW(EvaluatePixel(c, kDown, m, g, 320, 0), Error);
}

// The per-frame overload into a reused result: whatever the result held before (another
// frame's seeds and counts), it comes out exactly as a fresh ComputeSaliency.
TEST(Saliency, AReusedResultIsOverwrittenInFull) {
  Rng rng(test::BaseSeed(), 37);
  const Eigen::Vector3d g = GravityPitchedDown(40);
  const OrganizedCloud a = BackProject(TiltedGround(5, 0.002, &rng), kDown);
  const OrganizedCloud b = BackProject(TiltedGround(40, 0.004, &rng), kDown);
  IntegralMoments m(a);
  SaliencyResult reused;
  ComputeSaliency(a, kDown, m, g, SaliencyOptions{}, &reused);
  ASSERT_GT(reused.seeds.size(), 1000u);
  m.Build(b);
  ComputeSaliency(b, kDown, m, g, SaliencyOptions{}, &reused);
  const SaliencyResult fresh = ComputeSaliency(b, kDown, g);
  ASSERT_EQ(reused.seeds.size(), fresh.seeds.size());
  EXPECT_EQ(reused.kept, fresh.kept);
  EXPECT_EQ(reused.counts.valid_points, fresh.counts.valid_points);
  EXPECT_EQ(reused.counts.roi_seeds, fresh.counts.roi_seeds);
  EXPECT_EQ(reused.counts.no_normal, fresh.counts.no_normal);
  EXPECT_EQ(reused.counts.removed_don, fresh.counts.removed_don);
  EXPECT_EQ(reused.counts.removed_dong, fresh.counts.removed_dong);
  EXPECT_EQ(reused.counts.kept, fresh.counts.kept);
  for (size_t i = 0; i < fresh.seeds.size(); ++i) {
    ASSERT_EQ(reused.seeds[i].pixel, fresh.seeds[i].pixel);
    ASSERT_EQ(reused.seeds[i].fate, fresh.seeds[i].fate);
    ASSERT_EQ(std::memcmp(&reused.seeds[i].dong_deg, &fresh.seeds[i].dong_deg, sizeof(float)), 0);
  }
  EXPECT_GT(fresh.counts.removed_dong, 0);  // 40 deg of slope: steeper than phi_g = 35 deg.
}

// ComputeSaliency's batched windows (corner offsets for 32 lanes, covariances 4 lanes at a time)
// against the one-window path (EstimateTwoScaleNormals, IntegralMoments::WindowCovariance), bit
// for bit, over every pixel of D: with an ROI of 100 m every valid pixel is a seed, the image
// borders clip windows, and dropouts leave some windows too sparse for a normal.
TEST(Saliency, BatchedWindowsAreTheSingleWindowPathBitForBit) {
  Rng rng(test::BaseSeed(), 38);
  DepthImage d = TiltedGround(10, 0.003, &rng);
  for (int i = 0; i < 20000; ++i)
    d(static_cast<int>(rng.Below(320)), static_cast<int>(rng.Below(240))) = kInvalidDepth;
  const OrganizedCloud c = BackProject(d, kDown);
  const IntegralMoments m(c);
  SaliencyOptions o;
  o.fixation.roi_radius_m = 100;
  const SaliencyResult r = ComputeSaliency(c, kDown, m, GravityPitchedDown(40), o);
  ASSERT_EQ(r.counts.roi_seeds, r.counts.valid_points);
  int border = 0, no_normal = 0;
  for (const Seed& s : r.seeds) {
    const int u = s.pixel.x(), v = s.pixel.y();
    const TwoScaleNormals t = EstimateTwoScaleNormals(m, c, kDown, u, v, o.normals);
    ASSERT_EQ(t.coarse.ok && t.fine.ok, s.fate != SeedFate::kNoNormal) << u << "," << v;
    if (t.coarse.ok) {
      ASSERT_EQ(std::memcmp(t.coarse.normal.data(), s.normal.data(), sizeof(float) * 3), 0)
          << u << "," << v;
    }
    if (t.fine.ok) {
      ASSERT_EQ(std::memcmp(t.fine.normal.data(), s.normal_small.data(), sizeof(float) * 3), 0)
          << u << "," << v;
    }
    border += u < 5 || v < 5 || u >= 315 || v >= 235;
    no_normal += s.fate == SeedFate::kNoNormal;
  }
  EXPECT_GT(border, 1000);
  EXPECT_GT(no_normal, 0);
}

TEST(Saliency, InputErrors) {
  const OrganizedCloud c = BackProject(DepthImage(320, 240, 1.0f), kDown);
  EXPECT_THROW(ComputeSaliency(c, Intrinsics{}, GravityPitchedDown(40)),
               Error);  // 640x480 intrinsics
  EXPECT_THROW(ComputeSaliency(c, kDown, Eigen::Vector3d(0, 0, 0)), Error);
  SaliencyOptions o;
  o.don_max_deg = -1;
  EXPECT_THROW(ComputeSaliency(c, kDown, GravityPitchedDown(40), o), Error);
  EXPECT_STREQ(ToString(SeedFate::kDong), "dong");
}

}  // namespace
}  // namespace trailpatch
