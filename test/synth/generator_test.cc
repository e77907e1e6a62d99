// The whole generator and `trailpatch synth`: byte-identical output for any thread count, the
// recording reads back through OpenRecording with gravity from the IMU within 1 deg of the
// truth, the truth files rebuild the terrain and poses, the annotation file's schema, the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "test_util.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

std::map<std::string, std::string> ReadTree(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = ReadFileToString(e.path().string());
  return files;
}

SynthOptions Small(int frames, int threads) {
  SynthOptions o;
  o.seed = test::BaseSeed();
  o.frames = frames;
  o.threads = threads;
  return o;
}

TEST(GeneratorTest, ByteIdenticalForOneAndTwoThreads) {
  const std::string a = test::ScratchDir("synth_det_1"), b = test::ScratchDir("synth_det_2");
  GenerateSyntheticTrail(a, Small(24, 1));
  GenerateSyntheticTrail(b, Small(24, 2));
  const auto fa = ReadTree(a), fb = ReadTree(b);
  ASSERT_EQ(fa.size(), fb.size());
  EXPECT_GE(fa.size(), 24u * 2 + 7);  // depth + rgb per frame, recording, truth, annotations.
  for (const auto& [name, bytes] : fa) {
    const auto it = fb.find(name);
    ASSERT_NE(it, fb.end()) << name;
    EXPECT_TRUE(bytes == it->second) << name << " differs between 1 and 2 threads";
  }
  // Another seed gives another recording.
  const std::string c = test::ScratchDir("synth_det_3");
  SynthOptions other = Small(24, 2);
  other.seed += 1;
  GenerateSyntheticTrail(c, other);
  EXPECT_NE(ReadFileToString(c + "/depth/000010.png"), fa.at("depth/000010.png"));
  EXPECT_NE(ReadFileToString(c + "/truth/terrain.json"), fa.at("truth/terrain.json"));
}

class GeneratedRecording : public ::testing::Test {
 protected:
  // Generated once per process, in SetUp rather than SetUpTestSuite: an exception there fails
  // the test, where one in SetUpTestSuite would only mark the cases skipped.
  void SetUp() override {
    if (summary_) return;
    dir_ = new std::string(test::ScratchDir("synth_recording"));
    options_ = new SynthOptions(Small(45, 0));
    summary_ = new SynthSummary(GenerateSyntheticTrail(*dir_, *options_));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete options_;
    delete summary_;
    dir_ = nullptr;
    options_ = nullptr;
    summary_ = nullptr;
  }
  static std::string* dir_;
  static SynthOptions* options_;
  static SynthSummary* summary_;
};
std::string* GeneratedRecording::dir_ = nullptr;
SynthOptions* GeneratedRecording::options_ = nullptr;
SynthSummary* GeneratedRecording::summary_ = nullptr;

TEST_F(GeneratedRecording, ReadsBackWithGravityFromTheImuWithin1Degree) {
  RecordingOptions ro;
  ro.format = "trailpatch";
  const auto rec = OpenRecording(*dir_, ro);
  EXPECT_EQ(rec->format(), "trailpatch");
  EXPECT_EQ(rec->sensor(), "trailpatch-synth-kinect");
  ASSERT_EQ(rec->size(), 45u);
  EXPECT_EQ(rec->intrinsics().fx, 525.0);
  EXPECT_EQ(rec->intrinsics().width, 640);
  EXPECT_DOUBLE_EQ(rec->depth_scale_m(), 0.001);
  EXPECT_DOUBLE_EQ(rec->imu_time_offset_s(), 0.013);
  EXPECT_NEAR(rec->frame_rate_hz(), 30.0, 1e-9);
  EXPECT_NEAR(rec->imu().rate_hz(), 100.0, 1e-6);
  EXPECT_TRUE(rec->imu().has_orientation() && rec->imu().has_accel());
  const SynthTruth truth = ReadSynthTruth(*dir_);
  ASSERT_EQ(truth.world_from_cam.size(), 45u);
  double worst_deg = 0;
  for (size_t i = 0; i < rec->size(); ++i) {
    const Frame f = rec->Read(i);
    ASSERT_EQ(f.gravity_source, GravitySource::kImuOrientation) << f.gravity_note;
    EXPECT_DOUBLE_EQ(f.timestamp_s, truth.timestamps_s[i]);
    const Eigen::Vector3d g_true = truth.world_from_cam[i].linear().transpose() * Eigen::Vector3d(0, 0, -1);
    const double deg = std::acos(std::clamp(f.gravity_in_cam.dot(g_true), -1.0, 1.0)) * 180 / M_PI;
    worst_deg = std::max(worst_deg, deg);
    ASSERT_FALSE(f.rgb.empty());
    size_t valid = 0;
    for (float z : f.depth_m.data) valid += std::isfinite(z);
    EXPECT_GT(valid, f.depth_m.size() * 0.9);
  }
  EXPECT_LT(worst_deg, 1.0);
  EXPECT_GT(worst_deg, 0.0);  // The IMU has noise.
}

TEST_F(GeneratedRecording, TruthRebuildsTerrainAndPoses) {
  const SynthTruth truth = ReadSynthTruth(*dir_);
  const Terrain regenerated(GenerateTerrain(EffectiveTerrainOptions(*options_), options_->seed));
  for (double x = -1; x < 10; x += 0.37)
    for (double y = -2; y < 2; y += 0.29) ASSERT_EQ(truth.terrain.Height(x, y), regenerated.Height(x, y));
  const CameraPath path(regenerated, options_->path, options_->seed);
  for (size_t i = 0; i < truth.world_from_cam.size(); ++i) {
    const Eigen::Isometry3d T = path.WorldFromCam(i / 30.0);
    ASSERT_NEAR((truth.world_from_cam[i].translation() - T.translation()).norm(), 0, 1e-12);
    ASSERT_NEAR((truth.world_from_cam[i].linear() - T.linear()).norm(), 0, 1e-12);
  }
  const Json rj = ReadJsonFile(*dir_ + "/recording.json");
  EXPECT_EQ(rj["source"]["tool"], "trailpatch synth");
  EXPECT_EQ(rj["source"]["synth"]["seed"].get<uint64_t>(), options_->seed);
  EXPECT_EQ(rj["source"]["synth"]["terrain"]["kind"], "rocks");
  EXPECT_FALSE(rj["source"]["synth"].contains("threads"));
  // The truth's footsteps with a frame are exactly the annotated ones.
  size_t annotated = 0;
  for (const TruthFootstep& s : truth.footsteps) annotated += s.frame >= 0;
  EXPECT_EQ(annotated, summary_->annotated);
}

TEST_F(GeneratedRecording, AnnotationFileSchema) {
  const Json a = ReadJsonFile(*dir_ + "/annotations/footsteps.json");
  std::vector<std::string> keys;
  for (const auto& [k, v] : a.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"annotator", "created", "footsteps", "modified", "recording",
                                            "schema_version"}));
  EXPECT_EQ(a["schema_version"], 1);
  EXPECT_EQ(a["recording"]["path"], "..");
  EXPECT_EQ(a["recording"]["content_hash"], RecordingContentHash(*dir_));
  EXPECT_EQ(a["annotator"], "trailpatch synth (simulated footsteps)");
  EXPECT_EQ(a["created"], "1970-01-01T00:00:00Z");
  EXPECT_EQ(a["modified"], "1970-01-01T00:00:00Z");
  int id = 0;
  for (const Json& f : a["footsteps"]) {
    std::vector<std::string> fk;
    for (const auto& [k, v] : f.items()) fk.push_back(k);
    EXPECT_EQ(fk, (std::vector<std::string>{"foot", "frame", "id", "note", "pass", "pixel", "subject",
                                            "timestamp", "trail"}));
    EXPECT_EQ(f["id"].get<int>(), ++id);
    EXPECT_EQ(f["subject"], "synth");
    EXPECT_EQ(f["trail"], "synth-rocks");
    EXPECT_EQ(f["pass"], 1);
    EXPECT_EQ(f["note"], "");
    EXPECT_EQ(f["pixel"].size(), 2u);
    EXPECT_TRUE(f["foot"] == "left" || f["foot"] == "right");
    EXPECT_LT(f["frame"].get<int>(), 45);
  }
  EXPECT_EQ(static_cast<size_t>(id), summary_->annotated);
}

TEST_F(GeneratedRecording, CorruptTruthFilesNameFileAndLine) {
  const std::string copy = test::ScratchDir("synth_truth_corrupt");
  fs::copy(*dir_ + "/truth", copy + "/truth");
  std::string poses = ReadFileToString(copy + "/truth/poses.csv");
  const size_t line3 = poses.find('\n', poses.find('\n', poses.find('\n') + 1) + 1);
  poses.insert(line3 + 1, "7,0.5,1,2,3,1,0,0,0\n");  // Out of order.
  WriteFileAtomic(copy + "/truth/poses.csv", poses);
  try {
    ReadSynthTruth(copy);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("poses.csv:4:"), std::string::npos) << what;
    EXPECT_NE(what.find("frame"), std::string::npos) << what;
  }
}

TEST(GeneratorTest, CliWritesARecordingAndRejectsBadOptions) {
  const std::string dir = test::ScratchDir("synth_cli");
  std::string out;
  const int rc = test::RunCommand(test::CliPath() + " synth --out " + dir +
                                      "/rec --frames 12 --seed 3 --terrain steps --threads 2",
                                  &out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("12 frames (steps terrain, seed 3)"), std::string::npos) << out;
  EXPECT_NE(out.find("frames/s"), std::string::npos) << out;
  EXPECT_NE(out.find("footsteps:"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir + "/rec/recording.json"));
  EXPECT_TRUE(fs::exists(dir + "/rec/truth/terrain.json"));
  EXPECT_TRUE(fs::exists(dir + "/rec/annotations/footsteps.json"));
  EXPECT_EQ(ReadJsonFile(dir + "/rec/truth/terrain.json")["kind"], "steps");

  EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad --terrain lava", &out), 2);
  EXPECT_NE(out.find("terrain.kind 'lava'"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad --frames 0", &out), 2);
  EXPECT_NE(out.find("--frames"), std::string::npos) << out;
  EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad --frames ten", &out), 2);
  EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --frames 3", &out), 2);  // No --out.
  EXPECT_NE(out.find("--out"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/bad/recording.json"));
}

TEST(GeneratorTest, OptionChecksNameTheField) {
  std::string why;
  const SynthOptions good;
  EXPECT_TRUE(good.Check(&why)) << why;
  SynthOptions no_frames;
  no_frames.frames = 0;
  EXPECT_FALSE(no_frames.Check(&why));
  EXPECT_NE(why.find("frames"), std::string::npos);
  SynthOptions bad_noise;
  bad_noise.noise.disparity_step_px = -1;
  EXPECT_FALSE(bad_noise.Check(&why));
  EXPECT_NE(why.find("disparity_step_px"), std::string::npos);
  SynthOptions too_fast;
  too_fast.path.speed_mps = 100;
  EXPECT_THROW(GenerateSyntheticTrail(test::ScratchDir("synth_bad_opts"), too_fast), Error);
}

}  // namespace
}  // namespace trailpatch
