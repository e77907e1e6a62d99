// PCLZF decoding on hand-made files (known answers), its header checks, the XML calibration
// reader and frame_<ts> names.
#include <gtest/gtest.h>

#include "formats_test_util.h"
#include "trailpatch/sensor/pclzf.h"

namespace trailpatch {
namespace {

using test::LiteralLzf;
using test::MakePclzf;
using test::U8;

std::string Depth16Le(const std::vector<uint16_t>& v) {
  std::string s;
  for (uint16_t x : v) {
    s += static_cast<char>(x & 0xff);
    s += static_cast<char>(x >> 8);
  }
  return s;
}

TEST(Pclzf, DecodesDepth16KnownAnswer) {
  const std::vector<uint16_t> depth = {0, 666, 1000, 1001, 1731, 0, 65535, 900};
  const std::string file = MakePclzf(4, 2, "depth16", LiteralLzf(Depth16Le(depth)), 16);
  ASSERT_EQ(file.size(), kPclzfHeaderSize + 17);
  const RawDepthImage img = DecodePclzfDepth(U8(file), file.size(), "a.pclzf");
  EXPECT_EQ(img.width, 4);
  EXPECT_EQ(img.height, 2);
  EXPECT_EQ(img.data, depth);
  EXPECT_EQ(img(1, 0), 666);
  EXPECT_EQ(img(2, 1), 65535);  // Row-major.
  const PclzfHeader h = ParsePclzfHeader(U8(file), file.size(), "a.pclzf");
  EXPECT_EQ(h.type, "depth16");
  EXPECT_EQ(h.compressed_size, 17u);
  EXPECT_EQ(h.uncompressed_size, 16u);
}

TEST(Pclzf, DecodesDepth16WithBackReference) {
  // 1000 mm everywhere: one 2-byte literal then 14 bytes copied from 2 back.
  std::string stream = "\x01";
  stream += Depth16Le({1000});
  stream += std::string("\xE0\x05\x01", 3);
  const std::string file = MakePclzf(8, 1, "depth16", stream, 16);
  const RawDepthImage img = DecodePclzfDepth(U8(file), file.size(), "b.pclzf");
  EXPECT_EQ(img.data, std::vector<uint16_t>(8, 1000));
}

TEST(Pclzf, Rgb24IsPlanar) {
  // R plane 10 20 30 40, G plane 50..80, B plane 90..120.
  std::string planar;
  for (int k = 0; k < 12; ++k) planar += static_cast<char>(10 * (k + 1));
  const std::string file = MakePclzf(2, 2, "rgb24", LiteralLzf(planar), 12);
  const RgbImage img = DecodePclzfRgb(U8(file), file.size(), "c.pclzf");
  ASSERT_EQ(img.size(), 4u);
  EXPECT_EQ(img(0, 0), (Rgb8{10, 50, 90}));
  EXPECT_EQ(img(1, 0), (Rgb8{20, 60, 100}));
  EXPECT_EQ(img(0, 1), (Rgb8{30, 70, 110}));
  EXPECT_EQ(img(1, 1), (Rgb8{40, 80, 120}));
  const PclzfImage raw = DecodePclzf(U8(file), file.size(), "c.pclzf");
  EXPECT_EQ(std::string(raw.bytes.begin(), raw.bytes.end()), planar);
}

TEST(Pclzf, HeaderErrorsNameTheFileAndTheProblem) {
  const std::string good = MakePclzf(4, 2, "depth16", LiteralLzf(std::string(16, '\1')), 16);
  auto decode = [](const std::string& f) { (void)DecodePclzfDepth(U8(f), f.size(), "x.pclzf"); };
  EXPECT_ERROR_NAMES(decode(good.substr(0, 20)), "x.pclzf", "truncated PCLZF file: 20 bytes");
  EXPECT_ERROR_NAMES(decode(good.substr(0, good.size() - 1)), "x.pclzf", "truncated PCLZF file");
  EXPECT_ERROR_NAMES(decode(good + "extra"), "x.pclzf", "size mismatch");
  std::string magic = good;
  magic[4] = 'X';
  EXPECT_ERROR_NAMES(decode(magic), "x.pclzf", "expected 'PCLZF'");
  EXPECT_ERROR_NAMES(decode(MakePclzf(4, 2, "depth16", LiteralLzf(std::string(16, '\1')), 18)),
                     "x.pclzf", "uncompressed_size: size mismatch");
  EXPECT_ERROR_NAMES(decode(MakePclzf(4, 2, "yuv422", LiteralLzf(std::string(16, '\1')), 16)),
                     "x.pclzf", "unsupported PCLZF image type 'yuv422'");
  EXPECT_ERROR_NAMES(decode(MakePclzf(0, 2, "depth16", "", 0)), "x.pclzf", "not in 1..16384");
  EXPECT_ERROR_NAMES(decode(MakePclzf(20000, 2, "depth16", "", 80000)), "x.pclzf", "not in 1..16384");
  // A 16384 x 16384 image claimed by a 3-byte stream: rejected before any allocation.
  EXPECT_ERROR_NAMES(decode(MakePclzf(16384, 16384, "depth16", "\x00\x01\x02", 16384u * 16384u * 2)),
                     "x.pclzf", "corrupt header");
  // A stream that decodes to fewer bytes than the header says.
  EXPECT_ERROR_NAMES(decode(MakePclzf(4, 2, "depth16", LiteralLzf(std::string(14, '\1')), 16)),
                     "x.pclzf", "decodes to 14 bytes, header says 16");
  // A corrupt back-reference.
  EXPECT_ERROR_NAMES(decode(MakePclzf(4, 2, "depth16", std::string("\x20\x05", 2), 16)), "x.pclzf",
                     "corrupt image data: LZF back-reference");
  // Right file, wrong expectations.
  EXPECT_ERROR_NAMES((void)DecodePclzfDepth(U8(good), good.size(), "x.pclzf", 640, 480), "x.pclzf",
                     "image is 4x2, expected 640x480");
  EXPECT_ERROR_NAMES((void)DecodePclzfRgb(U8(good), good.size(), "x.pclzf"), "x.pclzf",
                     "expected an rgb24 image, got 'depth16'");
}

TEST(Pclzf, CalibrationXml) {
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<rgb>\n<focal_length_x>520</focal_length_x>\n"
      "<focal_length_y>521</focal_length_y>\n<principal_point_x>319.5</principal_point_x>\n"
      "<principal_point_y>239.5</principal_point_y>\n</rgb>\n<depth>\n"
      "  <focal_length_x>570.3</focal_length_x>\n  <focal_length_y>570.4</focal_length_y>\n"
      "  <principal_point_x>314</principal_point_x>\n  <principal_point_y>235</principal_point_y>\n"
      "  <z_multiplication_factor>0.0002</z_multiplication_factor>\n</depth>\n";
  const PclzfCalibration c = ParsePclzfCalibration(xml, "f.xml");
  EXPECT_EQ(c.depth.focal_length_x, 570.3);  // The depth section, not the rgb one.
  EXPECT_EQ(c.depth.focal_length_y, 570.4);
  EXPECT_EQ(c.depth.principal_point_x, 314.0);
  EXPECT_EQ(c.depth.principal_point_y, 235.0);
  EXPECT_EQ(c.z_multiplication_factor, 0.0002);
  EXPECT_TRUE(c.has_rgb);
  EXPECT_EQ(c.rgb.focal_length_x, 520.0);
  const Intrinsics k = c.DepthIntrinsics(320, 240);
  EXPECT_EQ(k.width, 320);
  EXPECT_EQ(k.cx, 314.0);

  std::string missing = xml;
  const size_t z_begin = missing.find("<z_multiplication_factor>");
  const size_t z_end = missing.find("</z_multiplication_factor>") + 26;
  missing.erase(z_begin, z_end - z_begin);
  EXPECT_ERROR_NAMES((void)ParsePclzfCalibration(missing, "f.xml"), "f.xml",
                     "depth.z_multiplication_factor: missing tag <z_multiplication_factor> in <depth>");
  std::string bad = xml;
  bad.replace(bad.find("570.4"), 5, "5x0.4");
  EXPECT_ERROR_NAMES((void)ParsePclzfCalibration(bad, "f.xml"), "f.xml:10: depth.focal_length_y",
                     "expected a number, got '5x0.4'");
  EXPECT_ERROR_NAMES((void)ParsePclzfCalibration("<rgb></rgb>", "f.xml"), "f.xml",
                     "missing tag <depth>");
  // Malformed XML is the one XML reader's error (codec/xml.h), naming the unclosed element.
  EXPECT_ERROR_NAMES((void)ParsePclzfCalibration("<depth><focal_length_x>1", "f.xml"), "f.xml:1: XML",
                     "<focal_length_x> (line 1) is not closed");
  std::string negative = xml;
  negative.replace(negative.find("570.3"), 5, "-57.3");
  EXPECT_ERROR_NAMES((void)ParsePclzfCalibration(negative, "f.xml"), "depth.focal_length_x",
                     "expected a positive number");
}

TEST(Pclzf, FrameTimestamps) {
  double t = 0;
  size_t n = 0;
  ASSERT_TRUE(ParseFrameTimestamp("frame_20121214T142255.814212_depth.pclzf", &t, &n));
  EXPECT_NEAR(t, 1355494975.814212, 1e-6);
  EXPECT_EQ(n, std::string("frame_20121214T142255.814212").size());
  ASSERT_TRUE(ParseFrameTimestamp("frame_19700101T000000", &t, &n));
  EXPECT_EQ(t, 0.0);
  EXPECT_EQ(n, 21u);
  ASSERT_TRUE(ParseFrameTimestamp("frame_20000229T235959.5.pcd", &t, &n));  // Leap day.
  EXPECT_NEAR(t, 951868799.5, 1e-6);
  EXPECT_FALSE(ParseFrameTimestamp("frame_20010229T000000.0", &t));  // Not a leap year.
  EXPECT_FALSE(ParseFrameTimestamp("frame_20121314T142255.814212", &t));
  EXPECT_FALSE(ParseFrameTimestamp("frame_20121214X142255", &t));
  EXPECT_FALSE(ParseFrameTimestamp("frame_2012121", &t));
  EXPECT_FALSE(ParseFrameTimestamp("img_20121214T142255", &t));
}

}  // namespace
}  // namespace trailpatch
