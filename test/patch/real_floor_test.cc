// FitPatch on real Kinect data: the three PCL ImageGrabber floor frames (organized PCD, depth
// quantised to 1 mm and to the sensor's disparity steps). Neighbourhoods as the paper's Step 11
// builds them (at most n_f = 50 points drawn at random from the r = 10 cm ball around a seed),
// twice: on the raw cloud (quantisation steps visible) and on the pipeline's own input, Stage I's
// bilateral-filtered cloud C searched by FindNeighbourhood (smooth float32 points whose algebraic
// cost is flat at the rounding level). This is where the LM stopping rules (fit.h, step 5) meet
// real data: at least 95% of the neighbourhoods that reach the LM solve must converge, and none
// may come back with NaN.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "test_util.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/sensor/pcd.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr double kRadiusM = 0.10;  // Paper Step 11: r = 10 cm.
constexpr size_t kMaxPoints = 50;  // n_f.
constexpr double kFocalPx = 525.0;
constexpr int kSeedStridePx = 24;

// Step 11 on an organized cloud: the valid points within kRadiusM of the seed pixel's point,
// searched in the pixel window the ball projects to, then at most kMaxPoints of them at random.
std::vector<Eigen::Vector3d> BallNeighbourhood(const PcdCloud& cloud, int u0, int v0, Rng* rng) {
  const Eigen::Vector3f seed = cloud.points[static_cast<size_t>(v0) * cloud.width + u0];
  const int half = static_cast<int>(std::ceil(kRadiusM * kFocalPx / seed.z()));
  std::vector<Eigen::Vector3d> ball;
  for (int v = std::max(0, v0 - half); v <= std::min(cloud.height - 1, v0 + half); ++v) {
    for (int u = std::max(0, u0 - half); u <= std::min(cloud.width - 1, u0 + half); ++u) {
      const Eigen::Vector3f& p = cloud.points[static_cast<size_t>(v) * cloud.width + u];
      if (p.allFinite() && (p - seed).norm() <= kRadiusM) ball.push_back(p.cast<double>());
    }
  }
  // Partial Fisher-Yates: the first kMaxPoints entries become a uniform random subset.
  const size_t keep = std::min(kMaxPoints, ball.size());
  for (size_t i = 0; i < keep; ++i) std::swap(ball[i], ball[i + rng->Below(ball.size() - i)]);
  ball.resize(keep);
  return ball;
}

struct Tally {
  std::map<FitStatus, int> count;
  int fits = 0;
  std::vector<int> iterations;
};

void Check(const std::vector<Eigen::Vector3d>& pts, const std::string& where, CenterMode center,
           Tally* tally) {
  FitOptions options;
  options.center = center;
  const PatchFit fit = FitPatch(pts, options);
  ++tally->fits;
  ++tally->count[fit.status];
  if (fit.ok()) tally->iterations.push_back(fit.iterations);
  SCOPED_TRACE(where);
  EXPECT_TRUE(fit.patch.k.allFinite() && fit.patch.r.allFinite() && fit.patch.c.allFinite() &&
              fit.patch.d.allFinite());
  EXPECT_TRUE(std::isfinite(fit.residual_rms_m) && std::isfinite(fit.coverage) &&
              std::isfinite(fit.algebraic_rms_m));
}

void Report(const char* what, uint64_t seed, Tally* t) {
  const int ok = t->count[FitStatus::kOk], not_converged = t->count[FitStatus::kNotConverged];
  std::sort(t->iterations.begin(), t->iterations.end());
  std::printf("real floor, %s: %d neighbourhoods; ok %d, not_converged %d, depth_jump %d, "
              "degenerate %d, too_few_points %d; median LM iterations %d\n",
              what, t->fits, ok, not_converged, t->count[FitStatus::kDepthJump],
              t->count[FitStatus::kDegenerate], t->count[FitStatus::kTooFewPoints],
              t->iterations.empty() ? 0 : t->iterations[t->iterations.size() / 2]);
  // The floor fills most of each frame: most seeds give a neighbourhood that reaches the solve.
  EXPECT_GT(ok + not_converged, t->fits / 2) << what;
  EXPECT_GE(ok, 0.95 * (ok + not_converged)) << what << " seed " << seed;
}

const char* const kFrames[] = {"frame_20121214T142255.814212.pcd",
                               "frame_20121214T142256.068683.pcd",
                               "frame_20121214T142256.332395.pcd"};

TEST(FitRealFloor, RawCloudNeighbourhoodsConverge) {
  const std::string dir = test::RequireShared("pcl-testdata/test/grabber_sequences/pcd");
  const uint64_t seed = test::BaseSeed();
  Tally tally, line;  // Default options (kAuto) and kCentroidLine.
  for (int f = 0; f < 3; ++f) {
    const PcdCloud cloud = ReadPcd(dir + "/" + kFrames[f]);
    ASSERT_TRUE(cloud.organized);
    Rng rng(seed, 60 + f);
    for (int v = kSeedStridePx / 2; v < cloud.height; v += kSeedStridePx) {
      for (int u = kSeedStridePx / 2; u < cloud.width; u += kSeedStridePx) {
        if (!cloud.points[static_cast<size_t>(v) * cloud.width + u].allFinite()) continue;
        const auto pts = BallNeighbourhood(cloud, u, v, &rng);
        const std::string where =
            "frame " + std::to_string(f) + " pixel " + std::to_string(u) + "," + std::to_string(v);
        Check(pts, where, CenterMode::kAuto, &tally);
        Check(pts, where, CenterMode::kCentroidLine, &line);
      }
    }
  }
  Report("raw cloud, auto", seed, &tally);
  Report("raw cloud, centroid_line", seed, &line);
}

TEST(FitRealFloor, PipelineNeighbourhoodsOfTheFilteredCloudConverge) {
  const std::string dir = test::RequireShared("pcl-testdata/test/grabber_sequences/pcd");
  const uint64_t seed = test::BaseSeed();
  Tally tally, line;  // Default options (kAuto) and kCentroidLine.
  for (int f = 0; f < 3; ++f) {
    const PcdCloud raw = ReadPcd(dir + "/" + kFrames[f]);
    const Intrinsics intrinsics;  // Kinect defaults: reproduce these clouds exactly (SOURCE.md).
    const PreprocessedFrame pre = Preprocess(PcdDepth(raw), intrinsics);
    NeighbourhoodOptions nopt;
    nopt.seed = seed;
    uint64_t stream = 0;
    for (int v = kSeedStridePx / 2; v < pre.cloud.height; v += kSeedStridePx) {
      for (int u = kSeedStridePx / 2; u < pre.cloud.width; u += kSeedStridePx) {
        const Eigen::Vector3f& centre = pre.cloud.at(u, v);
        if (!centre.allFinite()) continue;
        const Neighbourhood nb = FindNeighbourhood(pre.cloud, intrinsics, centre, ++stream, nopt);
        std::vector<Eigen::Vector3d> pts;
        for (const auto& p : nb.points) pts.push_back(p.cast<double>());
        const std::string where =
            "frame " + std::to_string(f) + " pixel " + std::to_string(u) + "," + std::to_string(v);
        Check(pts, where, CenterMode::kAuto, &tally);
        Check(pts, where, CenterMode::kCentroidLine, &line);
      }
    }
  }
  Report("filtered cloud, FindNeighbourhood, auto", seed, &tally);
  Report("filtered cloud, FindNeighbourhood, centroid_line", seed, &line);
}

}  // namespace
}  // namespace trailpatch
