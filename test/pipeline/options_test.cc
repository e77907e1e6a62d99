#include <gtest/gtest.h>

#include "test_util.h"
#include "trailpatch/pipeline/options.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

using test::ErrorOf;

// Stages I-III and the numbers of stage IV are the paper's in every profile, but n_f: the
// accurate profile's jet fit takes 100 points (AccurateNeighbourhoodOptions), the paper's 50.
TEST(PipelineOptions, DefaultsAreThePapers) {
  const PipelineOptions o;
  EXPECT_TRUE(o.Check());
  EXPECT_EQ(o.saliency.fixation.l_d_m, 1.0);
  EXPECT_EQ(o.saliency.fixation.l_f_m, 1.2);
  EXPECT_EQ(o.saliency.fixation.roi_radius_m, 0.7);
  EXPECT_EQ(o.saliency.normals.radius_m, 0.10);
  EXPECT_EQ(o.saliency.don_max_deg, 15.0);
  EXPECT_EQ(o.saliency.dong_max_deg, 35.0);
  EXPECT_EQ(o.max_seeds, 100);
  EXPECT_EQ(o.neighbourhood.max_points, 100);
  EXPECT_EQ(PipelineOptions::ForProfile("paper").neighbourhood.max_points, 50);
  EXPECT_EQ(o.neighbourhood.radius_m, 0.10);
  EXPECT_EQ(o.validation.min_curvature_per_m, -13.6);
  EXPECT_EQ(o.validation.max_curvature_per_m, 19.7);
  EXPECT_EQ(o.validation.max_residual_rms_m, 0.01);
  EXPECT_TRUE(o.validation.check_coverage);
  EXPECT_EQ(o.preprocess.downsample.factor, 2);
}

TEST(PipelineOptions, JsonRoundTripAndPartialOverride) {
  PipelineOptions a;
  const Json overrides = ParseJson(
      R"({"max_seeds": 40, "fixation": {"l_f_m": 1.5}, "validation": {"check_coverage": false},
          "fit": {"center": "free", "surface_order": 2, "robust_c": 2.5}, "seed": 9})",
      "c.json");
  a.UpdateFromJson(JsonReader(overrides, "c.json"));
  EXPECT_EQ(a.max_seeds, 40);
  EXPECT_EQ(a.saliency.fixation.l_f_m, 1.5);
  EXPECT_EQ(a.saliency.fixation.l_d_m, 1.0);  // Untouched.
  EXPECT_FALSE(a.validation.check_coverage);
  EXPECT_EQ(a.fit.center, CenterMode::kFree);
  EXPECT_EQ(a.fit.robust_c, 2.5);
  EXPECT_TRUE(a.Check());  // robust_c is ignored by the paraboloid (surface_order 2).
  EXPECT_EQ(a.seed, 9u);
  // The accurate profile's quartic jet needs the ray centre: another centre alone is an error
  // that says what to change.
  PipelineOptions c;
  const Json free_only = ParseJson(R"({"fit": {"center": "free"}})", "c.json");
  EXPECT_NE(ErrorOf([&] { c.UpdateFromJson(JsonReader(free_only, "c.json")); })
                .find("surface_order: 4 needs center ray"),
            std::string::npos);
  PipelineOptions b;
  const Json all = a.ToJson();
  b.UpdateFromJson(JsonReader(all, "resolved"));
  EXPECT_EQ(DumpJson(b.ToJson()), DumpJson(all));
}

TEST(PipelineOptions, UnknownKeysAndBadValuesNameTheField) {
  PipelineOptions o;
  const Json typo = ParseJson(R"({"fixation": {"l_f": 1.5}})", "c.json");
  EXPECT_NE(ErrorOf([&] { o.UpdateFromJson(JsonReader(typo, "c.json")); }).find("c.json: fixation.l_f: unknown key"),
            std::string::npos);
  const Json bad = ParseJson(R"({"max_seeds": 0})", "c.json");
  EXPECT_NE(ErrorOf([&] { o.UpdateFromJson(JsonReader(bad, "c.json")); }).find("max_seeds"),
            std::string::npos);
  const Json type = ParseJson(R"({"validation": {"check_coverage": "yes"}})", "c.json");
  EXPECT_EQ(ErrorOf([&] { o.UpdateFromJson(JsonReader(type, "c.json")); }),
            "c.json: validation.check_coverage: expected true or false, got string");
}

// The two profiles (issue 13): accurate, the default, differs from paper in stage IV only.
TEST(PipelineOptions, ProfilesDifferInStageFourOnly) {
  const PipelineOptions acc;
  const PipelineOptions paper = PipelineOptions::ForProfile("paper");
  EXPECT_EQ(acc.profile, "accurate");
  EXPECT_EQ(DumpJson(PipelineOptions::ForProfile("accurate").ToJson()), DumpJson(acc.ToJson()));
  EXPECT_EQ(acc.patch_cloud, PatchCloud::kRaw);
  EXPECT_EQ(acc.patch_smoothing_px, kAccurateSmoothingPx);
  EXPECT_EQ(acc.fit.center, CenterMode::kRay);
  EXPECT_GT(acc.fit.ray_kernel_m, 0.0);
  EXPECT_EQ(acc.fit.surface_order, 4);
  EXPECT_EQ(acc.fit.robust_c, 3.0);
  EXPECT_EQ(acc.neighbourhood.max_points, 100);
  EXPECT_EQ(paper.profile, "paper");
  EXPECT_EQ(paper.patch_cloud, PatchCloud::kFiltered);
  EXPECT_EQ(paper.patch_smoothing_px, 0);
  EXPECT_EQ(paper.fit.center, CenterMode::kAuto);
  EXPECT_EQ(paper.fit.ray_kernel_m, 0.0);
  EXPECT_EQ(paper.fit.surface_order, 2);
  EXPECT_EQ(paper.fit.robust_c, 0.0);
  EXPECT_EQ(paper.neighbourhood.max_points, 50);
  EXPECT_TRUE(paper.Check());
  // Everything else is the same.
  Json a = acc.ToJson(), p = paper.ToJson();
  for (Json* j : {&a, &p}) {
    for (const char* k : {"profile", "patch_cloud", "patch_smoothing_px"}) j->erase(k);
    (*j)["fit"].erase("center");
    (*j)["fit"].erase("ray_kernel_m");
    (*j)["fit"].erase("surface_order");
    (*j)["fit"].erase("robust_c");
    (*j)["neighbourhood"].erase("max_points");
  }
  EXPECT_EQ(DumpJson(a), DumpJson(p));
  EXPECT_NE(ErrorOf([] { PipelineOptions::ForProfile("fast"); }).find("profile"), std::string::npos);
}

// "profile" in a config resets every field to that profile's, then the other keys apply.
TEST(PipelineOptions, AConfigsProfileResetsThenItsKeysApply) {
  PipelineOptions o;
  o.max_seeds = 7;
  const Json j = ParseJson(R"({"profile": "paper", "fit": {"center": "ray"}, "patch_cloud": "raw"})",
                           "c.json");
  o.UpdateFromJson(JsonReader(j, "c.json"));
  EXPECT_EQ(o.profile, "paper");
  EXPECT_EQ(o.max_seeds, 100);  // Reset by the profile.
  EXPECT_EQ(o.fit.center, CenterMode::kRay);
  EXPECT_EQ(o.patch_cloud, PatchCloud::kRaw);
  EXPECT_EQ(o.patch_smoothing_px, 0);  // The paper profile's, not overridden.
  const Json bad = ParseJson(R"({"profile": "fast"})", "c.json");
  EXPECT_EQ(ErrorOf([&] { o.UpdateFromJson(JsonReader(bad, "c.json")); }),
            "c.json: profile: expected accurate or paper, got 'fast'");
  const Json cloud = ParseJson(R"({"patch_cloud": "smooth"})", "c.json");
  EXPECT_EQ(ErrorOf([&] { o.UpdateFromJson(JsonReader(cloud, "c.json")); }),
            "c.json: patch_cloud: expected filtered or raw");
  const Json smooth = ParseJson(R"({"patch_smoothing_px": 9})", "c.json");
  EXPECT_NE(ErrorOf([&] { o.UpdateFromJson(JsonReader(smooth, "c.json")); }).find("patch_smoothing_px"),
            std::string::npos);
  const Json center = ParseJson(R"({"fit": {"center": "vertex"}})", "c.json");
  EXPECT_EQ(ErrorOf([&] { o.UpdateFromJson(JsonReader(center, "c.json")); }),
            "c.json: fit.center: expected auto, free, centroid_line or ray");
}

TEST(Thresholds, ReadAndApply) {
  const std::string dir = test::ScratchDir("thresholds");
  WriteFileAtomic(dir + "/t.json",
                  R"({"don_max_deg": 12, "dong_max_deg": 20, "kmin_min": -10, "kmax_max": 11,
                      "source": {"from": "test"}})");
  const ThresholdsFile t = ThresholdsFile::Read(dir + "/t.json");
  PipelineOptions o;
  ApplyThresholds(t.values, &o);
  EXPECT_EQ(o.saliency.don_max_deg, 12);
  EXPECT_EQ(o.saliency.dong_max_deg, 20);
  EXPECT_EQ(o.validation.min_curvature_per_m, -10);
  EXPECT_EQ(o.validation.max_curvature_per_m, 11);
  WriteFileAtomic(dir + "/bad.json", R"({"don_max_deg": 12, "dong_max_deg": 20, "kmin_min": 5, "kmax_max": 1})");
  EXPECT_NE(ErrorOf([&] { ThresholdsFile::Read(dir + "/bad.json"); }).find("kmin_min"),
            std::string::npos);
}

}  // namespace
}  // namespace trailpatch
