// The annotation commands end to end: import-csv / import-cvat (validating before writing),
// export-csv, validate-annotations, and annotate refusing bad files before any window opens.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_scene.h"
#include "test_util.h"
#include "trailpatch/annotation/annotation.h"
#include "trailpatch/annotation/footstep_csv.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/atomic_file.h"

namespace trailpatch {
namespace {

struct CliSetup {
  std::string dir, rec;
};

const CliSetup& SharedCli() {
  static const CliSetup c = [] {
    CliSetup x;
    x.dir = test::ScratchDir("annotation_cli");
    x.rec = x.dir + "/rec";
    test::WriteTestRecording(test::MakeScene(160, 120, 8), x.rec);
    return x;
  }();
  return c;
}

int Cli(const std::string& args, std::string* out) {
  return test::RunCommand(test::CliPath() + " " + args, out);
}

TEST(AnnotationCli, ImportCsvValidateExportRoundTrip) {
  const CliSetup& c = SharedCli();
  const std::string csv = c.dir + "/in.csv", out = c.dir + "/ann/a.json";
  MakeDirectories(c.dir + "/ann");
  std::filesystem::remove(out);
  WriteFileAtomic(csv, "frame,u,v,foot,subject,pass\n3,80,60,left,s1,1\n5,100.5,70.25,R,s2,2\n");
  std::string log;
  ASSERT_EQ(Cli("import-csv " + csv + " --recording " + c.rec + " --out " + out + " --trail fells --annotator me", &log), 0) << log;
  EXPECT_NE(log.find("wrote " + out + ": 2 footsteps"), std::string::npos) << log;
  const AnnotationFile a = LoadAnnotationFile(out);
  ASSERT_EQ(a.footsteps.size(), 2u);
  const auto rec = OpenRecording(c.rec);
  EXPECT_EQ(a.recording.path, "../rec");
  EXPECT_EQ(a.recording.content_hash, RecordingContentHash(*rec));
  EXPECT_EQ(a.annotator, "me");
  EXPECT_EQ(a.footsteps[1].id, 2);
  EXPECT_EQ(a.footsteps[1].frame, 5);
  EXPECT_EQ(a.footsteps[1].timestamp_s, rec->entry(5).timestamp_s);
  EXPECT_EQ(a.footsteps[1].pixel, Eigen::Vector2d(100.5, 70.25));
  EXPECT_EQ(a.footsteps[1].foot, Foot::kRight);
  EXPECT_EQ(a.footsteps[1].trail, "fells");

  ASSERT_EQ(Cli("validate-annotations " + out, &log), 0) << log;
  EXPECT_NE(log.find("2 footsteps on "), std::string::npos) << log;
  EXPECT_NE(log.find(": 0 errors, 0 warnings"), std::string::npos) << log;

  const std::string exported = c.dir + "/out.csv";
  ASSERT_EQ(Cli("export-csv " + out + " --out " + exported, &log), 0) << log;
  EXPECT_EQ(ReadFileToString(exported), ExportFootstepCsv(a, out));
  // The export imports back to the same footsteps.
  const std::string again = c.dir + "/ann/b.json";
  std::filesystem::remove(again);
  ASSERT_EQ(Cli("import-csv " + exported + " --recording " + c.rec + " --out " + again, &log), 0) << log;
  EXPECT_EQ(LoadAnnotationFile(again).footsteps, a.footsteps);

  // An existing output is never replaced silently.
  EXPECT_EQ(Cli("import-csv " + csv + " --recording " + c.rec + " --out " + out, &log), 2);
  EXPECT_NE(log.find("error: " + out + ": exists; --overwrite replaces it"), std::string::npos) << log;
  ASSERT_EQ(Cli("import-csv " + csv + " --recording " + c.rec + " --out " + out + " --overwrite", &log), 0) << log;
  EXPECT_TRUE(std::filesystem::exists(out + ".bak"));
}

TEST(AnnotationCli, ImportRefusesInvalidFootstepsUnlessDropped) {
  const CliSetup& c = SharedCli();
  const std::string csv = c.dir + "/bad.csv", out = c.dir + "/bad.json";
  std::filesystem::remove(out);
  WriteFileAtomic(csv, "frame,u,v,foot\n3,80,60,left\n99,10,10,left\n3,500,10,left\n");
  std::string log;
  EXPECT_EQ(Cli("import-csv " + csv + " --recording " + c.rec + " --out " + out, &log), 1);
  EXPECT_NE(log.find("error: " + csv + ":3: footstep 2: frame: frame 99 does not exist (the recording has 8 frames, 0..7)"),
            std::string::npos) << log;
  EXPECT_NE(log.find("error: " + csv + ":4: footstep 3: pixel: (500, 10) is outside the 160x120 image"), std::string::npos) << log;
  EXPECT_NE(log.find("nothing written"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out));
  ASSERT_EQ(Cli("import-csv " + csv + " --recording " + c.rec + " --out " + out + " --drop-invalid", &log), 0) << log;
  const AnnotationFile a = LoadAnnotationFile(out);
  ASSERT_EQ(a.footsteps.size(), 1u);
  EXPECT_EQ(a.footsteps[0].frame, 3);
  EXPECT_NE(log.find("2 dropped by validation"), std::string::npos) << log;
}

TEST(AnnotationCli, ImportCvat) {
  const CliSetup& c = SharedCli();
  const std::string xml = c.dir + "/cvat.xml", out = c.dir + "/cvat.json";
  std::filesystem::remove(out);
  WriteFileAtomic(xml, R"(<?xml version="1.0" encoding="utf-8"?>
<annotations><version>1.1</version>
<meta><task><original_size><width>160</width><height>120</height></original_size></task></meta>
<track id="0" label="right">
  <points frame="2" outside="0" occluded="0" keyframe="1" points="60.50,50.50" z_order="0">
    <attribute name="subject">s3</attribute><attribute name="pass">4</attribute>
  </points>
  <points frame="3" outside="1" occluded="0" keyframe="1" points="60.50,50.50" z_order="0"/>
</track></annotations>
)");
  std::string log;
  ASSERT_EQ(Cli("import-cvat " + xml + " --recording " + c.rec + " --out " + out + " --trail t9", &log), 0) << log;
  const AnnotationFile a = LoadAnnotationFile(out);
  ASSERT_EQ(a.footsteps.size(), 1u);
  EXPECT_EQ(a.footsteps[0].frame, 2);
  EXPECT_EQ(a.footsteps[0].pixel, Eigen::Vector2d(60, 50));
  EXPECT_EQ(a.footsteps[0].foot, Foot::kRight);
  EXPECT_EQ(a.footsteps[0].subject, "s3");
  EXPECT_EQ(a.footsteps[0].pass, 4);
  EXPECT_EQ(a.footsteps[0].trail, "t9");
  // Malformed XML: exit 2 naming the file and line.
  WriteFileAtomic(xml, "<annotations>\n<track>\n</annotations>\n");
  EXPECT_EQ(Cli("import-cvat " + xml + " --recording " + c.rec + " --out " + out + " --overwrite", &log), 2);
  EXPECT_NE(log.find("error: " + xml + ":3: XML: expected </track> (opened on line 2), got </annotations>"),
            std::string::npos) << log;
}

TEST(AnnotationCli, BadFilesAreReportedAndNeverTouched) {
  const CliSetup& c = SharedCli();
  const std::string path = c.dir + "/corrupt.json";
  const std::string corrupt = "{\"schema_version\": 1,\n\"footsteps\": [\n{\"id\": 1,\n";  // Truncated.
  WriteFileAtomic(path, corrupt);
  std::string log;
  EXPECT_EQ(Cli("validate-annotations " + path + " --recording " + c.rec, &log), 2);
  EXPECT_NE(log.find("error: " + path + ":4: invalid JSON"), std::string::npos) << log;
  // annotate stops with the error before any window (no display is needed to see it).
  EXPECT_EQ(Cli("annotate " + c.rec + " --annotations " + path, &log), 2);
  EXPECT_NE(log.find("error: " + path + ":4: invalid JSON"), std::string::npos) << log;
  EXPECT_EQ(ReadFileToString(path), corrupt);
  EXPECT_FALSE(std::filesystem::exists(path + ".bak"));
}

TEST(AnnotationCli, ContentHashMismatch) {
  const CliSetup& c = SharedCli();
  const std::string path = c.dir + "/other.json";
  AnnotationFile a;
  a.recording = {"rec", "sha256:" + std::string(64, 'f')};
  a.created = a.modified = "2014-05-31T12:00:00Z";
  Footstep f;
  f.id = 1;
  f.frame = 1;
  f.pixel = Eigen::Vector2d(80, 60);
  f.foot = Foot::kLeft;
  f.timestamp_s = OpenRecording(c.rec)->entry(1).timestamp_s;
  a.footsteps = {f};
  SaveAnnotationFile(path, a);
  const std::string before = ReadFileToString(path);
  std::string log;
  EXPECT_EQ(Cli("validate-annotations " + path, &log), 1) << log;
  EXPECT_NE(log.find("error: " + path + ": recording: content hash sha256:ffff"), std::string::npos) << log;
  EXPECT_EQ(Cli("validate-annotations " + path + " --force", &log), 0) << log;
  EXPECT_NE(log.find("warning: " + path + ": recording: content hash"), std::string::npos) << log;
  EXPECT_EQ(Cli("annotate " + c.rec + " --annotations " + path, &log), 2);
  EXPECT_NE(log.find("recording.content_hash: was made on another recording"), std::string::npos) << log;
  EXPECT_NE(log.find("(--force opens it anyway)"), std::string::npos) << log;
  EXPECT_EQ(ReadFileToString(path), before);
}

TEST(AnnotationCli, AnnotateValidatesTheFileAgainstTheRecordingBeforeTheWindow) {
  const CliSetup& c = SharedCli();
  const std::string path = c.dir + "/checked.json";
  const auto rec = OpenRecording(c.rec);
  AnnotationFile a;
  a.recording = {"rec", RecordingContentHash(*rec)};
  a.created = a.modified = "2014-05-31T12:00:00Z";
  auto step = [&](int id, long long frame, double u, double v) {
    Footstep f;
    f.id = id;
    f.frame = frame;
    f.timestamp_s = rec->entry(static_cast<size_t>(frame)).timestamp_s;
    f.pixel = Eigen::Vector2d(u, v);
    f.subject = "s1";
    f.foot = Foot::kLeft;
    return f;
  };
  // 2 is a double click on 1 (same frame, subject and pass, 1 px away); 3 is in the depth hole.
  a.footsteps = {step(1, 1, 80, 60), step(2, 1, 81, 60), step(3, 2, 3, 3)};
  SaveAnnotationFile(path, a);
  const std::string before = ReadFileToString(path);
  std::string log;
  // Without a display the command stops after the check: its messages are all we see.
  EXPECT_EQ(test::RunCommand("env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM " + test::CliPath() +
                                 " annotate " + c.rec + " --annotations " + path, &log),
            2);
  EXPECT_NE(log.find("error: " + path + ": footstep 2: pixel: duplicate: 1.0 px from footstep 1 on the same frame with the same subject and pass"),
            std::string::npos) << log;
  EXPECT_NE(log.find("warning: " + path + ": footstep 3: depth: no valid depth at the pixel"), std::string::npos) << log;
  EXPECT_NE(log.find("opened " + path + ": 3 footsteps (1 errors, 1 warnings)"), std::string::npos) << log;
  EXPECT_EQ(log.find("footstep 1:"), std::string::npos) << log;
  // --no-depth skips decoding the frames: no depth warning.
  EXPECT_EQ(test::RunCommand("env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM " + test::CliPath() +
                                 " annotate " + c.rec + " --annotations " + path + " --no-depth", &log),
            2);
  EXPECT_EQ(log.find("depth:"), std::string::npos) << log;
  EXPECT_EQ(ReadFileToString(path), before);
  EXPECT_FALSE(std::filesystem::exists(path + ".lock"));
}

TEST(AnnotationCli, AnnotateWithoutADisplayIsAnError) {
  const CliSetup& c = SharedCli();
  const std::string path = c.dir + "/nodisplay.json";
  std::filesystem::remove(path);
  std::string log;
  EXPECT_EQ(test::RunCommand("env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM " + test::CliPath() +
                                 " annotate " + c.rec + " --annotations " + path, &log),
            2);
  EXPECT_NE(log.find("error: DISPLAY: no display to open the annotator window on"), std::string::npos) << log;
  EXPECT_EQ(test::RunCommand("env DISPLAY=:987 " + test::CliPath() + " annotate " + c.rec + " --annotations " + path, &log), 2);
  EXPECT_NE(log.find("error: DISPLAY: cannot connect to the X display ':987'"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace trailpatch
