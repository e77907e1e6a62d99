// FinishImport (annotation/import.h), what import-cvat and import-csv do after reading: timestamps
// from the recording, ids 1..n, validation messages located at the source's lines, and
// --drop-invalid. Without the CLI.
#include <gtest/gtest.h>

#include "test_scene.h"
#include "test_util.h"
#include "trailpatch/annotation/import.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {
namespace {

// Two footsteps on the test scene's ground: frame 1 is fine, the second lies outside the image.
ImportResult TwoImported(const test::TestScene& scene) {
  ImportResult r;
  r.footsteps.resize(2);
  r.footsteps[0].frame = 1;
  r.footsteps[0].pixel = scene.ground_pixel;
  r.footsteps[1].frame = 2;
  r.footsteps[1].pixel = Eigen::Vector2d(scene.intrinsics.width + 50, 10);
  r.source_lines = {7, 9};
  return r;
}

class FinishImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::ScratchDir("finish_import");
    scene_ = test::MakeScene(160, 120, 4);
    test::WriteTestRecording(scene_, dir_ + "/rec");
    rec_ = OpenRecording(dir_ + "/rec");
    options_.annotator = "tester";
    options_.now_utc = "2014-05-31T12:00:00Z";
    options_.validation.check_depth = false;
  }
  ImportedAnnotations Finish() const {
    return FinishImport(*rec_, "sha256:test", dir_ + "/a.json", "in.csv", TwoImported(scene_),
                        options_);
  }
  std::string dir_;
  test::TestScene scene_;
  std::unique_ptr<Recording> rec_;
  ImportFinishOptions options_;
};

TEST_F(FinishImportTest, ErrorsAreLocatedAndNothingIsWritable) {
  const ImportedAnnotations r = Finish();
  EXPECT_FALSE(r.writable);
  EXPECT_GE(r.report.errors, 1) << ::testing::PrintToString(r.messages);
  EXPECT_EQ(r.dropped, 0);
  ASSERT_EQ(r.file.footsteps.size(), 2u);
  EXPECT_EQ(r.file.footsteps[0].id, 1);
  EXPECT_EQ(r.file.footsteps[1].id, 2);
  EXPECT_EQ(r.file.footsteps[0].timestamp_s, rec_->entry(1).timestamp_s);
  EXPECT_EQ(r.file.annotator, "tester");
  EXPECT_EQ(r.file.created, "2014-05-31T12:00:00Z");
  EXPECT_EQ(r.file.recording.content_hash, "sha256:test");
  ASSERT_EQ(r.messages.size(), r.report.messages.size());
  bool located = false;
  for (const std::string& m : r.messages) located |= m.find("in.csv:9") != std::string::npos;
  EXPECT_TRUE(located) << ::testing::PrintToString(r.messages);
}

TEST_F(FinishImportTest, DropInvalidKeepsTheGoodFootsteps) {
  options_.drop_invalid = true;
  const ImportedAnnotations r = Finish();
  EXPECT_TRUE(r.writable);
  EXPECT_EQ(r.dropped, 1);
  ASSERT_EQ(r.file.footsteps.size(), 1u);
  EXPECT_EQ(r.file.footsteps[0].id, 1);
  EXPECT_EQ(r.file.footsteps[0].frame, 1);
}

}  // namespace
}  // namespace trailpatch
