#include "trailpatch/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}


// Stream ids: distinct per (frame, purpose, index) so no two random draws share a sequence.
uint64_t Stream(size_t frame, uint64_t purpose, size_t index) {
  return SplitMix64((static_cast<uint64_t>(frame) << 24) ^ (purpose << 20) ^ index);
}

// Step 10: a random n_s of the salient seeds (partial Fisher-Yates), back in raster order so the
// output reads in image order; *dropped counts the rest.
std::vector<int> ChooseSeeds(std::vector<int> kept, int max_seeds, uint64_t seed, size_t frame,
                             int* dropped) {
  if (static_cast<int>(kept.size()) <= max_seeds) return kept;
  Rng rng(seed, Stream(frame, 1, 0));
  for (int i = 0; i < max_seeds; ++i) {
    const size_t j = i + rng.Below(kept.size() - i);
    std::swap(kept[i], kept[j]);
  }
  *dropped = static_cast<int>(kept.size()) - max_seeds;
  kept.resize(max_seeds);
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace

StatusCounts FrameResult::Counts() const {
  StatusCounts c;
  for (const AutoPatch& p : patches) c.Add(p.fit.status);
  return c;
}

FrameResult ProcessFrame(const Frame& frame, const PipelineOptions& options) {
  ThrowIfInvalid(options, "pipeline options");
  FrameResult r;
  r.frame = frame.index;
  r.timestamp_s = frame.timestamp_s;
  r.gravity_source = frame.gravity_source;
  if (!frame.has_gravity() || !frame.gravity_in_cam.allFinite()) {
    r.skip_reason = "no gravity: " + frame.gravity_note;
    return r;
  }
  r.processed = true;
  r.gravity_in_cam = frame.gravity_in_cam;
  const auto t0 = Clock::now();

  // Per-thread buffers, reused frame after frame: the images, clouds and integral tables are
  // megabytes each, and fresh ones cost page faults and zeroing on every frame. Their content
  // is rebuilt in full for each frame, so results do not depend on what ran before.
  thread_local PreprocessedFrame pre;
  thread_local IntegralMoments moments;
  thread_local SaliencyResult sal;

  // Stage I (steps 2-4).
  // C itself is not built: the neighbourhood search reads its points from the filtered depth.
  Preprocess(frame.depth_m, frame.intrinsics, options.preprocess, &pre, /*full_cloud=*/false);
  const auto t1 = Clock::now();

  // Stages II-III (steps 5-9).
  moments.Build(pre.down_cloud);
  ComputeSaliency(pre.down_cloud, pre.down_intrinsics, moments, frame.gravity_in_cam,
                  options.saliency, &sal);
  r.fixation_point = sal.fixation_point;
  r.counts = sal.counts;
  const auto t2 = Clock::now();

  const std::vector<int> chosen =
      ChooseSeeds(sal.kept, options.max_seeds, options.seed, frame.index, &r.subsampled_out);

  // Steps 11-15 at each chosen seed (pipeline/patch_at_point.h).
  const PatchAtPointOptions stage4 = StageFourOptions(options);
  std::vector<Eigen::Vector3d> scratch;
  r.patches.reserve(chosen.size());
  const bool raw = options.patch_cloud == PatchCloud::kRaw;
  const DepthImage& patch_depth = raw ? frame.depth_m : pre.depth_m;
  const Intrinsics& patch_intrinsics = raw ? frame.intrinsics : pre.intrinsics;
  for (size_t k = 0; k < chosen.size(); ++k) {
    const Seed& s = sal.seeds[chosen[k]];
    // The anchor (kRay): the seed's viewing ray, so the patch describes the ground at the seed.
    PointPatch pp = PatchAtPoint(patch_depth, patch_intrinsics, s.point, s.point.cast<double>(),
                                 frame.gravity_in_cam, Stream(frame.index, 2, chosen[k]), stage4,
                                 &scratch);
    if (pp.neighbourhood_points == 0) {
      ++r.no_neighbourhood;
      continue;
    }
    AutoPatch p;
    p.frame = frame.index;
    p.pixel = FullResolutionPixel(s.pixel.x(), s.pixel.y(), options.preprocess.downsample.factor);
    p.seed_point = s.point;
    p.seed_don_deg = s.don_deg;
    p.seed_dong_deg = s.dong_deg;
    p.neighbourhood_points = pp.neighbourhood_points;
    p.fit = std::move(pp.fit);
    p.patch_dong_deg = pp.patch_dong_deg;
    r.patches.push_back(std::move(p));
  }
  const auto t3 = Clock::now();
  r.timings = {Ms(t0, t1), Ms(t1, t2), Ms(t2, t3), Ms(t0, t3)};
  thread_local bool warm = false;
  r.timings.warmup = !warm;
  warm = true;
  return r;
}

}  // namespace trailpatch
