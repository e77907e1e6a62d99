// Patch serialisation: JSON round trip and errors naming the field; the paper's 32-byte form.
#include "trailpatch/io/patch_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

TEST(PatchSerialize, JsonRoundTripIsExact) {
  Rng rng(test::BaseSeed(), 70);
  for (int trial = 0; trial < 50; ++trial) {
    const Patch p = test::RandomPatch(static_cast<SurfaceType>(trial % 5), &rng);
    const Json j = ParseJson(DumpJson(PatchToJson(p)), "patch.json");
    EXPECT_DOUBLE_EQ(j["kmin"].get<double>(), p.kmin());
    EXPECT_NEAR(j["normal"][2].get<double>(), p.Normal().z(), 1e-15);
    const Patch back = PatchFromJson(JsonReader(j, "patch.json"));
    EXPECT_EQ(back.surface, p.surface);
    EXPECT_EQ(back.boundary, p.boundary);
    EXPECT_EQ(back.k, p.k);
    EXPECT_EQ(back.r, p.r);
    EXPECT_EQ(back.c, p.c);
    EXPECT_EQ(back.d, p.d);
  }
}

TEST(PatchSerialize, JsonErrorsNameTheFileAndField) {
  Patch p;
  p.k = {1.0, 2.0};
  p.d = {0.1, 0.05};
  auto error_of = [](const Json& j) {
    try {
      PatchFromJson(JsonReader(j, "p.json"));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Json j = PatchToJson(p);
  j["surface"] = "saddle";
  EXPECT_NE(error_of(j).find("p.json"), std::string::npos);
  EXPECT_NE(error_of(j).find("surface"), std::string::npos);
  j = PatchToJson(p);
  j["colour"] = 3;
  EXPECT_NE(error_of(j).find("colour"), std::string::npos);
  j = PatchToJson(p);
  j.erase("center");
  EXPECT_NE(error_of(j).find("center"), std::string::npos);
  j = PatchToJson(p);
  j["d"] = Json::array({0.1, -0.2});
  EXPECT_NE(error_of(j).find("d"), std::string::npos);
  j = PatchToJson(p);
  j["k"] = Json::array({1.0});
  EXPECT_NE(error_of(j).find("k"), std::string::npos);
}

TEST(PatchSerialize, FitJsonHasTheCliFieldsAndNoNaN) {
  Rng rng(test::BaseSeed(), 71);
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  FitOptions options;
  options.compute_covariance = true;
  const PatchFit fit = FitPatch(test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng), options);
  ASSERT_TRUE(fit.ok());
  const Json j = PatchFitToJson(fit, true);
  for (const char* key : {"status", "surface", "boundary", "k", "kmin", "kmax", "r", "center",
                          "normal", "d", "residual_rms_m", "coverage", "iterations", "solver_exit", "covariance",
                          "covariance_rank", "normal_covariance"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["covariance"].size(), 8u);
  EXPECT_EQ(j["covariance"][7].size(), 8u);
  EXPECT_DOUBLE_EQ(j["covariance"][0][0].get<double>(), fit.covariance(0, 0));
  // A failed fit keeps every key, with finite zeros (JSON has no NaN).
  const PatchFit failed = FitPatch(std::vector<Eigen::Vector3d>(3, Eigen::Vector3d(0, 0, 1)), options);
  const Json f = PatchFitToJson(failed, true);
  EXPECT_EQ(f["status"], "too_few_points");
  EXPECT_EQ(f["solver_exit"], "none");
  EXPECT_EQ(f["solver_exit"], "none");
  EXPECT_EQ(f["kmin"].get<double>(), 0.0);
  EXPECT_EQ(f.dump().find("null"), std::string::npos);
}

TEST(PatchSerialize, PackedFormIs32BytesOfFloat32) {
  Rng rng(test::BaseSeed(), 72);
  for (int trial = 0; trial < 50; ++trial) {
    const Patch p = test::RandomPatch(static_cast<SurfaceType>(trial % 5), &rng);
    const PackedPatch bytes = PackPatch(p);
    static_assert(sizeof(PackedPatch) == 32, "the paper's 32 bytes");
    // Little-endian float32 kx first.
    float kx;
    uint32_t u = 0;
    for (int b = 0; b < 4; ++b) u |= static_cast<uint32_t>(bytes[b]) << (8 * b);
    std::memcpy(&kx, &u, 4);
    EXPECT_EQ(kx, static_cast<float>(p.k.x()));
    const Patch back = UnpackPatch(bytes, p.d, 0.1);
    EXPECT_EQ(back.surface, p.surface);  // The test curvatures are far from the type boundaries.
    EXPECT_EQ(back.boundary, p.boundary);
    EXPECT_LT((back.k - p.k).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, p.k.cwiseAbs().maxCoeff()));
    EXPECT_LT((back.c - p.c).norm(), 1e-6);
    EXPECT_LT(test::AngleBetween(back.Normal(), p.Normal()), 1e-6);
  }
  PackedPatch bad = PackPatch(Patch());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bad.data() + 20, &nan, 4);  // cx (little-endian hosts only).
  try {
    UnpackPatch(bad, {0.1, 0.1}, 0.1, "patches.bin");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("patches.bin"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cx"), std::string::npos);
  }
}

}  // namespace
}  // namespace trailpatch
