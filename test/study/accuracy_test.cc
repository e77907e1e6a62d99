// Known answers for `trailpatch accuracy` (study/accuracy.h) on a small noise-free synthetic trail:
// patches made from the truth itself score zero, patches turned and lifted by known amounts score
// exactly those amounts, human patches are measured at their pixel's ray hit, and the real
// pipeline on a flat noise-free terrain agrees with the truth (camera vs world frames).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "test_util.h"
#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/synth/render.h"
#include "trailpatch/study/accuracy.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

constexpr int kNormal = static_cast<int>(AccuracyMetric::kNormalDeg);
constexpr int kDong = static_cast<int>(AccuracyMetric::kDongDeg);
constexpr int kKmin = static_cast<int>(AccuracyMetric::kKminAbs);
constexpr int kKmax = static_cast<int>(AccuracyMetric::kKmaxAbs);
constexpr int kVertex = static_cast<int>(AccuracyMetric::kVertexMm);
constexpr int kSurface = static_cast<int>(AccuracyMetric::kSurfaceMm);

// One 20-frame noise-free rocky trail for the whole binary.
class AccuracyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::ScratchDir("accuracy_trail"));
    SynthOptions so;
    so.seed = test::BaseSeed();
    so.frames = 20;
    so.noise.enabled = false;
    so.render.rgb = false;
    so.threads = 2;
    GenerateSyntheticTrail(*dir_, so);
    truth_ = new SynthTruth(ReadSynthTruth(*dir_));
  }
  static void TearDownTestSuite() {
    delete truth_;
    delete dir_;
  }
  static std::string* dir_;
  static SynthTruth* truth_;
};
std::string* AccuracyTest::dir_ = nullptr;
SynthTruth* AccuracyTest::truth_ = nullptr;

// A surface point seen by a pixel, computed here from the ray (independently of PixelRayHit).
struct Sample {
  long frame;
  Eigen::Vector2d pixel;
  Eigen::Vector3d point;  // World, exactly on the surface.
  SurfaceTruth truth;
};

std::vector<Sample> SampleSurface(const SynthTruth& truth, const Intrinsics& in) {
  std::vector<Sample> out;
  for (long f : {0L, 7L, 13L, 19L}) {
    const Eigen::Isometry3d& T = truth.world_from_cam[f];
    for (int v = 150; v < 480; v += 25)
      for (int u = 10; u < 640; u += 25) {
        const Eigen::Vector3d dir = (T.linear() * Eigen::Vector3d((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1)).normalized();
        double t = 0;
        if (!truth.terrain.IntersectRay(T.translation(), dir, 0, 20, &t)) continue;
        const Eigen::Vector3d hit = T.translation() + t * dir;
        const Eigen::Vector3d p(hit.x(), hit.y(), truth.terrain.Height(hit.x(), hit.y()));
        out.push_back({f, Eigen::Vector2d(u, v), p, truth.terrain.Truth(p.x(), p.y())});
      }
  }
  return out;
}

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

// A patch in the camera frame of its frame, as `auto` / `human` write it.
Json PatchJson(const Sample& s, const Eigen::Isometry3d& T, const Eigen::Vector3d& center_world,
               const Eigen::Vector3d& normal_world, double dong_deg, const char* dong_key) {
  return Json{{"frame", s.frame},
              {"pixel", {s.pixel.x(), s.pixel.y()}},
              {"status", "valid"},
              {"center", Vec(T.inverse() * center_world)},
              {"normal", Vec(T.linear().transpose() * normal_world)},
              {"kmin", s.truth.kmin},
              {"kmax", s.truth.kmax},
              {dong_key, dong_deg}};
}

Json AutoFile(const Json& patches) {
  return Json{{"tool", "trailpatch auto"},
              {"frames", {{{"frame", 0}, {"processed", true}, {"patches", patches}},
                          {{"frame", 1}, {"processed", false}}}}};
}

TEST(AccuracyClasses, ThresholdsPartitionThePrincipalCurvatures) {
  const double tau = 2;
  EXPECT_EQ(ClassifyCurvature(-1, 1.5, tau), TerrainClass::kGround);
  EXPECT_EQ(ClassifyCurvature(-2, 2, tau), TerrainClass::kGround);  // |k| <= tau is ground.
  EXPECT_EQ(ClassifyCurvature(-30, -12, tau), TerrainClass::kRockTop);
  EXPECT_EQ(ClassifyCurvature(-9.6, 0.3, tau), TerrainClass::kRidge);
  EXPECT_EQ(ClassifyCurvature(-0.15, 5.25, tau), TerrainClass::kGap);
  EXPECT_EQ(ClassifyCurvature(-3.75, 11.25, tau), TerrainClass::kSaddle);
  EXPECT_EQ(ClassifyCurvature(-2.5, -2.01, tau), TerrainClass::kRockTop);
  EXPECT_EQ(ClassifyCurvature(-2.5, -2.0, tau), TerrainClass::kRidge);
  EXPECT_EQ(ClassifyCurvature(-2.0, 2.01, tau), TerrainClass::kGap);
  EXPECT_EQ(ClassifyCurvature(-2.01, 2.01, tau), TerrainClass::kSaddle);
}

TEST_F(AccuracyTest, PatchesThatAreTheTruthHaveZeroErrorAndTheTruthsClass) {
  const auto rec = OpenRecording(*dir_);
  const std::vector<Sample> samples = SampleSurface(*truth_, rec->intrinsics());
  ASSERT_GE(samples.size(), 500u);
  Json patches = Json::array();
  for (const Sample& s : samples)
    patches.push_back(PatchJson(s, truth_->world_from_cam[s.frame], s.point, s.truth.normal, s.truth.slope_deg,
                                "patch_dong_deg"));
  patches.push_back({{"frame", 3}, {"status", "rejected_residual"}});  // Not evaluated.
  patches.push_back({{"frame", 3}, {"status", "fit_failed"}});
  const AccuracyReport r = EvaluateAutoAccuracy(AutoFile(patches), "p.json", *truth_, AccuracyOptions{});
  ASSERT_EQ(r.patches.size(), samples.size());
  EXPECT_TRUE(r.skipped.empty());
  EXPECT_EQ(r.not_evaluated, 2u);
  std::set<TerrainClass> seen;
  for (size_t i = 0; i < samples.size(); ++i) {
    const PatchAccuracy& a = r.patches[i];
    for (int m = 0; m < kAccuracyMetrics; ++m) ASSERT_LT(a.error[m], 1e-9) << "sample " << i << " metric " << m;
    ASSERT_EQ(a.terrain_class, ClassifyCurvature(samples[i].truth.kmin, samples[i].truth.kmax, 2.0)) << i;
    seen.insert(a.terrain_class);
  }
  // The sampled rocky trail has flat ground, rock tops and their flanks.
  EXPECT_GE(seen.size(), 3u);
  EXPECT_TRUE(seen.count(TerrainClass::kGround));
  EXPECT_TRUE(seen.count(TerrainClass::kRockTop));
  const ClassAccuracy& all = r.classes[kTerrainClasses];
  EXPECT_EQ(all.n, samples.size());
  size_t by_class = 0;
  for (int c = 0; c < kTerrainClasses; ++c) by_class += r.classes[c].n;
  EXPECT_EQ(by_class, all.n);
  EXPECT_LT(all.metrics[kVertex].max, 1e-9);
}

TEST_F(AccuracyTest, ANormalTurnedThreeDegreesAndACentreLiftedTwoMillimetres) {
  const auto rec = OpenRecording(*dir_);
  const std::vector<Sample> samples = SampleSurface(*truth_, rec->intrinsics());
  Json patches = Json::array();
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    // Turn about a tangent axis (any: alternate the two principal directions); lift (or, every
    // other patch, lower) the centre along the true normal.
    const Eigen::Vector3d axis = (i % 2 ? s.truth.dir_kmin : s.truth.dir_kmax).normalized();
    const Eigen::Vector3d n = Eigen::AngleAxisd(3.0 * M_PI / 180, axis) * s.truth.normal;
    const double lift_m = i % 3 ? 0.002 : -0.002;
    patches.push_back(PatchJson(s, truth_->world_from_cam[s.frame], s.point + lift_m * s.truth.normal, n,
                                s.truth.slope_deg + 1.25, "patch_dong_deg"));
  }
  const AccuracyReport r = EvaluateAutoAccuracy(AutoFile(patches), "p.json", *truth_, AccuracyOptions{});
  ASSERT_EQ(r.patches.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const PatchAccuracy& a = r.patches[i];
    ASSERT_NEAR(a.error[kNormal], 3.0, 1e-9) << i;
    ASSERT_NEAR(a.error[kVertex], 2.0, 1e-6) << i;
    ASSERT_NEAR(a.error[kSurface], 2.0, 1e-6) << i;
    ASSERT_NEAR(a.signed_surface_mm, i % 3 ? 2.0 : -2.0, 1e-6) << i;
    ASSERT_NEAR(a.error[kDong], 1.25, 1e-9) << i;
    // The truth is taken at the foot of the perpendicular, i.e. at the sample point again.
    ASSERT_LT(a.error[kKmin], 1e-6) << i;
    ASSERT_LT(a.error[kKmax], 1e-6) << i;
    ASSERT_EQ(a.terrain_class, ClassifyCurvature(samples[i].truth.kmin, samples[i].truth.kmax, 2.0)) << i;
  }
  const ClassAccuracy& all = r.classes[kTerrainClasses];
  EXPECT_NEAR(all.metrics[kNormal].median, 3.0, 1e-9);
  EXPECT_NEAR(all.metrics[kNormal].p90, 3.0, 1e-9);
  EXPECT_NEAR(all.metrics[kVertex].max, 2.0, 1e-6);
}

TEST_F(AccuracyTest, HumanPatchesAreMeasuredAtTheirPixelsRayHit) {
  const auto rec = OpenRecording(*dir_);
  const std::vector<Sample> samples = SampleSurface(*truth_, rec->intrinsics());
  const AccuracyOptions o;
  Json patches = Json::array();
  std::vector<double> shift_mm, surface_mm;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    // The first hit exactly as the human evaluation casts it (same tolerance and range).
    const Eigen::Isometry3d& T = truth_->world_from_cam[s.frame];
    const Intrinsics& in = rec->intrinsics();
    const Eigen::Vector3d dir =
        (T.linear() * Eigen::Vector3d((s.pixel.x() - in.cx) / in.fx, (s.pixel.y() - in.cy) / in.fy, 1)).normalized();
    double t = 0;
    ASSERT_TRUE(truth_->terrain.IntersectRay(T.translation(), dir, 0, o.ray_max_range_m, &t, o.ray_tolerance_m));
    const Eigen::Vector3d hit = T.translation() + t * dir;
    Sample at = s;
    at.truth = truth_->terrain.Truth(hit.x(), hit.y());
    // Vertices 5 mm off along a direction that is neither the normal nor the ray (the distance
    // off the surface is then whatever it is), 5 mm off along the true normal, or on the hit.
    Eigen::Vector3d off = Eigen::Vector3d::Zero();
    shift_mm.push_back(i % 3 == 2 ? 0.0 : 5.0);
    surface_mm.push_back(i % 3 == 0 ? NAN : shift_mm.back());
    if (i % 3 == 0) off = Eigen::Vector3d(1, -2, 0.5).normalized() * 0.005;
    if (i % 3 == 1) off = 0.005 * at.truth.normal;
    Json p = PatchJson(at, T, hit + off, at.truth.normal, at.truth.slope_deg, "dong_deg");
    p["footstep_id"] = i + 1;
    if (i % 4 == 1) p["status"] = "rejected_curvature";
    patches.push_back(p);
  }
  const Json human = {{"tool", "trailpatch human"},
                      {"patches", patches},
                      {"failed", {{{"footstep_id", 9999}, {"frame", 0}, {"reason", "too_few_points"}}}}};
  const AccuracyReport r = EvaluateHumanAccuracy(human, "h.json", *truth_, rec->intrinsics(), o);
  ASSERT_EQ(r.patches.size(), samples.size());
  EXPECT_EQ(r.not_evaluated, 1u);
  size_t valid = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const PatchAccuracy& a = r.patches[i];
    ASSERT_NEAR(a.error[kVertex], shift_mm[i], 1e-6) << i;
    if (!std::isnan(surface_mm[i])) {
      ASSERT_NEAR(a.error[kSurface], surface_mm[i], 1e-6) << i;
    }
    ASSERT_LE(a.error[kSurface], a.error[kVertex] + 1e-6) << i;  // The foot is the nearest point.
    ASSERT_LT(a.error[kNormal], 1e-9) << i;
    ASSERT_LT(a.error[kDong], 1e-9) << i;
    ASSERT_LT(a.error[kKmin], 1e-9) << i;
    ASSERT_LT(a.error[kKmax], 1e-9) << i;
    ASSERT_EQ(a.footstep_id, static_cast<long>(i + 1));
    ASSERT_EQ(a.valid, i % 4 != 1);
    valid += a.valid;
  }
  EXPECT_EQ(r.classes[kTerrainClasses].n_valid, valid);
  EXPECT_LT(valid, samples.size());
}

TEST_F(AccuracyTest, PixelRaysHitTheSimulatedFootholds) {
  // Independent of the ray code: the generator projected each annotated foothold to its pixel.
  const auto rec = OpenRecording(*dir_);
  size_t n = 0;
  for (const TruthFootstep& s : truth_->footsteps) {
    if (s.frame < 0) continue;
    Eigen::Vector3d hit;
    ASSERT_TRUE(PixelRayHit(truth_->terrain, truth_->world_from_cam[s.frame], rec->intrinsics(),
                            Eigen::Vector2d(s.u, s.v), AccuracyOptions{}, &hit));
    EXPECT_LT((hit - s.foothold.truth.point).norm(), 1e-4) << "footstep " << s.id;
    ++n;
  }
  EXPECT_GE(n, 1u);
}

TEST_F(AccuracyTest, BadPatchesNameTheFileAndField) {
  Json patch = {{"frame", 20}, {"pixel", {1, 2}}, {"status", "valid"}, {"center", {0, 0, 1}},
                {"normal", {0, 0, -1}}, {"kmin", 0}, {"kmax", 0}, {"patch_dong_deg", 0}};
  auto message = [&](const Json& p) {
    try {
      EvaluateAutoAccuracy(AutoFile(Json::array({p})), "p.json", *truth_, AccuracyOptions{});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(patch),
            "p.json: frames[0].patches[0].frame: frame 20 is out of range (the truth has 20 poses, frames 0..19)");
  patch["frame"] = 2;
  patch["center"] = {0, 1};
  EXPECT_EQ(message(patch), "p.json: frames[0].patches[0].center: expected an array of 3 numbers, got 2");
  patch["center"] = {0, 0, 1};
  patch["normal"] = {0, 0, -2};
  EXPECT_EQ(message(patch), "p.json: frames[0].patches[0].normal: expected a unit vector, got length 2.000000");
  patch["normal"] = {0, 0, -1};
  patch["status"] = "great";
  EXPECT_EQ(message(patch), "p.json: frames[0].patches[0].status: unknown status 'great'");
  patch["status"] = "valid";
  patch.erase("patch_dong_deg");
  EXPECT_EQ(message(patch), "p.json: frames[0].patches[0].patch_dong_deg: missing required field");
}

TEST(AccuracyPipeline, NoiseFreeFlatTerrainGivesNormalsWithinATenthOfADegree) {
  // The real pipeline (ProcessFrame) end to end on a flat floor: depth rendered from the truth
  // poses, patches in the camera frame, the evaluation back in the world. A frame mix-up
  // (R vs R^T, optical vs world axes, a pixel-centre offset) shows as degrees.
  const std::string dir = test::ScratchDir("accuracy_flat");
  SynthOptions so;
  so.seed = test::BaseSeed();
  so.frames = 4;
  so.terrain.kind = "flat";
  so.noise.enabled = false;
  so.render.rgb = false;
  so.threads = 2;
  GenerateSyntheticTrail(dir, so);
  const SynthTruth truth = ReadSynthTruth(dir);
  const AccuracyOptions o;

  // 1. The exact (float) rendered depth, gravity from the truth pose.
  RenderOptions ro = so.render;
  Box2d region;
  for (const auto& T : truth.world_from_cam)
    region.Extend(TerrainRenderer::FrustumFootprint(so.intrinsics, T, ro.max_depth_m));
  const TerrainRenderer renderer(truth.terrain, so.intrinsics, ro, region, 2);
  std::vector<Frame> exact_frames(truth.world_from_cam.size());
  for (size_t i = 0; i < exact_frames.size(); ++i) {
    RenderedFrame rf;
    renderer.Render(truth.world_from_cam[i], &rf);
    Frame& f = exact_frames[i];
    f.index = i;
    f.intrinsics = so.intrinsics;
    f.depth_m = rf.depth_m;
    f.gravity_in_cam = truth.world_from_cam[i].linear().transpose() * Eigen::Vector3d(0, 0, -1);
    f.gravity_source = GravitySource::kImuOrientation;
  }
  auto evaluate = [&](const PipelineOptions& po, const char* name) {
    Json frames = Json::array();
    for (const Frame& f : exact_frames) frames.push_back(FrameResultToJson(ProcessFrame(f, po)));
    const AccuracyReport r = EvaluateAutoAccuracy(Json{{"tool", "trailpatch auto"}, {"frames", frames}}, name, truth, o);
    const ClassAccuracy& all = r.classes[kTerrainClasses];
    std::printf("flat, exact depth, %s: n %zu, normal median %.4f p90 %.4f max %.4f deg, vertex max %.4f mm\n", name,
                all.n, all.metrics[kNormal].median, all.metrics[kNormal].p90, all.metrics[kNormal].max,
                all.metrics[kVertex].max);
    EXPECT_GE(all.n, 200u) << name;
    EXPECT_EQ(r.classes[static_cast<int>(TerrainClass::kGround)].n, all.n) << name;  // Flat: all ground.
    return all;
  };
  // The bilateral filter (stage I) at its smallest spatial sigma leaves the depth as it is, so
  // only the frames are under test: measured max 0.016 deg, 0.03 mm.
  PipelineOptions unfiltered;
  unfiltered.preprocess.bilateral.sigma_s_px = 1.0;
  const ClassAccuracy exact = evaluate(unfiltered, "sigma_s 1 px");
  EXPECT_LT(exact.metrics[kNormal].max, 0.1);
  EXPECT_LT(exact.metrics[kDong].max, 0.1);  // Exact gravity: DoNG error = normal error.
  EXPECT_LT(exact.metrics[kVertex].max, 0.1);
  EXPECT_LT(exact.metrics[kKmax].max, 0.1);
  // With the default filter (PCL's FastBilateralFilter defaults, sigma_s 15 px) the same exact
  // plane tilts: measured median 0.12, p90 0.33, max 0.68 deg, vertex up to 1.5 mm. Guarded
  // with margin: this is the pipeline's own error, which `accuracy` exists to show.
  const ClassAccuracy filtered = evaluate(PipelineOptions{}, "defaults");
  EXPECT_LT(filtered.metrics[kNormal].median, 0.3);
  EXPECT_LT(filtered.metrics[kNormal].max, 1.5);

  // 2. The recording as written (millimetre PNG depth, IMU gravity) through RunAuto's JSON. The
  // millimetre steps alone tilt 10 cm patches at 1-1.7 m by ~0.1-0.5 deg (measured at seed
  // 20140531: median 0.14, p90 0.33, max 0.59 deg); the bounds leave margin.
  AutoRunOptions ao;
  ao.threads = 2;
  ao.progress = false;
  const AutoRun run = RunAuto(*OpenRecording(dir), ao);
  const AccuracyReport rec = EvaluateAutoAccuracy(AutoRunToJson(run), "p.json", truth, o);
  const ClassAccuracy& r_all = rec.classes[kTerrainClasses];
  ASSERT_GE(r_all.n, 200u);
  std::printf("flat, recorded mm depth: n %zu, normal median %.4f p90 %.4f max %.4f deg, vertex median %.3f mm\n",
              r_all.n, r_all.metrics[kNormal].median, r_all.metrics[kNormal].p90, r_all.metrics[kNormal].max,
              r_all.metrics[kVertex].median);
  EXPECT_LT(r_all.metrics[kNormal].median, 0.3);
  EXPECT_LT(r_all.metrics[kNormal].p90, 0.8);
  EXPECT_LT(r_all.metrics[kVertex].median, 1.0);
}

}  // namespace
}  // namespace trailpatch
