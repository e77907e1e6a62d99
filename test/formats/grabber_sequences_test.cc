// The same 3 real Kinect frames stored by PCL's ImageGrabber as PCLZF, TIFF and organized PCD
// (pcl-testdata/test/grabber_sequences): our three readers must agree with each other to the
// millimetre, and with PCL's own LZF image readers.
#include <gtest/gtest.h>
#include <pcl/io/lzf_image_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "formats_test_util.h"
#include "trailpatch/codec/image_codec.h"
#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/sensor/pcd.h"
#include "trailpatch/sensor/pclzf.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/parallel.h"

namespace trailpatch {
namespace {

using test::GrabberDir;
using test::kGrabberStamps;

std::string Pclzf(int i, const char* kind) {
  return GrabberDir("pclzf") + "/frame_" + kGrabberStamps[i] + "_" + kind + ".pclzf";
}
std::string Tiff(int i, const char* kind) {
  return GrabberDir("tiff") + "/frame_" + kGrabberStamps[i] + "_" + kind + ".tiff";
}
std::string Pcd(int i) { return GrabberDir("pcd") + "/frame_" + kGrabberStamps[i] + ".pcd"; }
std::string Xml(int i) { return GrabberDir("pclzf") + "/frame_" + kGrabberStamps[i] + ".xml"; }

TEST(GrabberSequences, PclzfDepthEqualsTiffDepthExactly) {
  for (int i = 0; i < 3; ++i) {
    const RawDepthImage a = ReadPclzfDepth(Pclzf(i, "depth"));
    const RawDepthImage b = ReadDepth16(Tiff(i, "depth"));
    ASSERT_EQ(a.width, 640);
    ASSERT_EQ(a.height, 480);
    ASSERT_EQ(b.width, 640);
    ASSERT_EQ(b.height, 480);
    EXPECT_TRUE(a.data == b.data) << "frame " << i;
    // What SOURCE.md measured independently (numpy): 666-1731 mm, 88.3-88.4 % valid.
    uint16_t lo = 65535, hi = 0;
    size_t valid = 0;
    for (uint16_t v : a.data) {
      if (v == 0) continue;
      ++valid;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_GE(lo, 666);
    EXPECT_LE(hi, 1731);
    const double frac = double(valid) / a.size();
    EXPECT_GT(frac, 0.8825) << i;
    EXPECT_LT(frac, 0.8845) << i;
  }
}

TEST(GrabberSequences, PlanarRgb24MatchesTiffAndPcdColours) {
  for (int i = 0; i < 3; ++i) {
    const RgbImage a = ReadPclzfRgb(Pclzf(i, "rgb"));
    const RgbImage b = ReadRgb8(Tiff(i, "rgb"));
    const PcdCloud c = ReadPcd(Pcd(i));
    ASSERT_EQ(a.width, 640);
    ASSERT_EQ(a.height, 480);
    ASSERT_EQ(b.size(), a.size());
    ASSERT_TRUE(c.has_rgb);
    ASSERT_EQ(c.rgb.size(), a.size());
    size_t diff_tiff = 0, diff_pcd = 0;
    for (size_t k = 0; k < a.size(); ++k) {
      diff_tiff += !(a.data[k] == b.data[k]);
      diff_pcd += !(a.data[k] == c.rgb[k]);
    }
    EXPECT_EQ(diff_tiff, 0u) << "frame " << i;
    EXPECT_EQ(diff_pcd, 0u) << "frame " << i;
  }
}

TEST(GrabberSequences, CalibrationXml) {
  for (int i = 0; i < 3; ++i) {
    const PclzfCalibration c = ReadPclzfCalibration(Xml(i));
    EXPECT_EQ(c.depth.focal_length_x, 525.0);
    EXPECT_EQ(c.depth.focal_length_y, 525.0);
    EXPECT_EQ(c.depth.principal_point_x, 320.0);
    EXPECT_EQ(c.depth.principal_point_y, 240.0);
    EXPECT_EQ(c.z_multiplication_factor, 0.001);
    EXPECT_TRUE(c.has_rgb);
    EXPECT_EQ(c.rgb.focal_length_x, 525.0);
    EXPECT_EQ(c.rgb.principal_point_y, 240.0);
  }
}

TEST(GrabberSequences, PcdZAndXYMatchBackProjectedPclzf) {
  for (int i = 0; i < 3; ++i) {
    const RawDepthImage raw = ReadPclzfDepth(Pclzf(i, "depth"));
    const PclzfCalibration cal = ReadPclzfCalibration(Xml(i));
    const Intrinsics k = cal.DepthIntrinsics(raw.width, raw.height);
    const OrganizedCloud ours = BackProject(RawToMetres(raw, cal.z_multiplication_factor), k);
    const PcdCloud pcd = ReadPcd(Pcd(i));
    ASSERT_TRUE(pcd.organized);
    ASSERT_EQ(pcd.width, 640);
    ASSERT_EQ(pcd.height, 480);
    double max_dz = 0, max_dxy = 0;
    size_t mask_mismatch = 0;
    for (size_t p = 0; p < raw.size(); ++p) {
      const bool valid = raw.data[p] != 0;
      const Eigen::Vector3f& q = pcd.points[p];
      if (valid != std::isfinite(q.z())) {
        ++mask_mismatch;
        continue;
      }
      if (!valid) continue;
      max_dz = std::max(max_dz, std::abs(double(q.z()) - raw.data[p] * 0.001));
      max_dxy = std::max(max_dxy, double((ours.points[p] - q).head<2>().cwiseAbs().maxCoeff()));
    }
    EXPECT_EQ(mask_mismatch, 0u) << "frame " << i;
    EXPECT_LT(max_dz, 1e-6) << "frame " << i;
    EXPECT_LT(max_dxy, 1e-6) << "frame " << i;
    // The least-squares intrinsics of the PCD points are the XML's.
    const PcdIntrinsicsFit fit = EstimatePcdIntrinsics(pcd);
    ASSERT_TRUE(fit.ok) << fit.note;
    EXPECT_NEAR(fit.intrinsics.fx, 525.0, 1e-3);
    EXPECT_NEAR(fit.intrinsics.fy, 525.0, 1e-3);
    EXPECT_NEAR(fit.intrinsics.cx, 320.0, 1e-3);
    EXPECT_NEAR(fit.intrinsics.cy, 240.0, 1e-3);
    EXPECT_LT(fit.rms_px, 1e-3);
    EXPECT_GT(fit.points_used, 250000u);
  }
}

TEST(GrabberSequences, ThreeRecordingsAgree) {
  const auto pclzf = OpenPclzfRecording(GrabberDir("pclzf"), {});
  const auto tiff = OpenTiffRecording(GrabberDir("tiff"), {});
  const auto pcd = OpenPcdRecording(GrabberDir("pcd"), {});
  EXPECT_EQ(pclzf->format(), "pclzf");
  EXPECT_EQ(tiff->format(), "tiff");
  EXPECT_EQ(pcd->format(), "pcd");
  ASSERT_EQ(pclzf->size(), 3u);
  ASSERT_EQ(tiff->size(), 3u);
  ASSERT_EQ(pcd->size(), 3u);
  // frame_20121214T142255.814212 is 2012-12-14 14:22:55.814212 UTC.
  EXPECT_NEAR(pclzf->entry(0).timestamp_s, 1355494975.814212, 1e-6);
  EXPECT_NEAR(pclzf->entry(2).timestamp_s - pclzf->entry(0).timestamp_s, 0.518183, 1e-6);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(pclzf->entry(i).timestamp_s, tiff->entry(i).timestamp_s);
    EXPECT_EQ(pclzf->entry(i).timestamp_s, pcd->entry(i).timestamp_s);
  }
  for (const Recording* r : {pclzf.get(), tiff.get()}) {
    const Intrinsics& k = r->intrinsics();
    EXPECT_EQ(k.width, 640);
    EXPECT_EQ(k.height, 480);
    EXPECT_EQ(k.fx, 525.0);
    EXPECT_EQ(k.fy, 525.0);
    EXPECT_EQ(k.cx, 320.0);
    EXPECT_EQ(k.cy, 240.0);
    EXPECT_EQ(r->depth_scale_m(), 0.001);
  }
  EXPECT_NEAR(pcd->intrinsics().fx, 525.0, 1e-3);
  EXPECT_NEAR(pcd->intrinsics().fy, 525.0, 1e-3);
  EXPECT_NEAR(pcd->intrinsics().cx, 320.0, 1e-3);
  EXPECT_NEAR(pcd->intrinsics().cy, 240.0, 1e-3);
  EXPECT_EQ(pcd->depth_scale_m(), 0.0);

  for (size_t i = 0; i < 3; ++i) {
    const Frame a = pclzf->Read(i);
    const Frame b = tiff->Read(i);
    const Frame c = pcd->Read(i);
    ASSERT_EQ(a.depth_m.size(), 640u * 480u);
    EXPECT_TRUE(a.depth_raw.data == b.depth_raw.data);
    EXPECT_EQ(a.depth_scale_m, 0.001);
    EXPECT_EQ(b.depth_scale_m, 0.001);
    EXPECT_TRUE(c.depth_raw.empty());
    EXPECT_EQ(a.rgb.size(), a.depth_m.size());
    EXPECT_TRUE(a.rgb.data == b.rgb.data);
    EXPECT_TRUE(a.rgb.data == c.rgb.data);
    EXPECT_EQ(a.depth_file, pclzf->entry(i).depth_file);
    EXPECT_EQ(b.rgb_file, tiff->entry(i).rgb_file);
    size_t mismatch = 0;
    for (size_t p = 0; p < a.depth_m.size(); ++p) {
      const float za = a.depth_m.data[p], zb = b.depth_m.data[p], zc = c.depth_m.data[p];
      if (std::isnan(za) != std::isnan(zb) || std::isnan(za) != std::isnan(zc)) {
        ++mismatch;
        continue;
      }
      if (std::isnan(za)) continue;
      if (za != zb || std::abs(za - zc) > 1e-6f) ++mismatch;
    }
    EXPECT_EQ(mismatch, 0u) << "frame " << i;
  }
}

// PCL's LZFDepth16ImageReader / LZFRGB24ImageReader as the oracle for the PCLZF decoder.
TEST(GrabberSequences, PclLzfImageReadersAgree) {
  for (int i = 0; i < 3; ++i) {
    pcl::io::LZFDepth16ImageReader depth_reader;
    ASSERT_TRUE(depth_reader.readParameters(Xml(i)));
    pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
    ASSERT_TRUE(depth_reader.read(Pclzf(i, "depth"), pcl_cloud));
    ASSERT_EQ(pcl_cloud.width, 640u);
    ASSERT_EQ(pcl_cloud.height, 480u);

    const RawDepthImage raw = ReadPclzfDepth(Pclzf(i, "depth"));
    const PclzfCalibration cal = ReadPclzfCalibration(Xml(i));
    const OrganizedCloud ours = BackProject(RawToMetres(raw, cal.z_multiplication_factor),
                                            cal.DepthIntrinsics(640, 480));
    size_t bad = 0;
    for (size_t p = 0; p < ours.points.size(); ++p) {
      const Eigen::Vector3f q = pcl_cloud[p].getVector3fMap();
      const Eigen::Vector3f& o = ours.points[p];
      if (std::isnan(q.z()) != std::isnan(o.z())) {
        ++bad;
        continue;
      }
      if (!std::isnan(q.z()) && (o - q).cwiseAbs().maxCoeff() > 1e-6f) ++bad;
    }
    EXPECT_EQ(bad, 0u) << "frame " << i;

    pcl::io::LZFRGB24ImageReader rgb_reader;
    pcl::PointCloud<pcl::PointXYZRGBA> pcl_rgb;
    ASSERT_TRUE(rgb_reader.read(Pclzf(i, "rgb"), pcl_rgb));
    const RgbImage rgb = ReadPclzfRgb(Pclzf(i, "rgb"));
    ASSERT_EQ(pcl_rgb.size(), rgb.size());
    size_t diff = 0;
    for (size_t p = 0; p < rgb.size(); ++p)
      diff += !(rgb.data[p] == Rgb8{pcl_rgb[p].r, pcl_rgb[p].g, pcl_rgb[p].b});
    EXPECT_EQ(diff, 0u) << "frame " << i;
  }
}

// Decode() is const and thread-safe: frames read on 2 threads equal frames read on 1.
TEST(GrabberSequences, ReadingOnThreadsGivesTheSameFrames) {
  for (const std::string sub : {"pclzf", "tiff", "pcd"}) {
    const auto rec = OpenRecording(GrabberDir(sub));
    std::vector<Frame> serial(rec->size()), threaded(rec->size());
    ParallelFor(rec->size(), 1, [&](size_t i) { serial[i] = rec->Read(i); });
    ParallelFor(rec->size(), 2, [&](size_t i) { threaded[i] = rec->Read(i); });
    for (size_t i = 0; i < rec->size(); ++i) {
      EXPECT_EQ(std::memcmp(serial[i].depth_m.data.data(), threaded[i].depth_m.data.data(),
                            serial[i].depth_m.size() * sizeof(float)),
                0)
          << sub << " frame " << i;
      EXPECT_TRUE(serial[i].rgb.data == threaded[i].rgb.data) << sub;
      EXPECT_EQ(serial[i].intrinsics.fx, threaded[i].intrinsics.fx) << sub;
    }
  }
}

// Each frame's frame_<ts>.xml is its calibration (PCLZF and TIFF alike).
TEST(GrabberSequences, PerFrameCalibrationXml) {
  const std::string xml = test::ReadBytes(Xml(0));
  for (const std::string sub : {"pclzf", "tiff"}) {
    const std::string dir = test::CopyGrabberDir(sub, "per_frame_xml_" + sub);
    for (int i = 0; i < 3; ++i) {
      std::string text = xml;
      const std::string fx = "<focal_length_x>" + std::to_string(600 + 10 * i) + "</focal_length_x>";
      const size_t depth = text.find("<depth>");
      const size_t at = text.find("<focal_length_x>", depth);
      text.replace(at, text.find('\n', at) - at, fx);
      std::filesystem::remove(dir + "/frame_" + kGrabberStamps[i] + ".xml");
      test::WriteBytes(dir + "/frame_" + kGrabberStamps[i] + ".xml", text);
    }
    const auto rec = OpenRecording(dir);
    EXPECT_EQ(rec->format(), sub);
    EXPECT_EQ(rec->intrinsics().fx, 600.0) << sub;
    EXPECT_EQ(rec->intrinsics().fy, 525.0) << sub;
    EXPECT_EQ(rec->Read(0).intrinsics.fx, 600.0) << sub;
    EXPECT_EQ(rec->Read(2).intrinsics.fx, 620.0) << sub;
    EXPECT_EQ(rec->Read(2).intrinsics.cx, 320.0) << sub;
  }
}

}  // namespace
}  // namespace trailpatch
