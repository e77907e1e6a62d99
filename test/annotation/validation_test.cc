// Validation against the recording: every message kind, determinism, and the depth check on real
// frames (the recording's content hash itself is tested in test/sensor/content_hash_test.cc).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_scene.h"
#include "test_util.h"
#include "trailpatch/annotation/import.h"
#include "trailpatch/annotation/validation.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/random.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

struct Fixture {
  std::string dir;
  std::unique_ptr<Recording> rec;
  test::TestScene scene;
};

const Fixture& SmallScene() {
  static const Fixture f = [] {
    Fixture x;
    x.dir = test::ScratchDir("annotation_validation_scene");
    x.scene = test::MakeScene(160, 120, 6);
    test::WriteTestRecording(x.scene, x.dir + "/rec");
    x.rec = OpenRecording(x.dir + "/rec");
    return x;
  }();
  return f;
}

Footstep Step(const Recording& rec, int id, long long frame, double u, double v) {
  Footstep f;
  f.id = id;
  f.frame = frame;
  f.timestamp_s = frame >= 0 && frame < static_cast<long long>(rec.size()) ? rec.entry(frame).timestamp_s : 0;
  f.pixel = Eigen::Vector2d(u, v);
  f.subject = "s1";
  f.trail = "t";
  f.pass = 1;
  f.foot = Foot::kLeft;
  return f;
}

AnnotationFile FileFor(const Recording& rec, std::vector<Footstep> steps) {
  AnnotationFile a;
  a.recording = {rec.path(), RecordingContentHash(rec)};
  a.created = a.modified = "2014-05-31T12:00:00Z";
  a.footsteps = std::move(steps);
  return a;
}

std::vector<std::string> Lines(const AnnotationValidationReport& r) {
  std::vector<std::string> out;
  for (const auto& m : r.messages) out.push_back(m.ToString("a.json"));
  return out;
}

TEST(AnnotationValidation, CleanFileHasNoMessages) {
  const Recording& rec = *SmallScene().rec;
  const auto& s = SmallScene().scene;
  const AnnotationFile a = FileFor(rec, {Step(rec, 1, 0, s.ground_pixel.x(), s.ground_pixel.y()),
                                         Step(rec, 2, 0, s.rock_pixel.x(), s.rock_pixel.y()),
                                         Step(rec, 3, 5, 80, 60)});
  const AnnotationValidationReport r = ValidateAnnotations(a, rec);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.warnings, 0) << ::testing::PrintToString(Lines(r));
}

TEST(AnnotationValidation, EveryMessageNamesTheFootstepAndField) {
  const Recording& rec = *SmallScene().rec;
  std::vector<Footstep> steps = {
      Step(rec, 1, 6, 50, 50),         // frame does not exist (6 frames: 0..5)
      Step(rec, 2, 1, 159.6, 50),      // outside: u >= width - 0.5
      Step(rec, 3, 1, -0.5, -0.5),     // inside (the corner of pixel (0, 0)), but no depth there
      Step(rec, 4, 2, 80, 60),
      Step(rec, 5, 2, 82, 61),         // 2.2 px from #4, same subject and pass: error
      Step(rec, 6, 2, 77, 60),         // 3 px from #4, other pass: warning
      Step(rec, 7, 3, 100, 70),        // timestamp off, foot unknown
  };
  steps[5].pass = 2;
  steps[6].timestamp_s = 1000.75;
  steps[6].foot = Foot::kUnknown;
  const AnnotationValidationReport r = ValidateAnnotations(FileFor(rec, steps), rec);
  const std::vector<std::string> expected = {
      "error: a.json: footstep 1: frame: frame 6 does not exist (the recording has 6 frames, 0..5)",
      "error: a.json: footstep 2: pixel: (159.6, 50) is outside the 160x120 image (expected -0.5 <= u < 159.5 and -0.5 <= v < 119.5)",
      "warning: a.json: footstep 3: depth: no valid depth at the pixel; 0 of 9 pixels within 2 px have valid depth",
      "error: a.json: footstep 5: pixel: duplicate: 2.2 px from footstep 4 on the same frame with the same subject and pass",
      "warning: a.json: footstep 6: pixel: duplicate: 3.0 px from footstep 4 on the same frame (different subject or pass)",
      "warning: a.json: footstep 7: timestamp: 1000.75 s differs from frame 3's timestamp " +
          FormatDouble(rec.entry(3).timestamp_s) + " s",
      "warning: a.json: footstep 7: foot: unknown (expected left or right)",
  };
  EXPECT_EQ(Lines(r), expected);
  EXPECT_EQ(r.errors, 3);
  EXPECT_EQ(r.warnings, 4);
  EXPECT_EQ(r.FootstepsWithErrors(), (std::vector<int>{1, 2, 5}));
}

TEST(AnnotationValidation, DepthWindowFraction) {
  const Recording& rec = *SmallScene().rec;
  const auto& s = SmallScene().scene;
  // The hole covers u < hole_u1, v < hole_v1 (10 x 10 here). At u = hole_u1 the centre is valid
  // and 3 of the 5 window columns are (60%, under the 70% asked for); 4 px further all 25 are.
  AnnotationValidationOptions o;
  o.min_valid_depth_fraction = 0.7;
  ASSERT_EQ(s.hole_v0, 0);
  const AnnotationFile a = FileFor(rec, {Step(rec, 1, 0, s.hole_u1, 5), Step(rec, 2, 0, s.hole_u1 + 4, 5)});
  const AnnotationValidationReport r = ValidateAnnotations(a, rec, o);
  ASSERT_EQ(r.messages.size(), 1u) << ::testing::PrintToString(Lines(r));
  EXPECT_EQ(Lines(r)[0], "warning: a.json: footstep 1: depth: 15 of 25 pixels within 2 px have valid depth");
}

TEST(AnnotationValidation, ContentHashMismatchIsAnErrorUnlessForced) {
  const Recording& rec = *SmallScene().rec;
  AnnotationFile a = FileFor(rec, {Step(rec, 1, 0, 80, 60)});
  a.recording.content_hash = "sha256:" + std::string(64, '0');
  AnnotationValidationReport r = ValidateAnnotations(a, rec);
  ASSERT_EQ(r.errors, 1);
  EXPECT_EQ(r.messages[0].footstep_id, 0);
  EXPECT_EQ(r.messages[0].field, "recording");
  EXPECT_NE(r.messages[0].text.find("(--force to accept)"), std::string::npos);
  AnnotationValidationOptions o;
  o.hash_mismatch_is_error = false;
  r = ValidateAnnotations(a, rec, o);
  EXPECT_EQ(r.errors, 0);
  EXPECT_EQ(r.warnings, 1);
}

TEST(AnnotationValidation, SameMessagesWhateverTheThreadCount) {
  const Recording& rec = *SmallScene().rec;
  std::vector<Footstep> steps;
  Rng rng(test::BaseSeed());
  for (int i = 1; i <= 60; ++i)
    steps.push_back(Step(rec, i, static_cast<long long>(rng.Below(7)), rng.Uniform(-5, 165), rng.Uniform(-5, 125)));
  const AnnotationFile a = FileFor(rec, steps);
  AnnotationValidationOptions one, many;
  one.threads = 1;
  many.threads = 7;
  EXPECT_EQ(Lines(ValidateAnnotations(a, rec, one)), Lines(ValidateAnnotations(a, rec, many)));
  EXPECT_GT(ValidateAnnotations(a, rec, one).messages.size(), 10u);
}

TEST(AnnotationValidation, ValidateFootstepReportsDuplicatesBothWays) {
  const Recording& rec = *SmallScene().rec;
  const std::vector<Footstep> all = {Step(rec, 1, 0, 80, 60), Step(rec, 2, 0, 81, 60)};
  EXPECT_EQ(ValidateFootstep(all[0], all, rec, nullptr).size(), 1u);
  EXPECT_EQ(ValidateFootstep(all[1], all, rec, nullptr).size(), 1u);
}

TEST(AnnotationValidation, DepthCheckOnARealFrame) {
  const std::string pclzf = test::RequireShared("pcl-testdata/test/grabber_sequences/pclzf");
  RecordingOptions ro;
  ro.gravity_from_ground_plane = false;
  const auto rec = OpenRecording(pclzf, ro);
  const Frame f = rec->Read(1);
  // A pixel whose 5x5 window is fully valid and one with no valid depth at all, found in the data.
  Eigen::Vector2d valid(-1, -1), invalid(-1, -1);
  for (int v = 2; v < f.depth_m.height - 2 && (valid.x() < 0 || invalid.x() < 0); ++v)
    for (int u = 2; u < f.depth_m.width - 2; ++u) {
      int n = 0;
      for (int dv = -2; dv <= 2; ++dv)
        for (int du = -2; du <= 2; ++du) n += std::isfinite(f.depth_m(u + du, v + dv));
      if (n == 25 && valid.x() < 0) valid = Eigen::Vector2d(u, v);
      if (n == 0 && invalid.x() < 0) invalid = Eigen::Vector2d(u, v);
    }
  ASSERT_GE(valid.x(), 0);
  ASSERT_GE(invalid.x(), 0) << "the real frame has invalid regions (Kinect shadows)";
  const AnnotationFile a = FileFor(*rec, {Step(*rec, 1, 1, valid.x(), valid.y()), Step(*rec, 2, 1, invalid.x(), invalid.y())});
  const AnnotationValidationReport r = ValidateAnnotations(a, *rec);
  ASSERT_EQ(r.messages.size(), 1u) << ::testing::PrintToString(Lines(r));
  EXPECT_EQ(r.messages[0].footstep_id, 2);
  EXPECT_EQ(r.messages[0].field, "depth");
}

TEST(AnnotationImport, TimestampsAndNumbering) {
  const Recording& rec = *SmallScene().rec;
  std::vector<Footstep> steps = {Step(rec, 0, 3, 1, 1), Step(rec, 0, 99, 1, 1)};
  steps[0].timestamp_s = steps[1].timestamp_s = -1;
  FillTimestamps(rec, &steps);
  EXPECT_DOUBLE_EQ(steps[0].timestamp_s, rec.entry(3).timestamp_s);
  EXPECT_DOUBLE_EQ(steps[1].timestamp_s, -1);  // Not in the recording: validation reports it.
  const AnnotationFile a = MakeAnnotationFile(SmallScene().dir + "/ann/a.json", rec, "sha256:" + std::string(64, 'e'),
                                              "me", steps, "2014-05-31T12:00:00Z");
  EXPECT_EQ(a.footsteps[0].id, 1);
  EXPECT_EQ(a.footsteps[1].id, 2);
  EXPECT_EQ(a.recording.path, "../rec");
}

}  // namespace
}  // namespace trailpatch
