// sensor/convert.h without the CLI: the canonical conversion is a lossless copy of integer depth
// (and RGB), skips and reports bad frames without leaving a hole, does not depend on the thread
// count, and fails naming the source when nothing decodes; the bag conversion's time base and its
// file.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_scene.h"
#include "test_util.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/convert.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

// The annotation tests' analytic scene (mm depth, RGB, IMU orientation), 64x48, `frames` frames.
std::string WriteSceneRecording(const std::string& name, int frames) {
  const std::string dir = test::ScratchDir(name) + "/rec";
  test::WriteTestRecording(test::MakeScene(64, 48, frames), dir);
  return dir;
}

TEST(ConvertToCanonical, IntegerDepthIsCopiedLosslessly) {
  const std::string in = WriteSceneRecording("convert_lossless_in", 3);
  const std::string out = test::ScratchDir("convert_lossless_out");
  const auto a = OpenRecording(in);
  const CanonicalConvertSummary s = ConvertToCanonical(*a, in, out, CanonicalConvertOptions());
  EXPECT_EQ(s.frames_in, 3u);
  EXPECT_EQ(s.frames_written, 3u);
  EXPECT_EQ(s.frames_skipped, 0u);
  EXPECT_TRUE(s.lossless);
  EXPECT_EQ(s.depth_scale_m, a->depth_scale_m());
  EXPECT_EQ(s.max_rounding_error_m, 0.0);
  const auto b = OpenRecording(out);
  ASSERT_EQ(b->size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const Frame fa = a->Read(i), fb = b->Read(i);
    EXPECT_EQ(fa.depth_raw.data, fb.depth_raw.data);
    EXPECT_EQ(fa.rgb.data, fb.rgb.data);
    EXPECT_EQ(a->entry(i).timestamp_s, b->entry(i).timestamp_s);
  }
  EXPECT_EQ(a->imu().size(), b->imu().size());
  const Json source = ReadJsonFile(out + "/recording.json")["source"];
  EXPECT_EQ(source["tool"], "trailpatch convert");
  EXPECT_EQ(source["from_format"], "trailpatch");
  EXPECT_EQ(source["from_path"], std::filesystem::absolute(in).lexically_normal().string());
  EXPECT_EQ(source["skipped_frames"], Json::array());
}

TEST(ConvertToCanonical, BadFramesAreReportedAndTheRestRenumberedOnAnyThreadCount) {
  const std::string in = WriteSceneRecording("convert_bad_in", 5);
  WriteFileAtomic(in + "/depth/000001.png", "garbage");
  const auto rec = OpenRecording(in);
  std::string frames_csv;
  for (int threads : {1, 3}) {
    const std::string out = test::ScratchDir("convert_bad_out_" + std::to_string(threads));
    CanonicalConvertOptions o;
    o.threads = threads;
    std::vector<size_t> reported;
    o.on_skipped = [&](size_t frame, const std::string& error) {
      reported.push_back(frame);
      EXPECT_NE(error.find("000001.png"), std::string::npos) << error;
    };
    const CanonicalConvertSummary s = ConvertToCanonical(*rec, in, out, o);
    EXPECT_EQ(reported, std::vector<size_t>{1});
    EXPECT_EQ(s.frames_written, 4u);
    EXPECT_EQ(s.frames_skipped, 1u);
    const auto b = OpenRecording(out);
    ASSERT_EQ(b->size(), 4u);
    EXPECT_EQ(b->entry(1).timestamp_s, rec->entry(2).timestamp_s);  // No hole where 1 was.
    const Json skipped = ReadJsonFile(out + "/recording.json")["source"]["skipped_frames"];
    ASSERT_EQ(skipped.size(), 1u);
    EXPECT_EQ(skipped[0]["frame"], 1);
    if (frames_csv.empty()) frames_csv = ReadFileToString(out + "/frames.csv");
    EXPECT_EQ(ReadFileToString(out + "/frames.csv"), frames_csv) << "threads " << threads;
  }
}

TEST(ConvertToCanonical, NothingDecodableIsAnErrorNamingTheSource) {
  const std::string in = WriteSceneRecording("convert_none_in", 2);
  for (const char* f : {"/depth/000000.png", "/depth/000001.png"}) WriteFileAtomic(in + f, "x");
  const auto rec = OpenRecording(in);
  const std::string out = test::ScratchDir("convert_none_out");
  EXPECT_EQ(test::ErrorOf([&] { ConvertToCanonical(*rec, in, out, CanonicalConvertOptions()); }),
            in + ": no frame could be decoded; nothing written");
  EXPECT_FALSE(std::filesystem::exists(out + "/recording.json"));
}

TEST(AutoRosbagTimeBase, SmallestWholeSecondKeepingEverySampleAtOrAboveZero) {
  // Frames from t = 1000 s: nothing below 0.
  EXPECT_EQ(AutoRosbagTimeBase(*OpenRecording(WriteSceneRecording("timebase_zero", 2))), 0.0);
  // IMU time 0.3 s with the IMU 2.5 s ahead of the depth: -2.2 s in the depth clock.
  const std::string dir = test::ScratchDir("timebase_offset");
  CanonicalRecordingMeta meta;
  meta.imu_time_offset_s = 2.5;
  CanonicalWriter w(dir, meta);
  w.WriteFrame(0, 0.0, RawDepthImage(640, 480, 1000), nullptr);
  ImuSample s;
  s.t_s = 0.3;
  s.has_accel = true;
  s.accel_mps2 = Eigen::Vector3d(0, -9.81, 0);
  w.Finish({s});
  EXPECT_EQ(AutoRosbagTimeBase(*OpenRecording(dir)), 3.0);
}

TEST(ConvertToRosbag, WritesACompleteBagAndNoTemporaryFile) {
  const std::string in = WriteSceneRecording("convert_bag_in", 3);
  const std::string dir = test::ScratchDir("convert_bag_out");
  const auto rec = OpenRecording(in);
  std::vector<std::string> skipped;
  const RosbagWriteSummary s = ConvertToRosbag(*rec, dir + "/a.bag", RosbagWriteOptions(), 2,
                                               [&](const std::string& k) { skipped.push_back(k); });
  EXPECT_EQ(s.frames, 3u);
  EXPECT_TRUE(skipped.empty());
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  EXPECT_EQ(OpenRecording(dir + "/a.bag")->size(), 3u);
}

}  // namespace
}  // namespace trailpatch
