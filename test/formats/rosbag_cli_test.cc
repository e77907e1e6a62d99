// End to end: `trailpatch synth` -> `convert --to rosbag` -> info / auto / human / convert on the
// bag give what they give on the folder it came from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "test_util.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

// The recording's time base differs (the bag's stamps are moved above ROS time 0): drop times.
Json WithoutTimes(Json j) {
  if (j.is_object()) {
    for (const char* k : {"timestamp", "timestamp_s"}) j.erase(k);
    for (auto& [key, value] : j.items()) value = WithoutTimes(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = WithoutTimes(value);
  }
  return j;
}

// Equal up to the nanosecond rounding of ROS stamps (a frame's gravity is interpolated at a time
// that moved by < 1 ns): numbers within 1e-6 relative, everything else exactly.
void ExpectJsonNear(const Json& a, const Json& b, const std::string& where) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), 1e-6 * std::max(1.0, std::abs(x))) << where << ": " << x << " vs " << y;
  } else if (a.is_object() && b.is_object()) {
    EXPECT_EQ(a.size(), b.size()) << where;
    for (const auto& [key, value] : a.items()) {
      ASSERT_TRUE(b.contains(key)) << where << "." << key;
      ExpectJsonNear(value, b[key], where + "." + key);
    }
  } else if (a.is_array() && b.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (size_t i = 0; i < a.size(); ++i) ExpectJsonNear(a[i], b[i], where + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

class RosbagCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::ScratchDir("rosbag_cli"));
    std::string log;
    ASSERT_EQ(test::RunCommand(test::CliPath() + " synth --out " + *dir_ +
                                   "/trail --frames 6 --seed 5 --threads 2",
                               &log),
              0)
        << log;
    // The IMU's own orientation, so gravity (hence every patch) must match the folder's.
    ASSERT_EQ(test::RunCommand(test::CliPath() + " convert " + *dir_ + "/trail --to rosbag --out " +
                                   *dir_ + "/trail.bag --bag-imu orientation",
                               &log),
              0)
        << log;
    EXPECT_NE(log.find("time: stamps = recording time + 1 s"), std::string::npos) << log;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static Json Run(const std::string& args) {
    std::string out;
    EXPECT_EQ(test::RunCommand(test::CliPath() + " " + args, &out), 0) << out;
    return out;
  }
  static std::string* dir_;
};
std::string* RosbagCli::dir_ = nullptr;

TEST_F(RosbagCli, InfoJsonListsTopicsAndMatchesTheFolder) {
  std::string out;
  ASSERT_EQ(test::RunCommand(test::CliPath() + " info " + *dir_ + "/trail.bag --json 2>/dev/null", &out), 0)
      << out;
  const Json bag = Json::parse(out);
  ASSERT_EQ(test::RunCommand(test::CliPath() + " info " + *dir_ + "/trail --json", &out), 0) << out;
  const Json dir = Json::parse(out);
  EXPECT_EQ(bag["format"], "rosbag");
  for (const char* key : {"frames", "frames_ok", "width", "height", "fx", "fy", "cx", "cy",
                          "depth_scale_m", "gravity_source", "valid_depth_fraction"})
    EXPECT_EQ(bag[key], dir[key]) << key;
  EXPECT_NEAR(bag["duration_s"].get<double>(), dir["duration_s"].get<double>(), 1e-9);
  EXPECT_EQ(bag["depth_topic"], "/camera/depth/image_rect_raw");
  EXPECT_EQ(bag["rgb_topic"], "/camera/color/image_raw");
  EXPECT_EQ(bag["imu_topic"], "/camera/imu");
  ASSERT_TRUE(bag["topics"].is_array());
  bool found = false;
  for (const Json& t : bag["topics"]) {
    EXPECT_TRUE(t.contains("name") && t.contains("type") && t.contains("count")) << t.dump();
    if (t["name"] == "/camera/depth/image_rect_raw") {
      found = true;
      EXPECT_EQ(t["type"], "sensor_msgs/Image");
      EXPECT_EQ(t["count"], 6);
    }
  }
  EXPECT_TRUE(found) << bag["topics"].dump();
  EXPECT_EQ(bag["imu"]["time_offset_s"], 0.0);  // One clock in a bag.
  EXPECT_EQ(dir["imu"]["time_offset_s"], 0.013);
}

TEST_F(RosbagCli, AutoAndHumanMatchTheFolder) {
  const std::string d = *dir_;
  for (const std::string rec : {"trail", "trail.bag"}) {
    Run("auto --recording " + d + "/" + rec + " --out " + d + "/" + rec + ".auto.json --frames 0,3 --threads 2");
    Run("human --recording " + d + "/" + rec + " --annotations " + d +
        "/trail/annotations/footsteps.json --out " + d + "/" + rec + ".human.json --threads 2");
  }
  for (const char* kind : {"auto", "human"}) {
    SCOPED_TRACE(kind);
    Json a = ReadJsonFile(d + "/trail." + kind + ".json");
    Json b = ReadJsonFile(d + "/trail.bag." + kind + ".json");
    EXPECT_EQ(b["input"]["format"], "rosbag");
    ASSERT_TRUE(a.contains("summary"));
    EXPECT_EQ(a["summary"], b["summary"]);
    const char* list = std::string(kind) == "auto" ? "frames" : "patches";
    ASSERT_GT(a[list].size(), 0u);
    ExpectJsonNear(WithoutTimes(a[list]), WithoutTimes(b[list]), list);
  }
}

TEST_F(RosbagCli, ConvertBackIsLossless) {
  const std::string d = *dir_;
  Run("convert " + d + "/trail.bag --out " + d + "/back --threads 2");
  const auto a = OpenRecording(d + "/trail"), b = OpenRecording(d + "/back");
  ASSERT_EQ(a->size(), b->size());
  EXPECT_EQ(b->depth_scale_m(), a->depth_scale_m());
  for (size_t i = 0; i < a->size(); ++i) {
    const Frame fa = a->Read(i), fb = b->Read(i);
    EXPECT_EQ(fa.depth_raw.data, fb.depth_raw.data) << i;
    EXPECT_TRUE(fa.rgb.data == fb.rgb.data) << i;
  }
}

TEST_F(RosbagCli, TopicOverridesAndOneLineErrors) {
  const std::string bag = *dir_ + "/trail.bag";
  std::string out;
  ASSERT_EQ(test::RunCommand(test::CliPath() + " info " + bag +
                                 " --json --rgb-topic none --imu-topic none --no-ground-plane",
                             &out),
            0)
      << out;
  const Json j = Json::parse(out);
  EXPECT_TRUE(j["rgb_topic"].is_null());
  EXPECT_TRUE(j["imu_topic"].is_null());
  EXPECT_EQ(j["gravity_source"], "none");
  EXPECT_EQ(test::RunCommand(test::CliPath() + " info " + bag + " --depth-topic /camera/color/image_raw", &out), 2);
  EXPECT_EQ(out.find('\n'), out.size() - 1) << out;
  EXPECT_NE(out.find("error: " + bag + ": --depth-topic: /camera/color/image_raw is sensor_msgs/Image rgb8"),
            std::string::npos)
      << out;
  // validate-annotations takes the bag too (the folder's footsteps: hash mismatch reported).
  EXPECT_NE(test::RunCommand(test::CliPath() + " validate-annotations " + *dir_ +
                                 "/trail/annotations/footsteps.json --recording " + bag,
                             &out),
            0);
  EXPECT_NE(out.find("does not match the recording " + bag), std::string::npos) << out;
}

TEST_F(RosbagCli, ImportValidateAndExperimentTakeTheBag) {
  const std::string d = *dir_;
  Run("export-csv " + d + "/trail/annotations/footsteps.json --out " + d + "/fs.csv");
  std::string out;
  ASSERT_EQ(test::RunCommand(test::CliPath() + " import-csv " + d + "/fs.csv --recording " + d +
                                 "/trail.bag --out " + d + "/fs_bag.json",
                             &out),
            0)
      << out;
  const Json a = ReadJsonFile(d + "/fs_bag.json");
  EXPECT_EQ(a["recording"]["content_hash"], RecordingContentHash(*OpenRecording(d + "/trail.bag")));
  ASSERT_EQ(test::RunCommand(test::CliPath() + " validate-annotations " + d +
                                 "/fs_bag.json --recording " + d + "/trail.bag",
                             &out),
            0)
      << out;
  EXPECT_NE(out.find("0 errors"), std::string::npos) << out;
  WriteFileAtomic(d + "/exp.json",
                  "{\"name\": \"bag\", \"recordings\": [{\"name\": \"b\", \"recording\": "
                  "\"trail.bag\", \"annotations\": \"fs_bag.json\"}], \"scene\": \"off\"}");
  ASSERT_EQ(test::RunCommand(test::CliPath() + " experiment " + d + "/exp.json --out " + d + "/exp",
                             &out),
            0)
      << out;
  EXPECT_NE(out.find("experiment: 2 human patches"), std::string::npos) << out;
}

}  // namespace
}  // namespace trailpatch
