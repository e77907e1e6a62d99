// The pipeline on the synthetic trail against the generator's analytic truth: at every valid
// patch centre, the fitted normal and principal curvatures are compared with the terrain's exact
// ones (Terrain::Truth), and the patch DoNG with the true slope. The error distributions are
// printed (the issue asks for them) and bounded; the bounds are the measured values with margin,
// a regression guard for the filter, the neighbourhood and the fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "test_util.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/stats/statistics.h"
#include "trailpatch/synth/trail_generator.h"

namespace trailpatch {
namespace {

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

void Print(const char* name, const std::vector<double>& v) {
  std::printf("%-26s n=%zu  median %.4f  p90 %.4f  max %.4f\n", name, v.size(), Quantile(v, 0.5),
              Quantile(v, 0.9), Quantile(v, 1.0));
}

TEST(PipelineSynthTruth, PatchNormalsCurvaturesAndDongMatchTheTerrain) {
  const std::string dir = test::ScratchDir("pipeline_synth_truth");
  SynthOptions so;
  so.seed = test::BaseSeed();
  so.frames = 90;
  GenerateSyntheticTrail(dir, so);
  const auto rec = OpenRecording(dir);
  const SynthTruth truth = ReadSynthTruth(dir);
  const PipelineOptions o;
  std::vector<double> normal_err_deg, kmin_err, kmax_err, dong_err_deg, gravity_err_deg;
  size_t valid = 0, fitted = 0;
  for (size_t i = 0; i < rec->size(); i += 6) {
    const Frame f = rec->Read(i);
    ASSERT_TRUE(f.has_gravity()) << f.gravity_note;
    const Eigen::Isometry3d& T = truth.world_from_cam[i];
    const Eigen::Vector3d g_true = T.linear().transpose() * Eigen::Vector3d(0, 0, -1);
    gravity_err_deg.push_back(std::acos(std::clamp(f.gravity_in_cam.dot(g_true), -1.0, 1.0)) *
                              180 / M_PI);
    const FrameResult r = ProcessFrame(f, o);
    ASSERT_TRUE(r.processed);
    for (const AutoPatch& p : r.patches) {
      if (p.status == AutoPatchStatus::kFitFailed) continue;
      ++fitted;
      if (p.status != AutoPatchStatus::kValid) continue;
      ++valid;
      const Eigen::Vector3d c = T * p.fit.patch.c;
      const SurfaceTruth st = truth.terrain.Truth(c.x(), c.y());
      const Eigen::Vector3d n = T.linear() * p.fit.patch.Normal();
      normal_err_deg.push_back(std::acos(std::clamp(n.dot(st.normal), -1.0, 1.0)) * 180 / M_PI);
      kmin_err.push_back(std::abs(p.fit.patch.kmin() - st.kmin));
      kmax_err.push_back(std::abs(p.fit.patch.kmax() - st.kmax));
      dong_err_deg.push_back(std::abs(p.patch_dong_deg - st.slope_deg));
    }
  }
  std::printf("valid %zu of %zu fitted patches\n", valid, fitted);
  Print("IMU gravity error [deg]", gravity_err_deg);
  Print("normal error [deg]", normal_err_deg);
  Print("|kmin - truth| [1/m]", kmin_err);
  Print("|kmax - truth| [1/m]", kmax_err);
  Print("|DoNG - true slope| [deg]", dong_err_deg);
  ASSERT_GE(valid, 300u);
  EXPECT_GE(static_cast<double>(valid) / fitted, 0.95);
  // Bounds: the values measured at seed 20140531 (1498 valid patches: normal 0.39 / 5.2 deg
  // median / p90, |dkmin| 0.14 / 0.65, |dkmax| 0.16 / 1.85 1/m, DoNG 0.25 / 3.9 deg) with margin.
  EXPECT_LT(Quantile(normal_err_deg, 0.5), 1.0);
  EXPECT_LT(Quantile(normal_err_deg, 0.9), 8.0);
  EXPECT_LT(Quantile(dong_err_deg, 0.5), 1.0);
  EXPECT_LT(Quantile(dong_err_deg, 0.9), 6.0);
  EXPECT_LT(Quantile(kmin_err, 0.5), 0.4);
  EXPECT_LT(Quantile(kmax_err, 0.5), 0.4);
  EXPECT_LT(Quantile(kmin_err, 0.9), 1.5);
  EXPECT_LT(Quantile(kmax_err, 0.9), 3.5);
  EXPECT_LT(Quantile(gravity_err_deg, 1.0), 1.0);
}

}  // namespace
}  // namespace trailpatch
