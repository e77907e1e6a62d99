// --frames LIST and --frames-of A.json (annotation/frame_selection.h) without the CLI: known
// answers, the order and duplicates rule, and errors that name the option or the file's line.
#include <gtest/gtest.h>

#include "test_util.h"
#include "trailpatch/annotation/frame_selection.h"
#include "trailpatch/util/atomic_file.h"

namespace trailpatch {
namespace {

using test::ErrorOf;

TEST(FrameSelection, ListsAndRangesAreSortedAndUnique) {
  EXPECT_EQ(ParseFrameList("all", 4), (std::vector<size_t>{0, 1, 2, 3}));
  EXPECT_EQ(ParseFrameList("all", 0), std::vector<size_t>{});
  EXPECT_EQ(ParseFrameList("7, 2-4,3 ,0", 8), (std::vector<size_t>{0, 2, 3, 4, 7}));
  EXPECT_EQ(ParseFrameList("5-5", 6), std::vector<size_t>{5});
}

TEST(FrameSelection, BadListsNameTheOption) {
  EXPECT_EQ(ErrorOf([] { ParseFrameList("1,x", 10); }),
            "--frames: 'x' is not a frame index or range A-B (expected e.g. 0,5,10-20 or all)");
  EXPECT_EQ(ErrorOf([] { ParseFrameList("4-2", 10, "--only"); }),
            "--only: '4-2' is not a frame index or range A-B (expected e.g. 0,5,10-20 or all)");
  EXPECT_EQ(ErrorOf([] { ParseFrameList("-1", 10); }),
            "--frames: '-1' is not a frame index or range A-B (expected e.g. 0,5,10-20 or all)");
  EXPECT_EQ(ErrorOf([] { ParseFrameList("3-10", 10); }),
            "--frames: frame 10 is out of range (the recording has 10 frames)");
}

TEST(FrameSelection, FramesOfFootstepsAreDistinctAndAscending) {
  std::vector<Footstep> steps(4);
  steps[0].frame = 9;
  steps[1].frame = 2;
  steps[2].frame = 9;
  steps[3].frame = 0;
  EXPECT_EQ(FramesOfFootsteps(steps), (std::vector<size_t>{0, 2, 9}));
  EXPECT_EQ(FramesOfFootsteps({}), std::vector<size_t>{});
}

TEST(FrameSelection, FramesOfAnnotationsReadsOnlyTheFramesAndNamesTheFootstep) {
  const std::string path = test::ScratchDir("frames_of") + "/a.json";
  WriteFileAtomic(path, "{\"footsteps\": [\n  {\"frame\": 4},\n  {\"frame\": 1},\n  {\"frame\": 4}\n]}\n");
  EXPECT_EQ(FramesOfAnnotations(path, 5), (std::vector<size_t>{1, 4}));
  EXPECT_EQ(ErrorOf([&] { FramesOfAnnotations(path, 4); }),
            path + ": footsteps[0].frame: frame 4 is out of range (the recording has 4 frames)");
}

}  // namespace
}  // namespace trailpatch
