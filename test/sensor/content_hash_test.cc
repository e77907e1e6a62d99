// RecordingContentHash(const Recording&), the one identity of a recording that annotation files
// and reports record: stable, independent of where the recording lives and of the working
// directory, and different for another, truncated or re-exported recording. Real PCL data for
// PCLZF / TIFF, the real TUM frames for a format whose depth and rgb files share their names.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_util.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/atomic_file.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

bool IsSha256(const std::string& h) { return h.rfind("sha256:", 0) == 0 && h.size() == 7 + 64; }

// The hash with the process in another working directory (the old hash resolved recording-relative
// file names against it, so it changed with the folder the command was started in).
std::string HashFrom(const std::string& cwd, const std::string& recording_path) {
  const fs::path before = fs::current_path();
  fs::current_path(cwd);
  const std::string h = RecordingContentHash(*OpenRecording(recording_path));
  fs::current_path(before);
  return h;
}

TEST(RecordingContentHash, RealPclzfAndTiffRecordings) {
  const std::string pclzf = fs::absolute(test::RequireShared("pcl-testdata/test/grabber_sequences/pclzf")).string();
  const std::string tiff = fs::absolute(test::RequireShared("pcl-testdata/test/grabber_sequences/tiff")).string();
  const std::string h1 = RecordingContentHash(*OpenRecording(pclzf));
  EXPECT_TRUE(IsSha256(h1)) << h1;
  EXPECT_EQ(h1, RecordingContentHash(*OpenRecording(pclzf)));
  EXPECT_EQ(h1, HashFrom(fs::temp_directory_path().string(), pclzf));
  const std::string h2 = RecordingContentHash(*OpenRecording(tiff));
  EXPECT_TRUE(IsSha256(h2)) << h2;
  EXPECT_NE(h1, h2);  // Same frames, other files: another recording as far as files go.

  // A moved copy keeps its identity; a copy missing a frame does not.
  const std::string dir = test::ScratchDir("sensor_content_hash_copy");
  fs::copy(pclzf, dir + "/moved");
  EXPECT_EQ(RecordingContentHash(*OpenRecording(dir + "/moved")), h1);
  fs::copy(pclzf, dir + "/short");
  int removed = 0;
  for (const auto& e : fs::directory_iterator(dir + "/short"))
    if (e.path().filename().string().rfind("frame_20121214T142256.332395", 0) == 0) {
      fs::remove(e.path());
      ++removed;
    }
  ASSERT_GT(removed, 0) << "the frame this test removes is not in " << pclzf;
  EXPECT_NE(RecordingContentHash(*OpenRecording(dir + "/short")), h1);
}

// A TUM folder from the two real fr2 frames: depth/N.png and rgb/N.png share their file names, and
// the index files name them relative to the folder.
std::string WriteTum(const std::string& name, bool swap_rgb) {
  const std::string ch7 = test::RequireShared("tum-fr2-desk-pair/ch7");
  const std::string dir = test::ScratchDir(name);
  fs::create_directories(dir + "/depth");
  fs::create_directories(dir + "/rgb");
  for (int i : {1, 2}) {
    const int rgb = swap_rgb ? 3 - i : i;
    fs::copy_file(ch7 + "/" + std::to_string(i) + "_depth.png", dir + "/depth/" + std::to_string(i) + ".png");
    fs::copy_file(ch7 + "/" + std::to_string(rgb) + ".png", dir + "/rgb/" + std::to_string(i) + ".png");
  }
  WriteFileAtomic(dir + "/depth.txt", "# depth\n100.000 depth/1.png\n100.033 depth/2.png\n");
  WriteFileAtomic(dir + "/rgb.txt", "# rgb\n100.001 rgb/1.png\n100.034 rgb/2.png\n");
  return fs::absolute(dir).string();
}

TEST(RecordingContentHash, TumDoesNotDependOnTheWorkingDirectory) {
  const std::string tum = WriteTum("sensor_content_hash_tum", false);
  const std::string h = RecordingContentHash(*OpenRecording(tum));
  EXPECT_TRUE(IsSha256(h)) << h;
  EXPECT_EQ(h, HashFrom(fs::temp_directory_path().string(), tum));
  EXPECT_EQ(h, HashFrom(tum, "."));  // Opened as "." from inside the folder.
  // The same depth with the other frame's colour image (another size): another recording.
  EXPECT_NE(h, RecordingContentHash(*OpenRecording(WriteTum("sensor_content_hash_tum_swapped", true))));
}

TEST(RecordingContentHash, CanonicalFormatIsTheHashOfItsIndexFiles) {
  const std::string dir = test::ScratchDir("sensor_content_hash_canonical");
  CanonicalRecordingMeta meta;
  meta.sensor = "unit-test";
  meta.intrinsics.width = 8;
  meta.intrinsics.height = 6;
  meta.intrinsics.cx = 4;
  meta.intrinsics.cy = 3;
  meta.depth_scale_m = 0.001;
  CanonicalWriter writer(dir, meta);
  RawDepthImage d(8, 6);
  for (auto& z : d.data) z = 1000;
  writer.WriteFrame(0, 0.0, d, nullptr);
  writer.WriteFrame(1, 1.0 / 30, d, nullptr);
  writer.Finish({});
  EXPECT_EQ(RecordingContentHash(*OpenRecording(dir)), RecordingContentHash(dir));
}

}  // namespace
}  // namespace trailpatch
