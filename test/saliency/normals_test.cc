// Step 7: integral-image normals. The eigen solver against Eigen's, window moments against brute
// force, analytic normals of planes / spheres / paraboloids, NaN handling, and PCL's
// IntegralImageNormalEstimation (COVARIANCE_MATRIX) as the oracle on real and synthetic clouds.
#include "trailpatch/saliency/normals.h"

#include <gtest/gtest.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/io/pcd_io.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <string>

#include "scenes.h"
#include "test_util.h"
#include "trailpatch/saliency/downsample.h"
#include "trailpatch/saliency/normal_batch.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/saliency/saliency.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

const Intrinsics kDown = DownsampleIntrinsics(Intrinsics{});  // 320x240, f = 262.5

TEST(NormalBatch, SmallestEigenvectorMatchesEigenOnRandomMatrices) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 21);
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    internal::NormalBatch b;
    internal::FillIdentity(&b);
    Eigen::Matrix3d m[internal::kNormalBatch];
    for (int i = 0; i < internal::kNormalBatch; ++i) {
      // Random rotation, spectrum l3 = s, l2 in [0.01, 1] s, l1 = l2 * [0, 0.5]: every window
      // flatter than a hemisphere, at scales from 1e-8 to 1 m^2.
      const Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
      const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
      const double s = std::pow(10.0, rng.Uniform(-8, 0));
      const double l2 = rng.Uniform(0.01, 1.0), l1 = l2 * rng.Uniform(0.0, 0.5);
      m[i] = r * Eigen::Vector3d(l1, l2, 1.0).asDiagonal() * r.transpose() * s;
      const double cov[6] = {m[i](0, 0), m[i](0, 1), m[i](0, 2),
                             m[i](1, 1), m[i](1, 2), m[i](2, 2)};
      internal::SetLane(&b, i, cov, Eigen::Vector3f(0, 0, 1));
    }
    internal::SolveNormalBatch(&b);
    for (int i = 0; i < internal::kNormalBatch; ++i) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m[i]);
      Eigen::Vector3d ref = es.eigenvectors().col(0);
      if (ref.z() > 0) ref = -ref;  // Our orientation: toward the camera from (0, 0, 1).
      ASSERT_TRUE(b.ok[i]) << "seed " << seed << " trial " << trial;
      const Eigen::Vector3d n(b.nx[i], b.ny[i], b.nz[i]);
      EXPECT_NEAR(n.norm(), 1.0, 1e-5);
      EXPECT_LE(n.z(), 0.0);
      const double a = test::AngleDeg(n, ref);
      worst = std::max(worst, a);
      ASSERT_LT(a, 0.01) << "seed " << seed << " trial " << trial << "\n" << m[i];
      EXPECT_NEAR(b.variation[i], es.eigenvalues()(0) / m[i].trace(), 1e-5);
    }
  }
  RecordProperty("worst_angle_deg", std::to_string(worst));
}

TEST(NormalBatch, DegenerateMatricesGiveNoNormal) {
  internal::NormalBatch b;
  internal::FillIdentity(&b);
  const double line[6] = {1, 1, 1, 1, 1, 1};  // Points on the line x = y = z.
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  const double nan[6] = {std::nan(""), 0, 0, 1, 0, 1};
  const double ok[6] = {1, 0, 0, 1, 0, 1e-4};
  internal::SetLane(&b, 0, line, Eigen::Vector3f(0, 0, 1));
  internal::SetLane(&b, 1, zero, Eigen::Vector3f(0, 0, 1));
  internal::SetLane(&b, 2, nan, Eigen::Vector3f(0, 0, 1));
  internal::SetLane(&b, 3, ok, Eigen::Vector3f(0, 0, 1));
  internal::SolveNormalBatch(&b);
  EXPECT_FALSE(b.ok[0]);
  EXPECT_FALSE(b.ok[1]);
  EXPECT_FALSE(b.ok[2]);
  ASSERT_TRUE(b.ok[3]);
  EXPECT_NEAR(b.nz[3], -1.0f, 1e-6f);
}

TEST(NormalBatch, FastAcosIsAccurate) {
  double worst = 0;
  for (int i = -100000; i <= 100000; ++i) {
    const float x = i / 100000.0f;
    worst = std::max(worst, std::abs(double(internal::AcosFast(x)) - std::acos(double(x))));
  }
  EXPECT_LT(worst, 5e-7);                           // rad; 3e-5 deg
  EXPECT_FLOAT_EQ(internal::AcosFast(1.5f), 0.0f);  // Clamped.
}

TEST(IntegralMoments, WindowsMatchBruteForce) {
  Rng rng(test::BaseSeed(), 22);
  OrganizedCloud c;
  c.width = 37;
  c.height = 23;
  for (int i = 0; i < c.width * c.height; ++i)
    c.points.push_back(rng.Uniform() < 0.2 ? Eigen::Vector3f::Constant(NAN)
                                           : Eigen::Vector3f(rng.Uniform(-1, 1), rng.Uniform(-1, 1),
                                                             rng.Uniform(1, 3)));
  const IntegralMoments m(c);
  for (int trial = 0; trial < 300; ++trial) {
    const int u0 = static_cast<int>(rng.Below(45)) - 4, v0 = static_cast<int>(rng.Below(30)) - 4;
    const int u1 = u0 + static_cast<int>(rng.Below(20)), v1 = v0 + static_cast<int>(rng.Below(20));
    int n = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int v = std::max(v0, 0); v <= std::min(v1, c.height - 1); ++v)
      for (int u = std::max(u0, 0); u <= std::min(u1, c.width - 1); ++u)
        if (std::isfinite(c.at(u, v).z())) {
          ++n;
          sum += c.at(u, v).cast<double>();
        }
    const WindowMoments w = m.Window(u0, v0, u1, v1);
    ASSERT_EQ(w.count, n);
    if (n == 0) continue;
    const Eigen::Vector3d mean = sum / n;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int v = std::max(v0, 0); v <= std::min(v1, c.height - 1); ++v)
      for (int u = std::max(u0, 0); u <= std::min(u1, c.width - 1); ++u)
        if (std::isfinite(c.at(u, v).z())) {
          const Eigen::Vector3d d = c.at(u, v).cast<double>() - mean;
          cov += d * d.transpose() / n;
        }
    EXPECT_LT((w.mean - mean).norm(), 1e-9);
    EXPECT_LT((w.covariance - cov).norm(), 1e-9);
  }
}

// The four-lane covariances of the hot loop against WindowCovariance, bit for bit: random windows
// (some clipped, some empty, some on a hole with no valid point, some in the bottom-right corner
// whose entries end at the table's padding), on a table rebuilt over a bigger cloud's buffer.
TEST(IntegralMoments, FourLaneCovariancesAreTheOneWindowPathBitForBit) {
  Rng rng(test::BaseSeed(), 23);
  auto cloud = [&](int w, int h) {
    OrganizedCloud c;
    c.width = w;
    c.height = h;
    for (int i = 0; i < w * h; ++i)
      c.points.push_back(rng.Uniform() < 0.2 ? Eigen::Vector3f::Constant(NAN)
                                             : Eigen::Vector3f(rng.Uniform(-1, 1),
                                                               rng.Uniform(-1, 1), rng.Uniform(1, 3)));
    return c;
  };
  IntegralMoments m(cloud(60, 40));
  OrganizedCloud c = cloud(37, 23);
  for (int v = 5; v < 10; ++v)
    for (int u = 5; u < 10; ++u) c.points[size_t(v) * c.width + u] = Eigen::Vector3f::Constant(NAN);
  m.Build(c);
  int empty = 0, corner = 0, hole = 0;
  for (int trial = 0; trial < 500; ++trial) {
    int u[4], v[4], hu[4], hv[4], ok[4];
    for (int k = 0; k < 4; ++k) {
      const int kind = static_cast<int>(rng.Below(8));
      u[k] = kind == 0 ? 36 : kind == 1 ? 7 : static_cast<int>(rng.Below(50)) - 6;
      v[k] = kind == 0 ? 22 : kind == 1 ? 7 : static_cast<int>(rng.Below(35)) - 6;
      hu[k] = kind == 1 ? 2 : static_cast<int>(rng.Below(6));
      hv[k] = kind == 1 ? 2 : static_cast<int>(rng.Below(6));
    }
    int64_t tl[4], tr[4], bl[4], br[4];
    m.CornerOffsets<4>(u, v, hu, hv, tl, tr, bl, br, ok);
    int count[4];
    float cov[6][4];
    m.Covariances4(tl, tr, bl, br, count, cov[0], cov[1], cov[2], cov[3], cov[4], cov[5]);
    for (int k = 0; k < 4; ++k) {
      double want[6] = {1, 0, 0, 1, 0, 1};  // The identity where there is no point.
      const int n = m.WindowCovariance(u[k] - hu[k], v[k] - hv[k], u[k] + hu[k], v[k] + hv[k], want);
      ASSERT_EQ(count[k], n) << trial << " " << k;
      for (int e = 0; e < 6; ++e) {
        const float f = static_cast<float>(want[e]);
        ASSERT_EQ(std::memcmp(&cov[e][k], &f, sizeof f), 0) << trial << " " << k << " " << e;
      }
      empty += !ok[k];
      corner += ok[k] && u[k] + hu[k] >= 36 && v[k] + hv[k] >= 22;
      hole += ok[k] && n == 0;
    }
  }
  EXPECT_GT(empty, 10);
  EXPECT_GT(corner, 50);
  EXPECT_GT(hole, 10);
}

// Normals of D-sized synthetic depth against the analytic ones, where both windows are full and
// the surface faces the camera within max_incidence_deg. A square pixel window on a curved
// surface seen obliquely is not centred on its pixel's point (perspective shifts its centroid),
// so the window normal (PCL's too) drifts from the point's normal as incidence x window / radius
// grows: ~0.35 deg at 25 deg incidence for a 1.2 m sphere and r = 10 cm, several deg at 50 deg.
void ExpectAnalyticNormals(const DepthImage& depth,
                           const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& truth,
                           double tolerance_deg, const std::string& what,
                           double max_incidence_deg = 90) {
  const OrganizedCloud cloud = BackProject(depth, kDown);
  const IntegralMoments m(cloud);
  const NormalOptions o;
  const Image<uint8_t> far = test::FarFromInvalid(depth, 1);
  int checked = 0;
  double worst = 0;
  for (int v = 0; v < cloud.height; v += 3)
    for (int u = 0; u < cloud.width; u += 3) {
      if (!far(u, v)) continue;
      const Eigen::Vector3f p = cloud.at(u, v);
      const Eigen::Vector2i h = HalfWindowPx(p.z(), 1.0, kDown, o);
      if (u - h.x() < 0 || v - h.y() < 0 || u + h.x() >= cloud.width || v + h.y() >= cloud.height)
        continue;
      if (m.Window(u - h.x(), v - h.y(), u + h.x(), v + h.y()).count !=
          (2 * h.x() + 1) * (2 * h.y() + 1))
        continue;  // Only windows entirely on the surface.
      const Eigen::Vector3d n = truth(p.cast<double>());
      if (test::AngleDeg(n, Eigen::Vector3d(-p.cast<double>().normalized())) > max_incidence_deg)
        continue;
      const TwoScaleNormals t = EstimateTwoScaleNormals(m, cloud, kDown, u, v, o);
      ASSERT_TRUE(t.coarse.ok && t.fine.ok) << what << " at " << u << "," << v;
      const double a = std::max(test::AngleDeg(t.coarse.normal.cast<double>(), n),
                                test::AngleDeg(t.fine.normal.cast<double>(), n));
      worst = std::max(worst, a);
      EXPECT_LT(a, tolerance_deg) << what << " at " << u << "," << v;
      ++checked;
    }
  EXPECT_GT(checked, 200) << what;
  ::testing::Test::RecordProperty(what + "_worst_deg", std::to_string(worst));
}

TEST(Normals, PlanesHaveTheirAnalyticNormal) {
  for (const Eigen::Vector3d& n :
       {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0.3, -0.6, -0.7).normalized(),
        Eigen::Vector3d(-0.5, -0.2, -0.6).normalized()}) {
    const DepthImage d = test::PlaneDepth(kDown, n, n.dot(Eigen::Vector3d(0, 0, 1.5)), 6.0);
    ExpectAnalyticNormals(
        d, [&](const Eigen::Vector3d&) { return n; }, 0.05, "plane");
  }
}

TEST(Normals, SpheresHaveTheirAnalyticNormal) {
  const Eigen::Vector3d c(0.1, -0.05, 2.6);
  const double r = 1.2;  // A boulder; the normal windows are 10 / 20 cm.
  const DepthImage d = test::SphereDepth(kDown, c, r);
  ExpectAnalyticNormals(
      d, [&](const Eigen::Vector3d& p) { return Eigen::Vector3d((p - c) / r); }, 0.5, "sphere", 25);
}

TEST(Normals, ParaboloidsHaveTheirAnalyticNormal) {
  // Bowl, saddle, dome with curvatures up to 0.8 / m (radii >= 1.25 m), seen from 1.4 m.
  for (const auto& kk :
       {Eigen::Vector2d(0.8, 0.5), Eigen::Vector2d(0.8, -0.6), Eigen::Vector2d(-0.7, -0.5)}) {
    const DepthImage d = test::ParaboloidDepth(kDown, 1.4, kk.x(), kk.y());
    ExpectAnalyticNormals(
        d, [&](const Eigen::Vector3d& p) { return test::ParaboloidNormal(p, kk.x(), kk.y()); }, 0.5,
        "paraboloid", 25);
  }
}

TEST(Normals, WindowSizesFollowStep7) {
  const NormalOptions o;  // r = 0.1 m, f from the intrinsics = 262.5 px
  // N: side ~ 2 r f / Z = 37.5 px at 1.4 m -> half round(18.75) = 19; N_s: side ~ r f / Z ->
  // half round(9.375) = 9.
  EXPECT_EQ(HalfWindowPx(1.4, 1.0, kDown, o), Eigen::Vector2i(19, 19));
  EXPECT_EQ(HalfWindowPx(1.4, 0.5, kDown, o), Eigen::Vector2i(9, 9));
  EXPECT_EQ(HalfWindowPx(3.0, 1.0, kDown, o), Eigen::Vector2i(9, 9));
  EXPECT_EQ(HalfWindowPx(100.0, 0.5, kDown, o), Eigen::Vector2i(1, 1));     // At least 3x3.
  EXPECT_EQ(HalfWindowPx(1e-6, 1.0, kDown, o), Eigen::Vector2i(320, 320));  // At most the image.
  NormalOptions fixed = o;
  fixed.focal_px = 100;
  EXPECT_EQ(HalfWindowPx(1.0, 1.0, kDown, fixed), Eigen::Vector2i(10, 10));
}

TEST(Normals, SparseOrDegenerateWindowsGiveNoNormal) {
  DepthImage d(40, 40, kInvalidDepth);
  Intrinsics k = kDown;
  k.width = k.height = 40;
  k.cx = k.cy = 20;
  for (int u = 0; u < 40; ++u) d(u, 20) = 1.0f;  // One valid row: collinear points.
  const OrganizedCloud c = BackProject(d, k);
  const IntegralMoments m(c);
  NormalOptions o;
  o.min_valid_fraction = 0.0;
  o.min_valid_points = 3;
  const NormalEstimate line = EstimateNormal(m, 20, 20, Eigen::Vector2i(5, 5), c.at(20, 20), o);
  EXPECT_FALSE(line.ok);
  EXPECT_EQ(line.valid_points, 11);
  EXPECT_TRUE(std::isnan(line.normal.x()));
  // Two valid rows: a plane, but only 22 of 121 window pixels are valid.
  for (int u = 0; u < 40; ++u) d(u, 21) = 1.0f;
  const OrganizedCloud c2 = BackProject(d, k);
  const IntegralMoments m2(c2);
  EXPECT_TRUE(EstimateNormal(m2, 20, 20, Eigen::Vector2i(5, 5), c2.at(20, 20), o).ok);
  o.min_valid_fraction = 0.25;  // Needs ceil(0.25 * 121) = 31.
  const NormalEstimate sparse = EstimateNormal(m2, 20, 20, Eigen::Vector2i(5, 5), c2.at(20, 20), o);
  EXPECT_FALSE(sparse.ok);
  EXPECT_EQ(sparse.valid_points, 22);
  EXPECT_EQ(sparse.window_pixels, 121);
  EXPECT_EQ(MinValidPoints(121, o), 31);
  EXPECT_EQ(MinValidPoints(120, o), 30);
}

// The batched window sizes of the hot loop (WindowSizer) against the one-window functions
// (HalfWindowPx, MinValidPoints), lane by lane, over depths from 0.1 to 20 m (and none), several
// valid fractions and unequal focal lengths.
TEST(WindowSizer, BatchesAreTheOneWindowFunctions) {
  Rng rng(test::BaseSeed(), 39);
  Intrinsics k = kDown;
  k.fy = 250.0;  // hu != hv
  for (double fraction : {0.0, 0.1, 0.25, 1.0 / 3.0, 0.5, 1.0}) {
    NormalOptions o;
    o.min_valid_fraction = fraction;
    const internal::WindowSizer sizer(k, o);
    for (int trial = 0; trial < 200; ++trial) {
      float z[internal::kNormalBatch], scale[internal::kNormalBatch];
      for (int i = 0; i < internal::kNormalBatch; ++i) {
        z[i] = i == 3 ? std::numeric_limits<float>::quiet_NaN()
                      : static_cast<float>(std::pow(10.0, rng.Uniform(-1, 1.3)));
        scale[i] = i % 2 ? 1.0f : 0.5f;
      }
      int hu[internal::kNormalBatch], hv[internal::kNormalBatch], needed[internal::kNormalBatch];
      sizer.Halves(z, scale, hu, hv);
      sizer.Needed(hu, hv, needed);
      for (int i = 0; i < internal::kNormalBatch; ++i) {
        const Eigen::Vector2i h = HalfWindowPx(z[i], scale[i], k, o);
        ASSERT_EQ(hu[i], h.x()) << z[i];
        ASSERT_EQ(hv[i], h.y()) << z[i];
        ASSERT_EQ(needed[i], MinValidPoints((2 * hu[i] + 1) * (2 * hv[i] + 1), o)) << z[i];
      }
    }
  }
}

// Our normals vs PCL's on the same cloud with the same fixed (odd) window W = 2h + 1; PCL also
// shrinks windows near depth changes and blanks the border, so compare where both are valid.
std::vector<double> AnglesVsPcl(const OrganizedCloud& cloud, int half) {
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setDepthDependentSmoothing(false);
  ne.setNormalSmoothingSize(static_cast<float>(2 * half + 1));
  ne.setInputCloud(test::ToPcl(cloud));
  pcl::PointCloud<pcl::Normal> out;
  ne.compute(out);
  const IntegralMoments m(cloud);
  NormalOptions o;
  o.min_valid_fraction = 0.0;  // PCL only needs one valid point.
  o.min_valid_points = 3;
  std::vector<double> angles;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const pcl::Normal& pn = out.at(u, v);
      if (!std::isfinite(pn.normal_x)) continue;
      const NormalEstimate e =
          EstimateNormal(m, u, v, Eigen::Vector2i(half, half), cloud.at(u, v), o);
      if (!e.ok) continue;
      angles.push_back(
          test::AngleDeg(e.normal, Eigen::Vector3f(pn.normal_x, pn.normal_y, pn.normal_z)));
    }
  return angles;
}

OrganizedCloud LoadPcd(const std::string& name) {
  const std::string path = test::RequireShared("pcl-testdata/test/grabber_sequences/pcd/" + name);
  pcl::PointCloud<pcl::PointXYZ> p;
  EXPECT_EQ(pcl::io::loadPCDFile(path, p), 0) << path;
  OrganizedCloud c;
  c.width = static_cast<int>(p.width);
  c.height = static_cast<int>(p.height);
  for (const auto& q : p.points) c.points.emplace_back(q.x, q.y, q.z);
  return c;
}

TEST(Normals, MatchPclIntegralImageNormalsOnRealFrames) {
  for (const char* name :
       {"frame_20121214T142255.814212.pcd", "frame_20121214T142256.068683.pcd"}) {
    const OrganizedCloud full = LoadPcd(name);
    ASSERT_EQ(full.width, 640);
    for (const int half : {4, 12}) {
      const std::vector<double> a = AnglesVsPcl(full, half);
      ASSERT_GT(a.size(), 100000u) << name;
      EXPECT_LE(test::Median(a), 1.0) << name << " half " << half;
      RecordProperty(std::string(name) + "_h" + std::to_string(half) + "_median_deg",
                     std::to_string(test::Median(a)));
    }
    // And on D, the cloud step 7 really sees (bilateral + 2x2 median of the same frame).
    Intrinsics k;  // The frames' calibration: f 525, c (320, 240).
    DepthImage depth(640, 480);
    for (size_t i = 0; i < full.points.size(); ++i) depth.data[i] = full.points[i].z();
    const PreprocessedFrame f = Preprocess(depth, k);
    const std::vector<double> a = AnglesVsPcl(f.down_cloud, 9);
    ASSERT_GT(a.size(), 30000u);
    EXPECT_LE(test::Median(a), 1.0) << name << " on D";
  }
}

TEST(Normals, MatchPclIntegralImageNormalsOnASyntheticRoughCloud) {
  Rng rng(test::BaseSeed(), 23);
  DepthImage d = test::PlaneDepth(kDown, Eigen::Vector3d(0, -0.75, -0.66).normalized(), -1.0, 4.0);
  for (int i = 0; i < 25; ++i) {  // Rocks.
    const DepthImage rock = test::SphereDepth(
        kDown, Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(0.2, 0.8), rng.Uniform(1.2, 2.8)),
        rng.Uniform(0.05, 0.3));
    for (size_t j = 0; j < d.size(); ++j)
      if (std::isfinite(rock.data[j]) && !(d.data[j] < rock.data[j])) d.data[j] = rock.data[j];
  }
  test::AddNoise(&d, 0.002, &rng);
  const OrganizedCloud c = BackProject(d, kDown);
  for (const int half : {5, 9, 17}) {
    const std::vector<double> a = AnglesVsPcl(c, half);
    ASSERT_GT(a.size(), 20000u);
    EXPECT_LE(test::Median(a), 1.0) << "half " << half;
  }
}

// The normals ComputeSaliency stores (paper windows, depth-dependent) against a PCL map whose
// fixed window equals the seed's N window: seeds where the sizes match.
TEST(Normals, SeedNormalsMatchPclWhereTheWindowSizesAgree) {
  Rng rng(test::BaseSeed(), 24);
  const double pitch = 40 * M_PI / 180;
  const Eigen::Vector3d g(0, std::cos(pitch), std::sin(pitch));
  DepthImage d = test::PlaneDepth(kDown, -g, -1.0, 5.0);  // Ground 1 m below the camera.
  test::AddNoise(&d, 0.002, &rng);
  const OrganizedCloud c = BackProject(d, kDown);
  const SaliencyResult r = ComputeSaliency(c, kDown, g);
  ASSERT_GT(r.seeds.size(), 5000u);
  for (const int half : {14, 17}) {
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setDepthDependentSmoothing(false);
    ne.setNormalSmoothingSize(static_cast<float>(2 * half + 1));
    ne.setInputCloud(test::ToPcl(c));
    pcl::PointCloud<pcl::Normal> out;
    ne.compute(out);
    std::vector<double> a;
    for (const Seed& s : r.seeds) {
      if (HalfWindowPx(s.point.z(), 1.0, kDown, NormalOptions{}).x() != half) continue;
      const pcl::Normal& pn = out.at(s.pixel.x(), s.pixel.y());
      if (!std::isfinite(pn.normal_x) || !std::isfinite(s.normal.x())) continue;
      a.push_back(test::AngleDeg(s.normal, Eigen::Vector3f(pn.normal_x, pn.normal_y, pn.normal_z)));
    }
    ASSERT_GT(a.size(), 200u) << "half " << half;
    EXPECT_LE(test::Median(a), 1.0) << "half " << half;
  }
}

TEST(Normals, BadOptions) {
  NormalOptions o;
  o.radius_m = -1;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("radius_m"), std::string::npos);
  o = NormalOptions{};
  o.min_valid_points = 2;
  EXPECT_FALSE(o.Check());
  OrganizedCloud bad;
  bad.width = 3;
  bad.height = 3;
  EXPECT_THROW(IntegralMoments{bad}, Error);
}

}  // namespace
}  // namespace trailpatch
