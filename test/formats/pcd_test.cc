// Our PCD reader against PCL's pcl::io::loadPCDFile (the oracle) on real organized clouds and on
// small clouds PCL writes in all three encodings; hand-made variants; every header error.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>

#include "formats_test_util.h"
#include "trailpatch/sensor/pcd.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

using test::RequireShared;
using test::U8;

bool SameFloat(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// Compares our reading of `path` with PCL's, point by point, bit for bit.
template <typename PointT>
void ExpectSameAsPcl(const std::string& path, const PcdCloud& ours) {
  pcl::PointCloud<PointT> theirs;
  ASSERT_EQ(pcl::io::loadPCDFile(path, theirs), 0) << path;
  ASSERT_EQ(ours.width, static_cast<int>(theirs.width)) << path;
  ASSERT_EQ(ours.height, static_cast<int>(theirs.height)) << path;
  ASSERT_EQ(ours.size(), theirs.size()) << path;
  EXPECT_EQ(ours.organized, theirs.isOrganized());
  size_t bad_xyz = 0, bad_rgb = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    const PointT& p = theirs[i];
    const Eigen::Vector3f& q = ours.points[i];
    if (!SameFloat(p.x, q.x()) || !SameFloat(p.y, q.y()) || !SameFloat(p.z, q.z())) ++bad_xyz;
    if (ours.has_rgb && !(ours.rgb[i] == Rgb8{p.r, p.g, p.b})) ++bad_rgb;
  }
  EXPECT_EQ(bad_xyz, 0u) << path;
  EXPECT_EQ(bad_rgb, 0u) << path;
  EXPECT_TRUE(ours.viewpoint_origin.cast<float>().isApprox(theirs.sensor_origin_.template head<3>()) ||
              (ours.viewpoint_origin.norm() == 0 && theirs.sensor_origin_.norm() == 0));
  EXPECT_NEAR(std::abs(ours.viewpoint_orientation.cast<float>().dot(theirs.sensor_orientation_)), 1.0f,
              1e-6f)
      << path;
}

void ExpectRealPcdMatchesPcl(const std::string& relative) {
  const std::string path = RequireShared(relative);
  const PcdCloud ours = ReadPcd(path);
  EXPECT_TRUE(ours.organized);
  EXPECT_EQ(ours.width, 640);
  EXPECT_EQ(ours.height, 480);
  ASSERT_TRUE(ours.has_rgb) << path;
  const std::string header = test::ReadBytes(path).substr(0, 200);
  if (header.find("FIELDS x y z rgba") != std::string::npos) {
    ExpectSameAsPcl<pcl::PointXYZRGBA>(path, ours);
  } else {
    ASSERT_NE(header.find("FIELDS x y z rgb"), std::string::npos);
    ExpectSameAsPcl<pcl::PointXYZRGB>(path, ours);
  }
}

TEST(Pcd, RealBinaryCompressedCloudsMatchPcl) {
  for (const char* f : {"test/table_scene_mug_stereo_textured.pcd", "test/five_people.pcd",
                        "test/office1.pcd", "test/milk_cartoon_all_small_clorox.pcd"})
    ExpectRealPcdMatchesPcl(std::string("pcl-testdata/") + f);
  for (const char* ts : test::kGrabberStamps)
    ExpectRealPcdMatchesPcl(std::string("pcl-testdata/test/grabber_sequences/pcd/frame_") + ts + ".pcd");
}

TEST(Pcd, RealCloudFactsFromSourceMd) {
  // table_scene_mug: 68.1 % finite z in 0.690-2.593 m, VIEWPOINT 0 0 0 0 1 0 0 (180 deg about x).
  const PcdCloud c = ReadPcd(RequireShared("pcl-testdata/test/table_scene_mug_stereo_textured.pcd"));
  size_t finite = 0;
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : c.points) {
    if (!std::isfinite(p.z())) continue;
    ++finite;
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  EXPECT_NEAR(double(finite) / c.size(), 0.681, 0.001);
  EXPECT_NEAR(lo, 0.690, 0.001);
  EXPECT_NEAR(hi, 2.593, 0.001);
  EXPECT_NEAR(std::abs(c.viewpoint_orientation.x()), 1.0, 1e-12);
  const DepthImage d = PcdDepth(c);
  EXPECT_EQ(d.width, 640);
  size_t valid = 0;
  for (float z : d.data) valid += !std::isnan(z);
  EXPECT_EQ(valid, finite);
}

// Small random clouds (NaN holes, extra fields, padding) written by PCL in each encoding.
TEST(Pcd, PclWrittenCloudsInAllEncodings) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 10);
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud(7, 5);
  for (auto& p : cloud) {
    p.x = static_cast<float>(rng.Uniform(-2, 2));
    p.y = static_cast<float>(rng.Uniform(-2, 2));
    p.z = static_cast<float>(rng.Uniform(0.3, 8));
    p.r = static_cast<uint8_t>(rng.Below(256));
    p.g = static_cast<uint8_t>(rng.Below(256));
    p.b = static_cast<uint8_t>(rng.Below(256));
    p.a = 255;
    p.normal_x = static_cast<float>(rng.Normal());
    p.curvature = static_cast<float>(rng.Uniform());
    if (rng.Below(5) == 0) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  }
  cloud.sensor_origin_ = Eigen::Vector4f(0.5f, -1.0f, 2.0f, 0.0f);
  cloud.sensor_orientation_ = Eigen::Quaternionf(0.5f, 0.5f, 0.5f, 0.5f);
  const std::string dir = test::ScratchDir("pcd_pcl_written");
  const std::string ascii = dir + "/ascii.pcd", binary = dir + "/binary.pcd",
                    compressed = dir + "/compressed.pcd";
  ASSERT_EQ(pcl::io::savePCDFileASCII(ascii, cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(binary, cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(compressed, cloud), 0);
  for (const std::string& path : {ascii, binary, compressed}) {
    SCOPED_TRACE(path + " seed " + std::to_string(seed));
    const PcdCloud ours = ReadPcd(path);
    EXPECT_TRUE(ours.has_rgb);
    ExpectSameAsPcl<pcl::PointXYZRGBNormal>(path, ours);
    EXPECT_TRUE(ours.viewpoint_origin.isApprox(Eigen::Vector3d(0.5, -1, 2)));
    EXPECT_NEAR(ours.viewpoint_orientation.w(), 0.5, 1e-9);
  }
  // Binary encodings are exact copies of what was written.
  for (const std::string& path : {binary, compressed}) {
    const PcdCloud ours = ReadPcd(path);
    for (size_t i = 0; i < cloud.size(); ++i) {
      ASSERT_TRUE(SameFloat(ours.points[i].x(), cloud[i].x)) << path << " " << i;
      ASSERT_TRUE(SameFloat(ours.points[i].z(), cloud[i].z)) << path << " " << i;
      ASSERT_EQ(ours.rgb[i], (Rgb8{cloud[i].r, cloud[i].g, cloud[i].b})) << path;
    }
  }
}

TEST(Pcd, HandMadeAsciiWithDoublesOldStyleRgbAndExtraFields) {
  // rgb as the float whose bits are 0x00ff8000 (old PCL ascii files), x y z as float64.
  uint32_t packed = 0x00ff8000;
  float as_float;
  std::memcpy(&as_float, &packed, 4);
  char rgb_text[64];
  std::snprintf(rgb_text, sizeof(rgb_text), "%.9g", static_cast<double>(as_float));
  const std::string text = std::string(
      "# hand made\nVERSION .7\nFIELDS intensity x y z rgb h\nSIZE 1 8 8 8 4 4\nTYPE U F F F F F\n"
      "COUNT 1 1 1 1 1 3\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n") +
      "7 0.25 -0.5 1.5 " + rgb_text + " 1 2 3\n"
      "\n"
      "8 nan nan nan 0 0 0 0\r\n"
      "9 1e-3 2E2 -0 4294967295 0 0 0";
  const PcdCloud c = DecodePcd(U8(text), text.size(), "h.pcd");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_FALSE(c.organized);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(0.25f, -0.5f, 1.5f));
  EXPECT_EQ(c.rgb[0], (Rgb8{255, 128, 0}));
  EXPECT_TRUE(std::isnan(c.points[1].x()));
  EXPECT_EQ(c.points[2], Eigen::Vector3f(1e-3f, 200.0f, 0.0f));
  EXPECT_EQ(c.rgb[2], (Rgb8{255, 255, 255}));
  const PcdHeader h = ParsePcdHeader(U8(text), text.size(), "h.pcd");
  EXPECT_EQ(h.point_size, 1u + 3 * 8 + 4 + 12);
  EXPECT_EQ(h.fields[5].offset, 29u);
  EXPECT_EQ(h.data_line, 10);
}

TEST(Pcd, EstimatedIntrinsicsRecoverAKnownCamera) {
  // Known answer: back-project a tilted plane with fx 570, fy 560, cx 310.5, cy 245.25.
  PcdCloud c;
  c.width = 64;
  c.height = 48;
  c.organized = true;
  const double fx = 570, fy = 560, cx = 310.5 / 10, cy = 245.25 / 10;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const double z = 1.0 + 0.01 * u + 0.02 * v;
      c.points.emplace_back(float((u - cx) * z / fx), float((v - cy) * z / fy), float(z));
    }
  c.points[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const PcdIntrinsicsFit fit = EstimatePcdIntrinsics(c);
  ASSERT_TRUE(fit.ok) << fit.note;
  EXPECT_NEAR(fit.intrinsics.fx, fx, 1e-2);
  EXPECT_NEAR(fit.intrinsics.fy, fy, 1e-2);
  EXPECT_NEAR(fit.intrinsics.cx, cx, 1e-3);
  EXPECT_NEAR(fit.intrinsics.cy, cy, 1e-3);
  EXPECT_EQ(fit.points_used, size_t(64 * 48 - 1));
  EXPECT_LT(fit.rms_px, 1e-3);
  // Too few points, and a cloud that is not a pinhole image.
  PcdCloud few = c;
  for (size_t i = 10; i < few.points.size(); ++i) few.points[i].z() = -1;
  EXPECT_FALSE(EstimatePcdIntrinsics(few).ok);
  PcdCloud flipped = c;
  for (auto& p : flipped.points) p.x() = -p.x();
  const PcdIntrinsicsFit bad = EstimatePcdIntrinsics(flipped);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.note.find("not a pinhole"), std::string::npos) << bad.note;
}

std::string Header(const std::string& data, const std::string& fields = "x y z",
                   const std::string& size = "4 4 4", const std::string& type = "F F F",
                   int w = 2, int h = 1, const std::string& extra = "") {
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nWIDTH " +
         std::to_string(w) + "\nHEIGHT " + std::to_string(h) + "\n" + extra + "POINTS " +
         std::to_string(int64_t(w) * h) + "\nDATA " + data + "\n";
}

TEST(Pcd, BadHeadersAndBodiesNameFileLineAndField) {
  auto decode = [](const std::string& f) { (void)DecodePcd(U8(f), f.size(), "bad.pcd"); };
  EXPECT_ERROR_NAMES(decode("VERSION 0.7\nFIELDS x y z\n"), "bad.pcd", "no DATA line");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4")), "bad.pcd:3: SIZE",
                     "expected 3 values (one per field), got 2");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 3")), "bad.pcd:3: SIZE",
                     "expected 1, 2, 4 or 8 bytes");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 4", "F F X")), "bad.pcd:4: TYPE",
                     "expected F, U or I");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 2", "F F F")), "bad.pcd:3: SIZE",
                     "SIZE 4 or 8");
  EXPECT_ERROR_NAMES(decode(Header("binary_lzma")), "bad.pcd:8: DATA",
                     "expected ascii, binary or binary_compressed");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y", "4 4", "F F")), "bad.pcd:2: FIELDS",
                     "missing field z");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 4", "F F U")), "bad.pcd:4: z",
                     "expected a float field");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 4", "F F F", 2, 1, "COUNT 1 2 1\n")),
                     "bad.pcd:7: y", "expected a float field (TYPE F, COUNT 1)");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z rgb", "4 4 4 2", "F F F U")),
                     "bad.pcd:3: rgb", "expected SIZE 4 and COUNT 1 (packed colour)");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 4", "F F F", 2, 1, "FOO 1\n")),
                     "bad.pcd:7", "unknown PCD header line 'FOO 1'");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 4", "F F F", 2, 1, "VIEWPOINT 0 0\n")),
                     "bad.pcd:7: VIEWPOINT", "expected 7 values");
  std::string points = Header("ascii");
  points.replace(points.find("POINTS 2"), 8, "POINTS 3");
  EXPECT_ERROR_NAMES(decode(points), "bad.pcd", "3 points, but WIDTH x HEIGHT = 2 x 1");
  EXPECT_ERROR_NAMES(decode("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -2\nDATA ascii\n"),
                     "bad.pcd:4: WIDTH", "expected an integer");
  // Bodies.
  EXPECT_ERROR_NAMES(decode(Header("ascii") + "1 2 3\n4 5\n"), "bad.pcd:10: DATA",
                     "expected 3 values, got 2");
  EXPECT_ERROR_NAMES(decode(Header("ascii") + "1 2 3\n4 five 6\n"), "bad.pcd:10: y",
                     "expected a number, got 'five'");
  EXPECT_ERROR_NAMES(decode(Header("ascii") + "1 2 3\n"), "bad.pcd", "truncated ascii data");
  EXPECT_ERROR_NAMES(decode(Header("ascii") + "1 2 3\n4 5 6\n7 8 9\n"), "bad.pcd:11",
                     "more point lines than POINTS");
  EXPECT_ERROR_NAMES(decode(Header("binary") + std::string(23, '\0')), "bad.pcd",
                     "truncated binary point data: 23 bytes");
  const std::string raw(24, '\1');
  const std::string stream = test::LiteralLzf(raw);
  const std::string good = Header("binary_compressed") + test::U32Le(uint32_t(stream.size())) +
                           test::U32Le(24) + stream;
  EXPECT_NO_THROW(decode(good));
  EXPECT_ERROR_NAMES(decode(good.substr(0, good.size() - 3)), "bad.pcd", "truncated");
  EXPECT_ERROR_NAMES(decode(Header("binary_compressed") + "\1\0"), "bad.pcd", "needs 8 size bytes");
  EXPECT_ERROR_NAMES(decode(Header("binary_compressed") + test::U32Le(uint32_t(stream.size())) +
                            test::U32Le(28) + stream),
                     "bad.pcd", "size mismatch: uncompressed size 28");
  std::string corrupt = good;
  corrupt[Header("binary_compressed").size() + 8] = '\x20';  // A reference before the start.
  EXPECT_ERROR_NAMES(decode(corrupt), "bad.pcd", "corrupt compressed data");
  // A huge WIDTH x HEIGHT with no data behind it: an error, not a huge allocation.
  EXPECT_ERROR_NAMES(decode(Header("binary", "x y z", "4 4 4", "F F F", 65536, 32768)), "bad.pcd",
                     "truncated binary point data");
  EXPECT_ERROR_NAMES(decode(Header("binary_compressed", "x y z", "4 4 4", "F F F", 65536, 32768) +
                            test::U32Le(3) + test::U32Le(0xffffff00u) + "abc"),
                     "bad.pcd", "size mismatch");
  EXPECT_ERROR_NAMES(decode(Header("ascii", "x y z", "4 4 4", "F F F", 65536, 32768) + "1 2 3\n"),
                     "bad.pcd", "truncated ascii data");
  EXPECT_ERROR_NAMES((void)ReadPcd("/nonexistent/dir/x.pcd"), "/nonexistent/dir/x.pcd", "");
}

}  // namespace
}  // namespace trailpatch
