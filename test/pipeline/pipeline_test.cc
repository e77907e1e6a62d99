#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "test_util.h"
#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/stats/statistics.h"

namespace trailpatch {
namespace {

std::unique_ptr<Recording> FloorFrames() {
  return OpenRecording(test::RequireShared("pcl-testdata/test/grabber_sequences/pclzf"));
}

// Real floor frames (camera looking down at a carpet, gravity from the floor plane): the
// validated patches are near-flat and nearly level, as a floor is.
TEST(Pipeline, RealFloorFramesGiveFlatLevelPatches) {
  const auto rec = FloorFrames();
  const PipelineOptions o;
  for (size_t i = 0; i < rec->size(); ++i) {
    const Frame f = rec->Read(i);
    const FrameResult r = ProcessFrame(f, o);
    ASSERT_TRUE(r.processed) << r.skip_reason;
    EXPECT_EQ(r.counts.roi_seeds, r.counts.no_normal + r.counts.removed_don +
                                      r.counts.removed_dong + r.counts.kept);
    EXPECT_EQ(static_cast<int>(r.patches.size()) + r.no_neighbourhood,
              std::min(r.counts.kept, o.max_seeds));
    std::vector<double> kmin, kmax, dong, patch_dong;
    for (const AutoPatch& p : r.patches) {
      if (p.fit.status != FitStatus::kOk) continue;
      kmin.push_back(p.fit.patch.kmin());
      kmax.push_back(p.fit.patch.kmax());
      dong.push_back(p.seed_dong_deg);
      patch_dong.push_back(p.patch_dong_deg);
      // By construction (steps 8, 9, 13, 14).
      EXPECT_LE(p.seed_don_deg, o.saliency.don_max_deg);
      EXPECT_LE(p.seed_dong_deg, o.saliency.dong_max_deg);
      EXPECT_GE(p.fit.patch.kmin(), o.validation.min_curvature_per_m);
      EXPECT_LE(p.fit.patch.kmax(), o.validation.max_curvature_per_m);
      EXPECT_LE(p.fit.residual_rms_m, o.validation.max_residual_rms_m);
    }
    ASSERT_GE(kmin.size(), 40u) << "frame " << i;
    EXPECT_LT(std::abs(Median(kmin)), 2.0) << "frame " << i;
    EXPECT_LT(std::abs(Median(kmax)), 2.0) << "frame " << i;
    EXPECT_LT(Median(dong), 15.0) << "frame " << i;
    EXPECT_LT(Median(patch_dong), 15.0) << "frame " << i;
  }
}

TEST(Pipeline, FrameWithoutGravityIsReportedNotGuessed) {
  const auto rec = FloorFrames();
  Frame f = rec->Read(0);
  f.gravity_source = GravitySource::kNone;
  f.gravity_note = "no IMU orientation sample within 0.05 s";
  const FrameResult r = ProcessFrame(f, PipelineOptions{});
  EXPECT_FALSE(r.processed);
  EXPECT_NE(r.skip_reason.find("no IMU orientation sample"), std::string::npos);
  EXPECT_EQ(FrameResultToJson(r)["processed"], false);
}

TEST(Pipeline, OutputIsByteIdenticalForASeedWhateverTheThreadCount) {
  const auto rec = FloorFrames();
  AutoRunOptions o;
  o.progress = false;
  o.threads = 1;
  const std::string one = DumpJson(AutoRunToJson(RunAuto(*rec, o)));
  o.threads = 3;
  const std::string three = DumpJson(AutoRunToJson(RunAuto(*rec, o)));
  EXPECT_EQ(one, three);
  o.pipeline.seed = 2;  // Another seed draws other seeds.
  EXPECT_NE(DumpJson(AutoRunToJson(RunAuto(*rec, o))), one);
}

TEST(Pipeline, ThresholdsTightenTheSaliencyTests) {
  const auto rec = FloorFrames();
  const Frame f = rec->Read(1);
  PipelineOptions o;
  const FrameResult base = ProcessFrame(f, o);
  Thresholds t;
  t.dong_max_deg = 5.0;
  ApplyThresholds(t, &o);
  const FrameResult tight = ProcessFrame(f, o);
  EXPECT_GT(tight.counts.removed_dong, base.counts.removed_dong);
  for (const AutoPatch& p : tight.patches) EXPECT_LE(p.seed_dong_deg, 5.0);
}

TEST(Pipeline, OutputNamesEveryDocumentedField) {
  const auto rec = FloorFrames();
  AutoRunOptions o;
  o.progress = false;
  o.frames = {0};
  const AutoRun r = RunAuto(*rec, o);
  const Json output = AutoRunToJson(r), timings = AutoRunTimingsToJson(r);
  const Json& frame = output["frames"][0];
  for (const char* k : {"timestamp_s", "gravity", "gravity_source", "seeds", "patches"})
    EXPECT_TRUE(frame.contains(k)) << k;
  EXPECT_EQ(frame["gravity_source"], "ground_plane");
  bool seen_valid = false;
  for (const Json& p : frame["patches"]) {
    if (p["status"] != "valid") continue;
    seen_valid = true;
    for (const char* k : {"frame", "pixel", "status", "kmin", "kmax", "don_deg", "dong_deg",
                          "residual_rms_m", "coverage", "normal", "center", "k", "r", "d",
                          "surface", "boundary"})
      EXPECT_TRUE(p.contains(k)) << k;
  }
  EXPECT_TRUE(seen_valid);
  EXPECT_TRUE(output["options"].contains("validation"));
  EXPECT_EQ(output["input"]["format"], "pclzf");
  EXPECT_EQ(output["input"]["content_hash"].get<std::string>().rfind("sha256:", 0), 0u);
  EXPECT_EQ(r.input.format, "pclzf");
  EXPECT_EQ(output["summary"]["valid"], r.summary.valid);
  EXPECT_TRUE(timings["median_ms"].contains("stage4"));
}

// Each thread's first frame allocates the per-thread buffers; the timings flag it and leave it
// out of the medians (on a fresh thread with one worker: exactly the first frame).
TEST(Pipeline, TimingsReportEachThreadsFirstFrameApart) {
  const auto rec = FloorFrames();
  ASSERT_GE(rec->size(), 3u);
  AutoRunOptions o;
  o.threads = 1;
  o.progress = false;
  AutoRun r;
  std::thread fresh([&] { r = RunAuto(*rec, o); });  // A thread ProcessFrame has not run on.
  fresh.join();
  const Json t = AutoRunTimingsToJson(r);
  ASSERT_EQ(t["frames"].size(), rec->size());
  std::vector<double> steady;
  for (size_t i = 0; i < t["frames"].size(); ++i) {
    const Json& f = t["frames"][i];
    EXPECT_EQ(f["warmup"].get<bool>(), i == 0) << i;
    if (i > 0) steady.push_back(f["total"].get<double>());
  }
  EXPECT_EQ(t["warmup_frames"], 1);
  EXPECT_EQ(t["median_frames"], rec->size() - 1);
  EXPECT_EQ(t["median_over"], "frames after each thread's first");
  EXPECT_DOUBLE_EQ(t["median_ms"]["total"].get<double>(), Median(steady));
  EXPECT_DOUBLE_EQ(t["warmup_median_ms"]["total"].get<double>(),
                   t["frames"][0]["total"].get<double>());
  // Again on the same (now warm) thread would flag nothing; a single-frame run on a fresh thread
  // has only its warm-up frame, and the medians are then of it.
  o.frames = {0};
  std::thread single([&] { r = RunAuto(*rec, o); });
  single.join();
  EXPECT_EQ(AutoRunTimingsToJson(r)["median_over"], "all frames (each was its thread's first)");
  EXPECT_EQ(r.timings.median_frames, 1u);
}

}  // namespace
}  // namespace trailpatch
