#include <gtest/gtest.h>

#include <string>

#include "test_util.h"
#include "trailpatch/io/pipeline_json.h"

namespace trailpatch {
namespace {

// An AutoRun built by hand: one frame without gravity, one processed frame with no patches, one
// bad frame. Its JSON carries the typed fields under the documented keys.
AutoRun SmallRun() {
  AutoRun run;
  run.version = "test";
  run.input = {"/data/rec", "trailpatch", "sha256:abc", 3};
  run.summary.frames_requested = 3;
  run.summary.frames_processed = 1;
  run.summary.frames_without_gravity = 1;
  run.summary.bad_frames = 1;
  run.bad_frames.push_back({2, "cannot decode"});
  FrameResult skipped;
  skipped.frame = 0;
  skipped.skip_reason = "no gravity";
  FrameResult processed;
  processed.frame = 1;
  processed.processed = true;
  processed.timings = {1.0, 2.0, 3.0, 6.0, true};
  run.frames = {skipped, processed};
  run.timings.threads = 2;
  run.timings.median_ms = processed.timings;
  run.timings.median_frames = 1;
  run.timings.median_over = kMedianAllWarmup;
  run.timings.frames = {{processed.frame, processed.timings}};  // Processed frames only.
  return run;
}

TEST(PipelineJson, AutoRunKeepsTheDocumentedKeys) {
  const Json j = AutoRunToJson(SmallRun());
  EXPECT_EQ(j["tool"], "trailpatch auto");
  EXPECT_EQ(j["input"]["content_hash"], "sha256:abc");
  EXPECT_EQ(j["input"]["frames_in_recording"], 3);
  EXPECT_TRUE(j["thresholds"].is_null());
  EXPECT_EQ(j["summary"]["frames_without_gravity"], 1);
  EXPECT_EQ(j["bad_frames"][0]["frame"], 2);
  EXPECT_EQ(j["bad_frames"][0]["error"], "cannot decode");
  ASSERT_EQ(j["frames"].size(), 2u);
  EXPECT_EQ(j["frames"][0]["skip_reason"], "no gravity");
  EXPECT_FALSE(j["frames"][0].contains("seeds"));
  EXPECT_EQ(j["frames"][1]["seeds"]["fitted"], 0);
  EXPECT_FALSE(j["frames"][1].contains("timings"));  // Wall clock stays out of P.json.
}

TEST(PipelineJson, TimingsHoldOnlyProcessedFramesAndTheMedians) {
  const Json t = AutoRunTimingsToJson(SmallRun());
  ASSERT_EQ(t["frames"].size(), 1u);
  EXPECT_EQ(t["frames"][0]["frame"], 1);
  EXPECT_EQ(t["frames"][0]["warmup"], true);
  EXPECT_DOUBLE_EQ(t["median_ms"]["total"].get<double>(), 6.0);
  EXPECT_FALSE(t["median_ms"].contains("warmup"));
  EXPECT_EQ(t["median_over"], kMedianAllWarmup);
  EXPECT_TRUE(t["warmup_median_ms"].is_null());
}

TEST(PipelineJson, WriteAutoRunWritesBothFiles) {
  EXPECT_EQ(TimingsPathFor("out/P.json"), "out/P.timings.json");
  EXPECT_EQ(TimingsPathFor("out/P"), "out/P.timings.json");
  const std::string dir = test::ScratchDir("io_write_auto_run");
  const AutoRun run = SmallRun();
  WriteAutoRun(run, dir + "/p.json");
  EXPECT_EQ(ReadJsonFile(dir + "/p.json"), AutoRunToJson(run));
  EXPECT_EQ(ReadJsonFile(dir + "/p.timings.json"), AutoRunTimingsToJson(run));
}

}  // namespace
}  // namespace trailpatch
