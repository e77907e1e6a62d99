// The ray caster: noise-free depth is the analytic first intersection (on the surface, and the
// same as the exact marcher Terrain::IntersectRay, so occlusion is right), incidence and colour
// are consistent, and rendering is deterministic.
#include <gtest/gtest.h>

#include <cmath>

#include "synth_test_util.h"
#include "test_util.h"
#include "trailpatch/synth/camera_path.h"
#include "trailpatch/synth/render.h"
#include "trailpatch/synth/terrain.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Scene {
  Intrinsics k;
  RenderOptions ro;
  std::unique_ptr<Terrain> terrain;
  std::unique_ptr<CameraPath> path;
  std::vector<Eigen::Isometry3d> poses;
  std::unique_ptr<TerrainRenderer> renderer;

  Scene(TerrainDefinition def, int frames, const CameraPathOptions& po = {}, int threads = 1) {
    terrain = std::make_unique<Terrain>(std::move(def));
    path = std::make_unique<CameraPath>(*terrain, po, 5);
    Box2d region;
    for (int i = 0; i < frames; ++i) {
      poses.push_back(path->WorldFromCam(i / 30.0));
      region.Extend(TerrainRenderer::FrustumFootprint(k, poses.back(), ro.max_depth_m));
    }
    renderer = std::make_unique<TerrainRenderer>(*terrain, k, ro, region, threads);
  }
  // Renders frame i into *f and returns its world_from_cam.
  const Eigen::Isometry3d& Render(size_t i, RenderedFrame* f) const {
    renderer->Render(poses[i], f);
    return poses[i];
  }
};

TerrainDefinition Generated(const std::string& kind, uint64_t seed) {
  TerrainOptions o = test::TerrainOver(kind, 10);
  return GenerateTerrain(o, seed);
}

Eigen::Vector3d PixelRay(const Intrinsics& k, int u, int v) {
  return Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0).normalized();
}

TEST(RenderTest, FlatGroundIsTheAnalyticPlane) {
  Scene s(TerrainDefinition{}, 1);
  RenderedFrame f;
  const Eigen::Isometry3d& T = s.Render(0, &f);
  size_t expected_hits = 0;
  for (int v = 0; v < s.k.height; ++v)
    for (int u = 0; u < s.k.width; ++u) {
      const Eigen::Vector3d dc = PixelRay(s.k, u, v), d = T.linear() * dc;
      const double t = -T.translation().z() / d.z();
      const double z = t * dc.z();
      const float got = f.depth_m(u, v);
      if (d.z() < 0 && z <= s.ro.max_depth_m) {
        ++expected_hits;
        ASSERT_NEAR(got, z, 2e-6 * z) << u << "," << v;
        ASSERT_NEAR(f.cos_incidence(u, v), -d.z(), 1e-6);
      } else {
        ASSERT_TRUE(std::isnan(got)) << u << "," << v;
      }
    }
  EXPECT_EQ(f.hits, expected_hits);
  EXPECT_GT(expected_hits, 300000u);
}

// Every rendered pixel lies on the surface, and agrees with the exact marcher (first hit).
void CheckAgainstReference(const Scene& s, size_t frame, int stride, size_t* compared) {
  RenderedFrame f;
  const Eigen::Isometry3d& T = s.Render(frame, &f);
  const Eigen::Vector3d o = T.translation();
  for (int v = 0; v < s.k.height; ++v)
    for (int u = 0; u < s.k.width; ++u) {
      const float z = f.depth_m(u, v);
      if (std::isfinite(z)) {
        const Eigen::Vector3d p = T * s.k.Backproject(u, v, z).cast<double>();
        ASSERT_LT(std::abs(p.z() - s.terrain->Height(p.x(), p.y())), 1e-5)
            << "frame " << frame << " pixel " << u << "," << v;
      }
      if (u % stride != 0 || v % stride != 0) continue;
      const Eigen::Vector3d dc = PixelRay(s.k, u, v), d = T.linear() * dc;
      double t;
      const bool hit = s.terrain->IntersectRay(o, d, 0.0, 1.05 * s.ro.max_depth_m / dc.z(), &t);
      const double zr = t * dc.z();
      if (hit && zr <= s.ro.max_depth_m - 1e-6) {
        ASSERT_TRUE(std::isfinite(z)) << "frame " << frame << " pixel " << u << "," << v << " ref " << zr;
        ASSERT_NEAR(z, zr, 1e-5) << "frame " << frame << " pixel " << u << "," << v;
        ++*compared;
      } else if (!hit) {
        ASSERT_FALSE(std::isfinite(z)) << "frame " << frame << " pixel " << u << "," << v;
      }
    }
}

TEST(RenderTest, RocksDepthIsTheFirstAnalyticHit) {
  Scene s(Generated("rocks", test::BaseSeed()), 60);
  size_t compared = 0;
  for (size_t frame : {0, 29, 59}) CheckAgainstReference(s, frame, 4, &compared);
  EXPECT_GT(compared, 50000u);
}

TEST(RenderTest, StepsAndSlopeDepthIsTheFirstAnalyticHit) {
  for (const std::string kind : {"steps", "slope"}) {
    SCOPED_TRACE(kind);
    Scene s(Generated(kind, test::BaseSeed() + 1), 60);
    size_t compared = 0;
    for (size_t frame : {10, 50}) CheckAgainstReference(s, frame, 5, &compared);
    EXPECT_GT(compared, 20000u);
  }
}

// The trail kind: packed stones, hollows, ridges, 1-2 cm ledges and the profile, with the
// renderer's lift resting on the profile's bounds and many more exact-marcher fallbacks.
TEST(RenderTest, TrailDepthIsTheFirstAnalyticHit) {
  Scene s(Generated("trail", test::BaseSeed() + 3), 60);
  size_t compared = 0;
  for (size_t frame : {5, 40}) CheckAgainstReference(s, frame, 5, &compared);
  EXPECT_GT(compared, 20000u);
}

// A boulder in front of the camera hides the ground behind it: those pixels see the boulder
// (nearer than the ground plane would be) and agree with the exact marcher.
TEST(RenderTest, BoulderOccludesTheGroundBehindIt) {
  TerrainDefinition d;
  d.kind = "rocks";
  d.rocks.push_back({1.2, 0.0, 0.3, 0.25, 0.4, 0.3});
  CameraPathOptions po;
  po.pitch_deg = 25;
  po.height_m = 0.7;
  po.bob_amplitude_m = po.sway_amplitude_m = 0;
  po.roll_wobble_deg = po.pitch_wobble_deg = po.yaw_wobble_deg = 0;
  Scene s(d, 1, po);
  RenderedFrame f;
  const Eigen::Isometry3d& T = s.Render(0, &f);
  size_t occluded = 0;
  for (int v = 0; v < s.k.height; ++v)
    for (int u = 0; u < s.k.width; ++u) {
      const Eigen::Vector3d dc = PixelRay(s.k, u, v), d = T.linear() * dc;
      if (d.z() >= 0) continue;
      const double z_plane = -T.translation().z() / d.z() * dc.z();
      if (!(z_plane <= s.ro.max_depth_m) || !std::isfinite(f.depth_m(u, v))) continue;
      // The ground point is behind the boulder (beyond its far edge) but the pixel sees nearer.
      const Eigen::Vector3d ground = T.translation() - T.translation().z() / d.z() * d;
      if (ground.x() > 1.6 && f.depth_m(u, v) < z_plane - 0.05) {
        ++occluded;
        double t;
        ASSERT_TRUE(s.terrain->IntersectRay(T.translation(), d, 0, 10, &t));
        ASSERT_NEAR(f.depth_m(u, v), t * dc.z(), 1e-5);
        const Eigen::Vector3d p = T.translation() + t * d;
        ASSERT_GT(p.z(), 0.01);  // On the boulder, not the ground.
      }
    }
  EXPECT_GT(occluded, 2000u);
}

TEST(RenderTest, IncidenceColourAndFootprintAreConsistent) {
  Scene s(Generated("rocks", test::BaseSeed() + 2), 30);
  RenderedFrame f;
  const Eigen::Isometry3d& T = s.Render(15, &f);
  const Box2d fp = TerrainRenderer::FrustumFootprint(s.k, T, s.ro.max_depth_m);
  const Rgb8 sky{170, 190, 212};
  for (int v = 0; v < s.k.height; v += 3)
    for (int u = 0; u < s.k.width; u += 3) {
      const float z = f.depth_m(u, v);
      if (!std::isfinite(z)) {
        ASSERT_EQ(f.cos_incidence(u, v), 0.0f);
        continue;
      }
      const Eigen::Vector3d p = T * s.k.Backproject(u, v, z).cast<double>();
      ASSERT_TRUE(p.x() >= fp.x_min && p.x() <= fp.x_max && p.y() >= fp.y_min && p.y() <= fp.y_max);
      const SurfaceTruth truth = s.terrain->Truth(p.x(), p.y());
      const Eigen::Vector3d d = T.linear() * PixelRay(s.k, u, v);
      ASSERT_NEAR(f.cos_incidence(u, v), std::max(0.0, -d.dot(truth.normal)), 1e-4);
      ASSERT_FALSE(f.rgb(u, v) == sky);
    }
}

TEST(RenderTest, BeyondMaxDepthIsNoReturn) {
  CameraPathOptions po;
  po.pitch_deg = 12;  // Looking far ahead: the top of the image is beyond 4.5 m.
  Scene s(Generated("rocks", 3), 1, po);
  RenderedFrame f;
  s.renderer->Render(s.poses[0], &f);
  size_t nan = 0;
  for (size_t i = 0; i < f.depth_m.size(); ++i) {
    if (std::isnan(f.depth_m.data[i])) ++nan;
    else ASSERT_LE(f.depth_m.data[i], s.ro.max_depth_m);
  }
  EXPECT_GT(nan, 10000u);
}

TEST(RenderTest, DeterministicForAnyThreadCount) {
  Scene a(Generated("rocks", 8), 20, {}, 1), b(Generated("rocks", 8), 20, {}, 2);
  RenderedFrame fa, fb, fa2;
  a.renderer->Render(a.poses[7], &fa);
  b.renderer->Render(b.poses[7], &fb);
  a.renderer->Render(a.poses[7], &fa2);
  ASSERT_EQ(fa.depth_m.size(), fb.depth_m.size());
  for (size_t i = 0; i < fa.depth_m.size(); ++i) {
    const float x = fa.depth_m.data[i], y = fb.depth_m.data[i], z = fa2.depth_m.data[i];
    ASSERT_TRUE((std::isnan(x) && std::isnan(y) && std::isnan(z)) || (x == y && x == z)) << i;
  }
  EXPECT_EQ(fa.rgb.data, fb.rgb.data);
  EXPECT_EQ(fa.cos_incidence.data, fb.cos_incidence.data);
}

TEST(RenderTest, BadOptionsAreRejected) {
  RenderOptions ro;
  ro.grid_cell_m = 0;
  std::string why;
  EXPECT_FALSE(ro.Check(&why));
  EXPECT_NE(why.find("grid_cell_m"), std::string::npos);
  const Terrain t;
  EXPECT_THROW(TerrainRenderer(t, Intrinsics{}, ro, Box2d{0, 1, 0, 1}), Error);
  EXPECT_THROW(TerrainRenderer(t, Intrinsics{}, RenderOptions{}, Box2d{}), Error);
  EXPECT_THROW(TerrainRenderer(t, Intrinsics{}, RenderOptions{}, Box2d{0, 1e5, 0, 1e5}), Error);
}

}  // namespace
}  // namespace trailpatch
