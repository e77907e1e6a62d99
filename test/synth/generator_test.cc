// The whole generator and `trailpatch synth`: byte-identical output for any thread count, the
// recording reads back through OpenRecording with gravity from the IMU within 1 deg of the
// truth, the truth files rebuild the terrain and poses, the annotation file's schema, the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>
#include <utility>

#include "test_util.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

// A footsteps.csv as the single-walker generator wrote it: without the last two columns
// (subject, pass).
std::string WithoutWalkerColumns(const std::string& csv) {
  std::string out;
  for (size_t b = 0; b < csv.size();) {
    const size_t e = csv.find('\n', b);
    const std::string l = csv.substr(b, e - b);
    out += l.substr(0, l.rfind(',', l.rfind(',') - 1)) + "\n";
    b = e + 1;
  }
  return out;
}

std::map<std::string, std::string> ReadTree(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = ReadFileToString(e.path().string());
  return files;
}

SynthOptions Small(int frames, int threads, const std::string& kind = "rocks") {
  SynthOptions o;
  o.terrain.kind = kind;
  o.seed = test::BaseSeed();
  o.frames = frames;
  o.threads = threads;
  return o;
}

// For the default kind (trail) and for rocks.
class ByteIdentical : public ::testing::TestWithParam<std::string> {};

TEST_P(ByteIdentical, ForOneAndTwoThreads) {
  const std::string kind = GetParam();
  const std::string a = test::ScratchDir("synth_det_1_" + kind), b = test::ScratchDir("synth_det_2_" + kind);
  GenerateSyntheticTrail(a, Small(24, 1, kind));
  GenerateSyntheticTrail(b, Small(24, 2, kind));
  const auto fa = ReadTree(a), fb = ReadTree(b);
  ASSERT_EQ(fa.size(), fb.size());
  EXPECT_GE(fa.size(), 24u * 2 + 7);  // depth + rgb per frame, recording, truth, annotations.
  for (const auto& [name, bytes] : fa) {
    const auto it = fb.find(name);
    ASSERT_NE(it, fb.end()) << name;
    EXPECT_TRUE(bytes == it->second) << name << " differs between 1 and 2 threads";
  }
  EXPECT_EQ(ReadJsonFile(a + "/truth/terrain.json")["kind"], kind);
  // Another seed gives another recording.
  const std::string c = test::ScratchDir("synth_det_3_" + kind);
  SynthOptions other = Small(24, 2, kind);
  other.seed += 1;
  GenerateSyntheticTrail(c, other);
  EXPECT_NE(ReadFileToString(c + "/depth/000010.png"), fa.at("depth/000010.png"));
  EXPECT_NE(ReadFileToString(c + "/truth/terrain.json"), fa.at("truth/terrain.json"));
}
INSTANTIATE_TEST_SUITE_P(GeneratorTest, ByteIdentical, ::testing::Values("trail", "rocks"));

TEST(GeneratorTest, TrailIsTheDefaultKind) {
  EXPECT_EQ(SynthOptions().terrain.kind, "trail");
  EXPECT_EQ(TerrainOptions().kind, "trail");
  std::string out;
  ASSERT_EQ(test::RunCommand(test::CliPath() + " synth --help", &out), 0) << out;
  EXPECT_NE(out.find("trail"), std::string::npos) << out;
  EXPECT_NE(out.find("(default trail)"), std::string::npos) << out;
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
  EXPECT_EQ(rj["source"]["synth"]["footsteps"]["subjects"], 1);
  EXPECT_EQ(rj["source"]["synth"]["footsteps"]["passes"], 1);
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
    EXPECT_EQ(f["subject"], "synth-1");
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

TEST_F(GeneratedRecording, TruthFootstepsSubjectPassColumnsAndTheirErrors) {
  const std::string copy = test::ScratchDir("synth_truth_walkers");
  fs::copy(*dir_ + "/truth", copy + "/truth");
  const std::string csv = ReadFileToString(copy + "/truth/footsteps.csv");
  ASSERT_EQ(csv.substr(0, csv.find('\n')).substr(csv.find('\n') - 13), ",subject,pass");
  const SynthTruth truth = ReadSynthTruth(copy);
  ASSERT_GE(truth.footsteps.size(), 2u);
  for (const TruthFootstep& s : truth.footsteps) {
    EXPECT_EQ(s.foothold.subject, 1);
    EXPECT_EQ(s.foothold.pass, 1);
  }
  // Lines: 1 header, 2 the first foothold, 3 the second.
  auto with_line3 = [&](const std::string& edit) {
    std::string t = csv;
    const size_t b = t.find('\n', t.find('\n') + 1) + 1, e = t.find('\n', b);
    t.replace(b, e - b, edit);
    WriteFileAtomic(copy + "/truth/footsteps.csv", t);
  };
  auto expect_error = [&](const std::string& what_expected) {
    try {
      ReadSynthTruth(copy);
      ADD_FAILURE() << "expected an error naming " << what_expected;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("footsteps.csv:3:"), std::string::npos) << what;
      EXPECT_NE(what.find(what_expected), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  };
  const std::string line3 = csv.substr(csv.find('\n', csv.find('\n') + 1) + 1,
                                       csv.find('\n', csv.find('\n', csv.find('\n') + 1) + 1) -
                                           csv.find('\n', csv.find('\n') + 1) - 1);
  const std::string body = line3.substr(0, line3.size() - 4);  // Without ",1,1".
  with_line3(body + ",0,1");
  expect_error("subject");
  with_line3(body + ",1,x");
  expect_error("pass");
  with_line3(body + ",2,1");  // A new walker must start at step 0.
  expect_error("step");
  // Files of the single-walker generator (no subject, pass columns) read as walker 1/1.
  const std::string old_format = WithoutWalkerColumns(csv);
  WriteFileAtomic(copy + "/truth/footsteps.csv", old_format);
  const SynthTruth old = ReadSynthTruth(copy);
  ASSERT_EQ(old.footsteps.size(), truth.footsteps.size());
  EXPECT_EQ(old.footsteps.back().foothold.subject, 1);
  EXPECT_EQ(old.footsteps.back().foothold.truth.point, truth.footsteps.back().foothold.truth.point);
}

// Subjects x passes walkers on one recording: byte-identical for 1 and 2 threads, every walker
// annotated as synth-S / pass P with alternating feet, ids 1.. in (subject, pass, step) order,
// counts that add up, no two annotations within 3 px on one frame (the validation's duplicate
// radius), and the truth CSV's subject / pass columns matching the annotations.
TEST(GeneratorTest, SubjectsAndPassesOnOneRecording) {
  SynthOptions o = Small(30, 1);
  o.render.rgb = false;
  o.footsteps.subjects = 4;
  o.footsteps.passes = 2;
  SCOPED_TRACE("seed " + std::to_string(o.seed));
  const std::string a = test::ScratchDir("synth_walkers_1"), b = test::ScratchDir("synth_walkers_2");
  const SynthSummary sum = GenerateSyntheticTrail(a, o);
  o.threads = 2;
  GenerateSyntheticTrail(b, o);
  const auto fa = ReadTree(a), fb = ReadTree(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    const auto it = fb.find(name);
    ASSERT_NE(it, fb.end()) << name;
    EXPECT_TRUE(bytes == it->second) << name << " differs between 1 and 2 threads";
  }

  EXPECT_EQ(sum.walkers, 8u);
  EXPECT_EQ(sum.annotated + sum.not_visible + sum.left_out_duplicate, sum.footholds);
  const SynthTruth truth = ReadSynthTruth(a);
  ASSERT_EQ(truth.footsteps.size(), sum.footholds);
  std::map<std::pair<int, int>, std::vector<const TruthFootstep*>> by_walker;
  for (const TruthFootstep& s : truth.footsteps) by_walker[{s.foothold.subject, s.foothold.pass}].push_back(&s);
  ASSERT_EQ(by_walker.size(), 8u);
  for (const auto& [walker, steps] : by_walker) {
    EXPECT_GE(walker.first, 1);
    EXPECT_LE(walker.first, 4);
    EXPECT_GE(walker.second, 1);
    EXPECT_LE(walker.second, 2);
    EXPECT_GE(steps.size(), 3u);
    for (size_t i = 0; i < steps.size(); ++i) {
      EXPECT_EQ(steps[i]->foothold.step, static_cast<int>(i));
      EXPECT_EQ(steps[i]->foothold.foot, i % 2 == 0 ? FootSide::kLeft : FootSide::kRight);
    }
  }

  const Json ann = ReadJsonFile(a + "/annotations/footsteps.json");
  ASSERT_EQ(ann["footsteps"].size(), sum.annotated);
  std::map<int, const TruthFootstep*> by_id;
  for (const TruthFootstep& s : truth.footsteps)
    if (s.id > 0) by_id[s.id] = &s;
  ASSERT_EQ(by_id.size(), sum.annotated);
  std::map<long, std::vector<Eigen::Vector2d>> pixels_in_frame;
  std::tuple<int, int, int> prev{0, 0, -1};
  int id = 0;
  for (const Json& f : ann["footsteps"]) {
    EXPECT_EQ(f["id"].get<int>(), ++id);
    const TruthFootstep& s = *by_id.at(id);
    EXPECT_EQ(f["subject"], "synth-" + std::to_string(s.foothold.subject));
    EXPECT_EQ(f["pass"].get<int>(), s.foothold.pass);
    EXPECT_EQ(f["frame"].get<long>(), s.frame);
    EXPECT_EQ(f["foot"].get<std::string>(), FootSideName(s.foothold.foot));
    const std::tuple<int, int, int> key{s.foothold.subject, s.foothold.pass, s.foothold.step};
    EXPECT_LT(prev, key) << "ids not in (subject, pass, step) order at id " << id;
    prev = key;
    const Eigen::Vector2d px(f["pixel"][0].get<double>(), f["pixel"][1].get<double>());
    for (const Eigen::Vector2d& q : pixels_in_frame[s.frame])
      EXPECT_GT((q - px).norm(), 3.0) << "id " << id << " frame " << s.frame;
    pixels_in_frame[s.frame].push_back(px);
  }
  const Json rj = ReadJsonFile(a + "/recording.json");
  EXPECT_EQ(rj["source"]["synth"]["footsteps"]["subjects"], 4);
  EXPECT_EQ(rj["source"]["synth"]["footsteps"]["passes"], 2);
}

// --subjects 1 --passes 1 (the defaults) keeps the single walker's output. Hashes computed with
// the generator before subjects and passes existed (seed 3, 60 frames, fixed: not the test seed).
// What had to change: truth/footsteps.csv gained the subject,pass columns (the old columns are a
// byte-identical prefix of every line); annotations' subject is "synth-1" (was "synth"); the
// recording's content hash changed because recording.json's source records the new options.
TEST(GeneratorTest, DefaultsKeepTheSingleWalkerOutput) {
  SynthOptions o;
  o.terrain.kind = "rocks";  // The default before the trail kind.
  o.seed = 3;
  o.frames = 60;
  const std::string dir = test::ScratchDir("synth_single_walker");
  GenerateSyntheticTrail(dir, o);
  auto sha = [](const std::string& bytes) { return Sha256Hex(bytes); };
  for (const auto& [name, hash] : std::vector<std::pair<std::string, std::string>>{
           {"truth/poses.csv", "f2d17261bef8d787ef5805472da8276528d5e202b67139362aa0b794bf68c938"},
           {"truth/terrain.json", "1935de4593553e08933fab9e72a9f2f4434fcb1ca95f9f45b14a42e3b6de2898"},
           {"frames.csv", "1a314016c6156fb79c1fb251a16db8ca094efd1115ed7bf73679e036df1d21c8"},
           {"imu.csv", "edb0110cf9836b0cefae5f8a95d96ae8b773e33b16c583c52d42915c8df5d52a"},
           {"depth/000030.png", "18451ae741f6f8f49eddb4b5e43bb39b67a97bc0cab05c043f16b2432ba15102"},
           {"rgb/000030.png", "d95e8b89bc3da8bb5f54f229790311d72ef9671e59acec2efb709ee434f6f9f5"}})
    EXPECT_EQ(sha(ReadFileToString(dir + "/" + name)), hash) << name;
  // footsteps.csv without the two new trailing columns.
  const std::string csv = ReadFileToString(dir + "/truth/footsteps.csv");
  const std::string old_csv = WithoutWalkerColumns(csv);
  EXPECT_EQ(sha(old_csv), "aca19d6c300e61ef9cb0179d0393156c870af02b8bc66e795d44e697d185b822");
  // footsteps.json with the old subject name and the old recording hash.
  Json ann = ReadJsonFile(dir + "/annotations/footsteps.json");
  ann["recording"]["content_hash"] = "sha256:e7290a6843900d1b9a9d1a29db4d8cc11e217ef23d8f84249e7e1171b445d01d";
  for (Json& f : ann["footsteps"]) {
    EXPECT_EQ(f["subject"], "synth-1");
    f["subject"] = "synth";
  }
  const std::string rewritten = test::ScratchDir("synth_single_walker_json") + "/footsteps.json";
  WriteJsonFile(rewritten, ann);
  EXPECT_EQ(sha(ReadFileToString(rewritten)), "016bdb81ecb58827a9909bf4d74231ee652063de4986451cb4e33980bf7bfb00");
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
  // --noise-scale: the Kinect model's axial sigma and disparity step, scaled, as the recording
  // records them.
  ASSERT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/half --frames 1 --terrain slope " +
                                 "--no-rgb --noise-scale 0.5",
                             &out),
            0)
      << out;
  const Json noise = ReadJsonFile(dir + "/half/recording.json")["source"]["synth"]["noise"];
  const KinectNoiseOptions kinect;
  EXPECT_DOUBLE_EQ(noise["sigma_a_m"].get<double>(), 0.5 * kinect.sigma_a_m);
  EXPECT_DOUBLE_EQ(noise["sigma_b_per_m"].get<double>(), 0.5 * kinect.sigma_b_per_m);
  EXPECT_DOUBLE_EQ(noise["disparity_step_px"].get<double>(), 0.5 * kinect.disparity_step_px);
  EXPECT_DOUBLE_EQ(noise["sigma_z0_m"].get<double>(), kinect.sigma_z0_m);

  EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad --terrain lava", &out), 2);
  EXPECT_NE(out.find("terrain.kind 'lava'"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad --frames 0", &out), 2);
  EXPECT_NE(out.find("--frames"), std::string::npos) << out;
  EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad --frames ten", &out), 2);
  for (const std::string bad : {"--subjects 0", "--subjects 1000000", "--passes 0", "--passes 1000000"}) {
    EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad " + bad, &out), 2) << bad;
    EXPECT_NE(out.find(bad.substr(0, bad.find(' '))), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  }
  for (const std::string bad : {"0", "-1", "11", "abc"}) {
    EXPECT_EQ(test::RunCommand(test::CliPath() + " synth --out " + dir + "/bad --noise-scale " + bad, &out), 2)
        << bad;
    EXPECT_NE(out.find("--noise-scale"), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  }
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
