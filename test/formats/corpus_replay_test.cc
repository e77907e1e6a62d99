// Replays every file of the committed fuzz corpus (test/fuzz/corpus/<target>/) through the same
// entry points the libFuzzer targets use, so the seeds (and any crash reproducer added there)
// run in every normal build. A crash, an ASan report in a sanitizer build, an exception other
// than trailpatch::Error, or a broken invariant (abort) fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "formats_test_util.h"
#include "fuzz_targets.h"
#include "trailpatch/codec/png_codec.h"
#include "trailpatch/sensor/pcd.h"
#include "trailpatch/sensor/pclzf.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

TEST(FuzzCorpus, EveryTargetHasSeedsAndReplaysThemCleanly) {
  const fs::path corpus = TRAILPATCH_FUZZ_CORPUS;
  ASSERT_TRUE(fs::is_directory(corpus)) << corpus;
  for (const fuzz::FuzzTarget& t : fuzz::AllFuzzTargets()) {
    const fs::path dir = corpus / t.name;
    ASSERT_TRUE(fs::is_directory(dir)) << "no seed corpus for fuzz target " << t.name;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    EXPECT_GE(files.size(), 3u) << t.name;
    for (const fs::path& f : files) {
      SCOPED_TRACE(f.string());
      const std::string bytes = test::ReadBytes(f.string());
      EXPECT_LE(bytes.size(), 4096u) << "seeds stay tiny";
      EXPECT_NO_THROW(t.run(test::U8(bytes), bytes.size()));
    }
  }
}

// The seeds are not only bad inputs: the well-formed ones must decode.
TEST(FuzzCorpus, WellFormedSeedsDecode) {
  const fs::path corpus = TRAILPATCH_FUZZ_CORPUS;
  const std::string depth = test::ReadBytes((corpus / "pclzf" / "depth16_backref").string());
  EXPECT_NO_THROW((void)DecodePclzfDepth(test::U8(depth), depth.size(), "seed"));
  for (const char* name : {"ascii_organized_rgba", "binary_organized_rgb", "binary_compressed",
                           "ascii_unorganized_extra"}) {
    const std::string pcd = test::ReadBytes((corpus / "pcd" / name).string());
    EXPECT_NO_THROW((void)DecodePcd(test::U8(pcd), pcd.size(), name)) << name;
  }
  for (const char* name : {"depth16_all_filters", "depth16_multi_idat", "depth16_stored"}) {
    const std::string png = test::ReadBytes((corpus / "png" / name).string());
    EXPECT_NO_THROW((void)DecodePngDepth16(test::U8(png), png.size(), name, {true, true})) << name;
  }
  for (const char* name : {"rgb8_paeth", "rgba8_sub", "grey_alpha8", "grey8_up"}) {
    const std::string png = test::ReadBytes((corpus / "png" / name).string());
    EXPECT_NO_THROW((void)DecodePngRgb8(test::U8(png), png.size(), name, {true, true})) << name;
  }
}

}  // namespace
}  // namespace trailpatch
