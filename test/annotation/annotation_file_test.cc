// The annotation file: round trip, the schema the synthetic generator emits, and every schema
// error naming the file, the line, the footstep id and the field.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>

#include "test_util.h"
#include "trailpatch/annotation/annotation.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

const std::string kHash = "sha256:" + std::string(64, 'a');

using test::ErrorOf;

AnnotationFile Sample() {
  AnnotationFile a;
  a.recording = {"../rec", kHash};
  a.annotator = "tester";
  a.created = "2014-05-31T12:00:00Z";
  a.modified = "2014-05-31T12:30:00Z";
  Footstep f;
  f.id = 2;
  f.frame = 37;
  f.timestamp_s = 1.2333333333333334;
  f.pixel = Eigen::Vector2d(321.25, 240.5);
  f.subject = "s1";
  f.trail = "fells-1";
  f.pass = 2;
  f.foot = Foot::kRight;
  f.note = "on the \"rock\", \xC3\xA9";  // Quotes and UTF-8 survive.
  f.video = VideoRef{"s1_pass2.mp4", 812};
  Footstep g = f;
  g.id = 1;
  g.frame = 3;
  g.foot = Foot::kLeft;
  g.video.reset();
  g.note = "";
  a.footsteps = {f, g};  // Out of order on purpose: files are written by id.
  return a;
}

TEST(AnnotationFile, RoundTripIsExactAndSortedById) {
  const AnnotationFile a = Sample();
  const std::string text = AnnotationToText(a);
  const AnnotationFile b = ParseAnnotation(text, "a.json");
  ASSERT_EQ(b.footsteps.size(), 2u);
  EXPECT_EQ(b.footsteps[0].id, 1);
  EXPECT_EQ(b.footsteps[1].id, 2);
  EXPECT_EQ(b.footsteps[1], a.footsteps[0]);
  EXPECT_EQ(b.footsteps[0], a.footsteps[1]);
  EXPECT_EQ(b.recording.path, "../rec");
  EXPECT_EQ(b.recording.content_hash, kHash);
  EXPECT_EQ(b.annotator, "tester");
  EXPECT_EQ(b.created, a.created);
  EXPECT_EQ(b.modified, a.modified);
  // Byte-identical when written again (deterministic output).
  EXPECT_EQ(AnnotationToText(b), text);
  EXPECT_LT(text.find("\"id\": 1"), text.find("\"id\": 2"));
}

// Exactly the layout `trailpatch synth` writes into DIR/annotations/footsteps.json.
TEST(AnnotationFile, ReadsTheSchemaTheSynthGeneratorWrites) {
  const std::string text = R"({"schema_version": 1,
   "recording": {"path": "../recording", "content_hash": ")" + kHash + R"("},
   "annotator": "synth", "created": "2024-01-02T03:04:05Z", "modified": "2024-01-02T03:04:05Z",
   "footsteps": [{"id": 1, "frame": 37, "timestamp": 1.2333, "pixel": [310.5, 255.25], "subject": "synth",
                  "trail": "synth-rocks", "pass": 1, "foot": "left", "note": "",
                  "video": {"file": "sim.mp4", "frame": 12}}]})";
  const AnnotationFile a = ParseAnnotation(text, "footsteps.json");
  ASSERT_EQ(a.footsteps.size(), 1u);
  const Footstep& f = a.footsteps[0];
  EXPECT_EQ(f.frame, 37);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 1.2333);
  EXPECT_EQ(f.pixel, Eigen::Vector2d(310.5, 255.25));
  EXPECT_EQ(f.foot, Foot::kLeft);
  ASSERT_TRUE(f.video.has_value());
  EXPECT_EQ(f.video->file, "sim.mp4");
  EXPECT_EQ(f.video->frame, 12);
  EXPECT_EQ(a.annotator, "synth");
}

// A file with one bad footstep on a known line.
std::string WithBadFootstep(const std::string& bad_footstep) {
  return "{\n"
         "  \"schema_version\": 1,\n"
         "  \"recording\": {\"path\": \"rec\", \"content_hash\": \"" + kHash + "\"},\n"
         "  \"annotator\": \"x\",\n"
         "  \"created\": \"2014-05-31T12:00:00Z\",\n"
         "  \"modified\": \"2014-05-31T12:00:00Z\",\n"
         "  \"footsteps\": [\n"
         "    {\"id\": 1, \"frame\": 0, \"timestamp\": 0, \"pixel\": [1, 2], \"subject\": \"s\", \"trail\": \"t\", \"pass\": 1, \"foot\": \"left\"},\n"
         "    " + bad_footstep + "\n"
         "  ]\n"
         "}\n";
}

TEST(AnnotationFile, SchemaErrorsNameFileLineIdAndField) {
  const std::string ok_rest = "\"timestamp\": 0, \"subject\": \"s\", \"trail\": \"t\", \"pass\": 1, \"foot\": \"left\"";
  struct Case {
    std::string footstep, expected;
  };
  const Case cases[] = {
      {"{\"id\": 7, \"frame\": 3, \"pixel\": [1], " + ok_rest + "}",
       "a.json:9: footsteps[1] (id 7).pixel: expected an array of 2 numbers, got 1"},
      {"{\"id\": 7, \"frame\": -1, \"pixel\": [1, 2], " + ok_rest + "}",
       "a.json:9: footsteps[1] (id 7).frame: expected a frame index >= 0, got -1"},
      {"{\"id\": 7, \"frame\": 2.5, \"pixel\": [1, 2], " + ok_rest + "}",
       "a.json:9: footsteps[1] (id 7).frame: expected an integer, got 2.5"},
      {"{\"id\": 7, \"frame\": 3, \"pixel\": [1, 2], \"timestamp\": 0, \"subject\": \"s\", \"trail\": \"t\", \"pass\": 1, \"foot\": \"middle\"}",
       "a.json:9: footsteps[1] (id 7).foot: expected \"left\", \"right\" or \"unknown\", got \"middle\""},
      {"{\"id\": 7, \"frame\": 3, \"pixel\": [1, 2], \"subjet\": \"s\", " + ok_rest + "}",
       "a.json:9: footsteps[1] (id 7).subjet: unknown key"},
      {"{\"id\": 7, \"frame\": 3, \"pixel\": [1, 2], \"timestamp\": 0, \"trail\": \"t\", \"pass\": 1, \"foot\": \"left\"}",
       "a.json:9: footsteps[1] (id 7).subject: missing required field"},
      {"{\"id\": 1, \"frame\": 3, \"pixel\": [1, 2], " + ok_rest + "}",
       "a.json:9: footsteps[1] (id 1).id: id 1 is used twice (also footsteps[0])"},
      {"{\"id\": 0, \"frame\": 3, \"pixel\": [1, 2], " + ok_rest + "}",
       "a.json:9: footsteps[1].id: expected an id >= 1, got 0"},
      {"{\"frame\": 3, \"pixel\": [1, 2], " + ok_rest + "}", "a.json:9: footsteps[1].id: missing required field"},
      {"{\"id\": 7, \"frame\": 3, \"pixel\": [1, 2], \"video\": {\"file\": \"v\", \"frame\": -2}, " + ok_rest + "}",
       "a.json:9: footsteps[1] (id 7).video.frame: expected a video frame >= 0"},
      {"{\"id\": 7, \"frame\": 3, \"pixel\": [1, \"x\"], " + ok_rest + "}",
       "a.json:9: footsteps[1] (id 7).pixel[1]: expected a number, got string"},
      {"[1, 2]", "a.json:9: footsteps[1]: expected an object (a footstep)"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf([&] { ParseAnnotation(WithBadFootstep(c.footstep), "a.json"); });
    EXPECT_EQ(error.substr(0, c.expected.size()), c.expected) << "for " << c.footstep << "\n got: " << error;
  }
}

// The 1-based line of the first occurrence of `needle` in `text`.
long LineOf(const std::string& text, const std::string& needle) {
  const size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

TEST(AnnotationFile, TopLevelErrors) {
  const AnnotationFile a = Sample();
  Json j = AnnotationToJson(a);
  // Errors of the top-level keys (and of recording's) name the line of the key.
  auto error_with = [&](const std::function<void(Json&)>& change, const std::string& key) {
    Json k = j;
    change(k);
    const std::string text = DumpJson(k);
    const std::string where = key.empty() ? "b.json" : "b.json:" + std::to_string(LineOf(text, "\"" + key + "\":"));
    return std::pair{ErrorOf([&] { ParseAnnotation(text, "b.json"); }), where};
  };
  auto [version, at_version] = error_with([](Json& k) { k["schema_version"] = 2; }, "schema_version");
  EXPECT_EQ(version, at_version + ": schema_version: this trailpatch reads schema_version 1, the file has 2");
  EXPECT_NE(at_version, "b.json");
  EXPECT_EQ(error_with([](Json& k) { k.erase("schema_version"); }, "").first,
            "b.json: schema_version: missing required field");
  auto [hash, at_hash] = error_with([](Json& k) { k["recording"]["content_hash"] = "md5:abc"; }, "content_hash");
  EXPECT_EQ(hash, at_hash + ": recording.content_hash: expected \"sha256:\" and 64 hex digits, got \"md5:abc\"");
  auto [created, at_created] = error_with([](Json& k) { k["created"] = "yesterday"; }, "created");
  EXPECT_EQ(created.rfind(at_created + ": created: expected an ISO-8601 UTC time", 0), 0u) << created;
  auto [extra, at_extra] = error_with([](Json& k) { k["extra"] = 1; }, "extra");
  EXPECT_EQ(extra.rfind(at_extra + ": extra: unknown key", 0), 0u) << extra;
  auto [rec_extra, at_rec_extra] = error_with([](Json& k) { k["recording"]["pth"] = "x"; }, "pth");
  EXPECT_EQ(rec_extra.rfind(at_rec_extra + ": recording.pth: unknown key", 0), 0u) << rec_extra;
  auto [steps, at_steps] = error_with([](Json& k) { k["footsteps"] = Json::object(); }, "footsteps");
  EXPECT_EQ(steps, at_steps + ": footsteps: expected an array");
  EXPECT_EQ(ErrorOf([] { ParseAnnotation("[]", "c.json"); }),
            "c.json: (top level): expected a JSON object (a trailpatch annotation file)");
}

TEST(AnnotationFile, TruncatedFilesAlwaysGiveAnErrorWithALine) {
  const std::string text = AnnotationToText(Sample());
  // Every prefix that stops before the final '}'.
  for (size_t n = 0; n <= text.rfind('}'); ++n) {
    const std::string e = ErrorOf([&] { ParseAnnotation(text.substr(0, n), "t.json"); });
    // Every strict prefix is invalid JSON: a parse error naming the file and a line.
    ASSERT_EQ(e.rfind("t.json:", 0), 0u) << "prefix of " << n << " bytes: " << e;
    ASSERT_NE(e.find("invalid JSON"), std::string::npos) << e;
  }
}

TEST(AnnotationFile, SaveKeepsThePreviousVersionAsBak) {
  const std::string dir = test::ScratchDir("annotation_save_bak");
  const std::string path = dir + "/a.json";
  AnnotationFile a = Sample();
  SaveAnnotationFile(path, a);
  EXPECT_FALSE(std::filesystem::exists(path + ".bak"));
  const std::string first = ReadFileToString(path);
  a.annotator = "second";
  SaveAnnotationFile(path, a);
  EXPECT_EQ(ReadFileToString(path + ".bak"), first);
  EXPECT_EQ(LoadAnnotationFile(path).annotator, "second");
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_TRUE(e.path().filename() == "a.json" || e.path().filename() == "a.json.bak") << e.path();
  }
  EXPECT_EQ(files, 2);
}

TEST(AnnotationFile, RecordingPathsRelativeToTheFile) {
  EXPECT_EQ(RecordingPathForFile("/data/ann/a.json", "/data/recs/trail1"), "../recs/trail1");
  EXPECT_EQ(RecordingPathForFile("/data/a.json", "/data/trail1/"), "trail1");
  EXPECT_EQ(ResolveRecordingPath("/data/ann/a.json", {"../recs/trail1", kHash}), "/data/recs/trail1");
  EXPECT_EQ(ResolveRecordingPath("/data/ann/a.json", {"/abs/rec", kHash}), "/abs/rec");
  EXPECT_EQ(ResolveRecordingPath("a.json", {"rec", kHash}), "rec");
}

TEST(AnnotationFile, Iso8601) {
  EXPECT_TRUE(IsIso8601Utc("2014-05-31T12:00:00Z"));
  EXPECT_TRUE(IsIso8601Utc("2014-05-31T12:00:00.125Z"));
  EXPECT_TRUE(IsIso8601Utc(NowUtcIso8601()));
  EXPECT_FALSE(IsIso8601Utc("2014-05-31 12:00:00Z"));
  EXPECT_FALSE(IsIso8601Utc("2014-05-31T12:00:00"));
  EXPECT_FALSE(IsIso8601Utc("2014-13-31T12:00:00Z"));
  EXPECT_FALSE(IsIso8601Utc("2014-05-31T12:00:00+02:00"));
  EXPECT_FALSE(IsIso8601Utc("2014-05-31T12:00:00.Z"));
}

TEST(AnnotationFile, FootNames) {
  Foot f = Foot::kUnknown;
  EXPECT_TRUE(ParseFoot("L", &f));
  EXPECT_EQ(f, Foot::kLeft);
  EXPECT_TRUE(ParseFoot("Right", &f));
  EXPECT_EQ(f, Foot::kRight);
  EXPECT_FALSE(ParseFoot("both", &f));
  EXPECT_STREQ(FootName(Foot::kUnknown), "unknown");
}

}  // namespace
}  // namespace trailpatch
