// Every bad input a reader can meet gives one-line trailpatch::Error naming the file; a bad frame
// in the middle of a recording is reported by TryRead while the other frames still read.
#include <gtest/gtest.h>

#include <filesystem>

#include "formats_test_util.h"
#include "trailpatch/codec/image_codec.h"
#include "trailpatch/sensor/pclzf.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;
using test::kGrabberStamps;

// Replaces the (symlinked) file with `bytes`.
void Overwrite(const std::string& path, const std::string& bytes) {
  fs::remove(path);
  test::WriteBytes(path, bytes);
}

// Frame 1 must fail naming `file` and `what`; frames 0 and 2 must still read.
void ExpectOnlyMiddleFrameFails(const Recording& rec, const std::string& file,
                                const std::string& what) {
  ASSERT_EQ(rec.size(), 3u);
  const FrameReadResult bad = rec.TryRead(1);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find(file), std::string::npos) << bad.error;
  EXPECT_NE(bad.error.find(what), std::string::npos) << bad.error;
  EXPECT_EQ(bad.error.find('\n'), std::string::npos) << bad.error;
  EXPECT_ERROR_NAMES((void)rec.Read(1), file, what);
  for (size_t i : {0u, 2u}) {
    const FrameReadResult ok = rec.TryRead(i);
    EXPECT_TRUE(ok.ok) << ok.error;
    EXPECT_EQ(ok.frame.depth_m.width, 640);
  }
}

std::string MiddlePclzf(const std::string& dir, const char* kind) {
  return dir + "/frame_" + kGrabberStamps[1] + "_" + kind + ".pclzf";
}

TEST(BadInput, PclzfFramesInTheMiddleOfARecording) {
  const std::string real = test::ReadBytes(test::GrabberDir("pclzf") + "/frame_" +
                                           kGrabberStamps[1] + "_depth.pclzf");
  ASSERT_GT(real.size(), 1000u);
  struct Case {
    const char* name;
    std::string bytes;
    const char* what;
  };
  std::string magic = real;
  magic.replace(0, 5, "PCLZX");
  std::string corrupt = real;
  corrupt[kPclzfHeaderSize] = '\x20';  // The stream starts with a back-reference.
  // A stream cut short with a header that agrees: decodes to fewer bytes than the image needs.
  std::string short_stream = real.substr(0, real.size() - 100);
  short_stream.replace(29, 4, test::U32Le(static_cast<uint32_t>(short_stream.size() - kPclzfHeaderSize)));
  const std::string small = test::MakePclzf(320, 240, "depth16", "", 320 * 240 * 2);
  const std::vector<Case> cases = {
      {"truncated", real.substr(0, real.size() / 2), "truncated PCLZF file"},
      {"header_only", real.substr(0, 30), "truncated PCLZF file: 30 bytes"},
      {"empty", "", "truncated PCLZF file: 0 bytes"},
      {"magic", magic, "expected 'PCLZF'"},
      {"size_mismatch", real + "xx", "size mismatch"},
      {"corrupt_lzf", corrupt, "corrupt image data"},
      {"short_stream", short_stream, "corrupt image data"},
      {"wrong_type", test::MakePclzf(2, 2, "rgb24", test::LiteralLzf(std::string(12, 'c')), 12),
       "expected a depth16 image, got 'rgb24'"},
      {"wrong_size", small, "corrupt header"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string dir = test::CopyGrabberDir("pclzf", std::string("bad_pclzf_") + c.name);
    Overwrite(MiddlePclzf(dir, "depth"), c.bytes);
    const auto rec = OpenPclzfRecording(dir, {});
    ExpectOnlyMiddleFrameFails(*rec, MiddlePclzf(dir, "depth"), c.what);
  }
}

TEST(BadInput, PclzfWrongImageSizeRgbAndCalibration) {
  // A valid 320x240 depth frame among 640x480 ones.
  const std::string stream = test::LiteralLzf(std::string(320 * 240 * 2, '\0'));
  {
    const std::string dir = test::CopyGrabberDir("pclzf", "bad_pclzf_small");
    Overwrite(MiddlePclzf(dir, "depth"), test::MakePclzf(320, 240, "depth16", stream, 320 * 240 * 2));
    ExpectOnlyMiddleFrameFails(*OpenPclzfRecording(dir, {}), MiddlePclzf(dir, "depth"),
                               "image is 320x240, expected 640x480");
  }
  {
    const std::string dir = test::CopyGrabberDir("pclzf", "bad_pclzf_rgb");
    Overwrite(MiddlePclzf(dir, "rgb"), "PCLZF");
    ExpectOnlyMiddleFrameFails(*OpenPclzfRecording(dir, {}), MiddlePclzf(dir, "rgb"), "truncated");
  }
  {
    const std::string dir = test::CopyGrabberDir("pclzf", "bad_pclzf_xml");
    const std::string xml = dir + "/frame_" + kGrabberStamps[1] + ".xml";
    std::string text = test::ReadBytes(test::GrabberDir("pclzf") + "/frame_" + kGrabberStamps[1] + ".xml");
    const size_t at = text.rfind("<principal_point_y>");
    text.erase(at, text.find('\n', at) - at);
    Overwrite(xml, text);
    ExpectOnlyMiddleFrameFails(*OpenPclzfRecording(dir, {}), xml,
                               "missing tag <principal_point_y> in <depth>");
  }
  {
    // Without calibration files the defaults are used, and said so.
    const std::string dir = test::CopyGrabberDir("pclzf", "pclzf_no_xml");
    for (const char* ts : kGrabberStamps) fs::remove(dir + "/frame_" + ts + ".xml");
    const auto rec = OpenPclzfRecording(dir, {});
    EXPECT_NE(rec->sensor().find("default intrinsics"), std::string::npos) << rec->sensor();
    EXPECT_EQ(rec->intrinsics().cx, 320.0);
    EXPECT_EQ(rec->Read(1).depth_scale_m, 0.001);
  }
}

TEST(BadInput, TiffFrames) {
  const std::string middle = "/frame_" + std::string(kGrabberStamps[1]) + "_depth.tiff";
  {
    const std::string dir = test::CopyGrabberDir("tiff", "bad_tiff_garbage");
    Overwrite(dir + middle, "II*\0 this is not a tiff");
    ExpectOnlyMiddleFrameFails(*OpenTiffRecording(dir, {}), dir + middle, "cannot decode image");
  }
  {
    const std::string dir = test::CopyGrabberDir("tiff", "bad_tiff_size");
    fs::remove(dir + middle);
    WriteDepth16Png(dir + middle, RawDepthImage(320, 240, 1000));  // OpenCV reads by content.
    ExpectOnlyMiddleFrameFails(*OpenTiffRecording(dir, {}), dir + middle,
                               "image is 320x240, expected 640x480");
  }
  {
    const std::string dir = test::CopyGrabberDir("tiff", "bad_tiff_8bit");
    const std::string rgb = test::GrabberDir("tiff") + "/frame_" + kGrabberStamps[1] + "_rgb.tiff";
    Overwrite(dir + middle, test::ReadBytes(rgb));
    ExpectOnlyMiddleFrameFails(*OpenTiffRecording(dir, {}), dir + middle, "16-bit");
  }
}

TEST(BadInput, PcdFrames) {
  const std::string middle = "/frame_" + std::string(kGrabberStamps[1]) + ".pcd";
  const std::string real = test::ReadBytes(test::GrabberDir("pcd") + middle);
  {
    const std::string dir = test::CopyGrabberDir("pcd", "bad_pcd_truncated");
    // (PCL pads binary_compressed files with ~4 kB after the stream: cut well into it.)
    Overwrite(dir + middle, real.substr(0, real.size() / 2));
    ExpectOnlyMiddleFrameFails(*OpenPcdRecording(dir, {}), dir + middle, "truncated");
  }
  {
    const std::string dir = test::CopyGrabberDir("pcd", "bad_pcd_header");
    std::string bad = real;
    bad.replace(bad.find("SIZE 4 4 4 4"), 12, "SIZE 4 4 4  ");
    Overwrite(dir + middle, bad);
    ExpectOnlyMiddleFrameFails(*OpenPcdRecording(dir, {}), dir + middle, "SIZE: expected 4 values");
  }
  {
    const std::string dir = test::CopyGrabberDir("pcd", "bad_pcd_corrupt");
    std::string bad = real;
    const size_t body = bad.find("DATA binary_compressed\n") + 23;
    bad[body + 8] = '\x20';  // The LZF stream starts with a back-reference.
    Overwrite(dir + middle, bad);
    ExpectOnlyMiddleFrameFails(*OpenPcdRecording(dir, {}), dir + middle, "corrupt compressed data");
  }
  {
    const std::string dir = test::CopyGrabberDir("pcd", "bad_pcd_size");
    Overwrite(dir + middle, "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nDATA ascii\n"
                            "0 0 1\n0 0 1\n0 0 1\n0 0 1\n");
    ExpectOnlyMiddleFrameFails(*OpenPcdRecording(dir, {}), dir + middle,
                               "cloud is 2x2, expected 640x480");
  }
  {
    // An unorganized first frame cannot give intrinsics.
    const std::string dir = test::ScratchDir("bad_pcd_unorganized");
    test::WriteBytes(dir + "/a.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n0 0 1\n");
    EXPECT_ERROR_NAMES((void)OpenPcdRecording(dir, {}), dir + "/a.pcd", "not an organized cloud");
  }
}

TEST(BadInput, TumFramesAndLists) {
  {
    // A listed-but-missing depth PNG in the middle.
    const std::string dir = test::MakeTumDir("bad_tum_missing");
    test::WriteBytes(dir + "/depth.txt",
                     "# depth\n1305031449.58 depth/1.png\n1305031449.60 depth/gone.png\n"
                     "1305031449.62 depth/2.png\n");
    const auto rec = OpenTumRecording(dir, {});
    ExpectOnlyMiddleFrameFails(*rec, dir + "/depth/gone.png", "missing (listed in depth.txt line 3)");
  }
  {
    // Unreadable and wrong-size PNGs.
    const std::string dir = test::MakeTumDir("bad_tum_png");
    test::WriteBytes(dir + "/depth/garbage.png", "\x89PNG\r\n\x1a\n garbage");
    WriteDepth16Png(dir + "/depth/small.png", RawDepthImage(320, 240, 5000));
    test::WriteBytes(dir + "/depth.txt",
                     "1305031449.58 depth/1.png\n1305031449.60 depth/garbage.png\n"
                     "1305031449.62 depth/2.png\n");
    ExpectOnlyMiddleFrameFails(*OpenTumRecording(dir, {}), dir + "/depth/garbage.png",
                               "cannot decode image");
    test::WriteBytes(dir + "/depth.txt",
                     "1305031449.58 depth/1.png\n1305031449.60 depth/small.png\n"
                     "1305031449.62 depth/2.png\n");
    ExpectOnlyMiddleFrameFails(*OpenTumRecording(dir, {}), dir + "/depth/small.png",
                               "image is 320x240, expected 640x480");
  }
  {
    // A missing colour image fails its frame too.
    const std::string dir = test::MakeTumDir("bad_tum_rgb");
    test::WriteBytes(dir + "/depth.txt",
                     "1305031449.50 depth/1.png\n1305031449.585 depth/2.png\n1305031449.65 depth/1.png\n");
    test::WriteBytes(dir + "/rgb.txt", "1305031449.585 rgb/none.png\n");
    ExpectOnlyMiddleFrameFails(*OpenTumRecording(dir, {}), dir + "/rgb/none.png",
                               "missing (listed in rgb.txt line 1)");
  }
  {
    const std::string dir = test::MakeTumDir("bad_tum_lists");
    test::WriteBytes(dir + "/depth.txt", "1305031449.62 depth/2.png\n1305031449.58 depth/1.png\n");
    EXPECT_ERROR_NAMES((void)OpenTumRecording(dir, {}), dir + "/depth.txt:2",
                       "timestamps must increase");
    test::WriteBytes(dir + "/depth.txt", "1305031449.58 depth/1.png\n1305031449.62 depth/2.png extra\n");
    EXPECT_ERROR_NAMES((void)OpenTumRecording(dir, {}), dir + "/depth.txt:2",
                       "expected 'timestamp filename'");
    test::WriteBytes(dir + "/depth.txt", "# nothing\n");
    EXPECT_ERROR_NAMES((void)OpenTumRecording(dir, {}), dir + "/depth.txt", "no depth images listed");
    test::WriteBytes(dir + "/depth.txt", test::kTumDepthTxt);
    test::WriteBytes(dir + "/rgb.txt", "1 rgb/1.png\n1 rgb/2.png\n");
    EXPECT_ERROR_NAMES((void)OpenTumRecording(dir, {}), dir + "/rgb.txt:2", "timestamps must increase");
    test::WriteBytes(dir + "/rgb.txt", test::kTumRgbTxt);
    test::WriteBytes(dir + "/accelerometer.txt", "1305031449.5 1 2\n");
    EXPECT_ERROR_NAMES((void)OpenTumRecording(dir, {}), dir + "/accelerometer.txt:1",
                       "expected 'timestamp ax ay az'");
    fs::remove(dir + "/depth.txt");
    EXPECT_ERROR_NAMES((void)OpenTumRecording(dir, {}), dir + "/depth.txt", "");
  }
}

TEST(BadInput, DirectoriesWithoutFrames) {
  const std::string empty = test::ScratchDir("bad_empty_dir");
  EXPECT_ERROR_NAMES((void)OpenPclzfRecording(empty, {}), empty, "no frame_<ts>_depth.pclzf files");
  EXPECT_ERROR_NAMES((void)OpenTiffRecording(empty, {}), empty, "no frame_<ts>_depth.tiff files");
  EXPECT_ERROR_NAMES((void)OpenPcdRecording(empty, {}), empty, "no *.pcd files");
  const std::string nowhere = empty + "/does_not_exist";
  for (auto open : {&OpenPclzfRecording, &OpenTiffRecording, &OpenPcdRecording, &OpenTumRecording})
    EXPECT_ERROR_NAMES((void)open(nowhere, {}), nowhere, "not a directory");
  test::WriteBytes(empty + "/frame_2012_depth.pclzf", "PCLZF");
  EXPECT_ERROR_NAMES((void)OpenPclzfRecording(empty, {}), empty + "/frame_2012_depth.pclzf",
                     "expected a name frame_YYYYMMDDTHHMMSS.ffffff_depth.pclzf");
}

}  // namespace
}  // namespace trailpatch
