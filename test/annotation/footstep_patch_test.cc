// The patch at a footstep (steps 11-15 + DoN / DoNG), the annotator's live preview: known answers
// on the analytic scene (flat ground pitched 45 deg under the camera, a spherical rock), and a
// real floor frame.
#include <gtest/gtest.h>

#include <cmath>

#include "test_scene.h"
#include "test_util.h"
#include "trailpatch/annotation/footstep_patch.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {
namespace {

struct Scene {
  test::TestScene scene;
  std::unique_ptr<Recording> rec;
  Frame frame;
};

const Scene& FullScene() {
  static const Scene s = [] {
    Scene x;
    x.scene = test::MakeScene(640, 480, 1);
    const std::string dir = test::ScratchDir("annotation_footstep_patch_scene");
    test::WriteTestRecording(x.scene, dir + "/rec");
    x.rec = OpenRecording(dir + "/rec");
    x.frame = x.rec->Read(0);
    return x;
  }();
  return s;
}

// Even-odd rule: is p inside the closed polyline?
bool Inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

// The pixel the rock's top projects to (the top is the point farthest against gravity).
Eigen::Vector2d RockTopPixel(const Scene& s) {
  Eigen::Vector2d best(0, 0);
  double best_height = -1e9;
  const Eigen::Vector3d up = -test::SceneGravity();
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const double z = s.frame.depth_m(u, v);
      if (!std::isfinite(z)) continue;
      const double h = s.frame.intrinsics.Backproject(u, v, z).cast<double>().dot(up);
      if (h > best_height) {
        best_height = h;
        best = Eigen::Vector2d(u, v);
      }
    }
  return best;
}

TEST(FootstepPatch, FlatGroundIsAValidLevelPatch) {
  const Scene& s = FullScene();
  FootstepPatchOptions o;
  const PreparedFrame p = PrepareFrame(s.frame, o);
  ASSERT_TRUE(p.has_gravity);
  EXPECT_LT((p.gravity_in_cam - test::SceneGravity()).norm(), 1e-6);  // IMU orientation read back.
  const FootstepPatch f = FitFootstepPatch(p, s.scene.ground_pixel, 1, o);
  ASSERT_TRUE(f.has_seed);
  EXPECT_EQ(f.seed_pixel, s.scene.ground_pixel.cast<int>());
  EXPECT_EQ(f.fit.status, FitStatus::kOk) << FitStatusName(f.fit.status);
  EXPECT_EQ(f.neighbourhood_points, 100);  // n_f of the accurate profile
  // A plane: both curvatures near 0 (1 mm depth quantization and the bilateral filter of a
  // depth ramp that is not linear in the pixel coordinates leave a little).
  EXPECT_LT(std::abs(f.fit.patch.kmin()), 0.3);
  EXPECT_LT(std::abs(f.fit.patch.kmax()), 0.3);
  // The ground is level: its normal is -g, so DoNG = 0; both step-7 normals agree, DoN = 0.
  ASSERT_TRUE(f.has_patch_dong);
  EXPECT_LT(f.patch_dong_deg, 1.0);
  ASSERT_TRUE(f.has_don);
  EXPECT_LT(f.don_deg, 1.0);
  // The drawn boundary surrounds the footstep. The neighbourhood of a plane is a disc of radius
  // r = 0.1 m sampled uniformly, second moments r^2 / 4 per axis, so the 95% ellipse (Step 12,
  // fit.h step 7) has half-axes sqrt(-2 ln 0.05 * r^2 / 4) = 0.122 m, up to the sampling error
  // of 50 points (~10%).
  ASSERT_GE(f.boundary_px.size(), 8u);
  EXPECT_TRUE(Inside(f.boundary_px, s.scene.ground_pixel));
  // With the accurate profile's 2 cm kernel the millimetre quantisation can leave |k| just over
  // the 0.1 1/m type tolerance: a cylindric patch, whose rectangle has half-sides
  // Phi^-1(0.975) r / 2 = 0.098 m instead.
  const double d_expected = f.fit.patch.boundary == BoundaryType::kRectangle
                                ? RectangleQuantile(0.95) * 0.1 / 2
                                : std::sqrt(-2 * std::log(0.05) * 0.1 * 0.1 / 4);
  EXPECT_NEAR(f.fit.patch.d.x(), d_expected, 0.15 * d_expected);
  EXPECT_NEAR(f.fit.patch.d.y(), d_expected, 0.15 * d_expected);
}

TEST(FootstepPatch, RockTopIsConvexWithTheSphereCurvature) {
  const Scene& s = FullScene();
  const Eigen::Vector2d top = RockTopPixel(s);
  // With almost no smoothing the fit sees the sphere itself: a paraboloid fitted to a sphere of
  // radius R over r = 0.1 m has k = -1/R up to the quartic term rho^4 / (8 R^3) (6% at the rim),
  // the sign convex-negative (patch.h).
  FootstepPatchOptions sharp;
  sharp.pipeline.preprocess.bilateral.sigma_s_px = 2.0;
  sharp.pipeline.preprocess.bilateral.sigma_r_m = 0.03;
  sharp.pipeline.validation.check_coverage = false;
  const FootstepPatch f = FitFootstepPatch(PrepareFrame(s.frame, sharp), top, 7, sharp);
  ASSERT_TRUE(f.has_seed);
  const double k = -1.0 / test::kRockRadiusM;
  EXPECT_NEAR(f.fit.patch.kmin(), k, 0.15 * std::abs(k)) << FitStatusName(f.fit.status);
  EXPECT_NEAR(f.fit.patch.kmax(), k, 0.15 * std::abs(k));
  EXPECT_EQ(f.fit.status, FitStatus::kOk) << FitStatusName(f.fit.status);
  // The patch normal is the sphere's normal at the patch's vertex (which the fit may place off the
  // very top: the camera sees only the near side of the rock, so the neighbourhood's centroid lies
  // towards it), and DoNG is that normal's angle to -g: small near the top.
  const Eigen::Vector3d centre = test::RockCentre(s.scene, 0);
  const Eigen::Vector3d sphere_normal = (f.fit.patch.c - centre).normalized();
  const Eigen::Vector3d up = -test::SceneGravity();
  const double rad_to_deg = 180.0 / M_PI;
  EXPECT_NEAR((f.fit.patch.c - centre).norm(), test::kRockRadiusM, 0.005);  // The vertex is on it.
  EXPECT_LT(std::acos(std::min(1.0, f.fit.patch.Normal().dot(sphere_normal))) * rad_to_deg, 2.0);
  ASSERT_TRUE(f.has_patch_dong);
  EXPECT_NEAR(f.patch_dong_deg, std::acos(std::min(1.0, sphere_normal.dot(up))) * rad_to_deg, 2.0);
  EXPECT_LT(f.patch_dong_deg, 15.0) << "vertex " << f.fit.patch.c.transpose() << ", seed " << f.seed_point.transpose();
  EXPECT_TRUE(Inside(f.boundary_px, top));

  // With the paper's filter the rock is smoothed but stays convex.
  FootstepPatchOptions paper;
  const FootstepPatch g = FitFootstepPatch(PrepareFrame(s.frame, paper), top, 7, paper);
  EXPECT_LT(g.fit.patch.kmax(), 0.0);
}

TEST(FootstepPatch, NoDepthNearThePixel) {
  const Scene& s = FullScene();
  FootstepPatchOptions o;
  const PreparedFrame p = PrepareFrame(s.frame, o);
  const FootstepPatch f = FitFootstepPatch(p, Eigen::Vector2d(5, 5), 1, o);  // In the hole.
  EXPECT_FALSE(f.has_seed);
  EXPECT_EQ(f.fit.status, FitStatus::kTooFewPoints);
  EXPECT_TRUE(f.boundary_px.empty());
  EXPECT_NE(f.note.find("no valid depth within 3 px"), std::string::npos) << f.note;
  // Two pixels off the hole's edge: the nearest valid pixel is the seed.
  const double edge = s.scene.hole_u1;  // First valid column.
  const FootstepPatch g = FitFootstepPatch(p, Eigen::Vector2d(edge - 2, 20), 1, o);
  ASSERT_TRUE(g.has_seed);
  EXPECT_EQ(g.seed_pixel, Eigen::Vector2i(static_cast<int>(edge), 20));
}

TEST(FootstepPatch, ReproduciblePerStream) {
  const Scene& s = FullScene();
  FootstepPatchOptions o;
  const PreparedFrame p = PrepareFrame(s.frame, o);
  const FootstepPatch a = FitFootstepPatch(p, s.scene.ground_pixel, 3, o);
  const FootstepPatch b = FitFootstepPatch(p, s.scene.ground_pixel, 3, o);
  EXPECT_EQ(a.fit.patch.k, b.fit.patch.k);
  EXPECT_EQ(a.fit.patch.c, b.fit.patch.c);
  EXPECT_EQ(a.boundary_px, b.boundary_px);
}

TEST(FootstepPatch, RealFloorFrame) {
  const std::string pclzf = test::RequireShared("pcl-testdata/test/grabber_sequences/pclzf");
  const auto rec = OpenRecording(pclzf);
  const Frame frame = rec->Read(0);
  ASSERT_TRUE(frame.has_gravity()) << frame.gravity_note;  // From the floor plane (no IMU).
  FootstepPatchOptions o;
  const PreparedFrame p = PrepareFrame(frame, o);
  // The floor fills the bottom of the image (SOURCE.md: the camera looks down at a carpet).
  const FootstepPatch f = FitFootstepPatch(p, Eigen::Vector2d(320, 420), 1, o);
  ASSERT_TRUE(f.has_seed);
  EXPECT_EQ(f.fit.status, FitStatus::kOk) << FitStatusName(f.fit.status);
  EXPECT_LT(std::max(std::abs(f.fit.patch.kmin()), std::abs(f.fit.patch.kmax())), 2.0);
  // Gravity was estimated from this floor, so the floor patch is level against it.
  EXPECT_LT(f.patch_dong_deg, 8.0);
}

}  // namespace
}  // namespace trailpatch
