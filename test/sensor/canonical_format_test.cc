#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_util.h"
#include "trailpatch/codec/image_codec.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

struct Written {
  std::string dir;
  std::vector<RawDepthImage> depth;
  std::vector<RgbImage> rgb;
};

// A small 64x48 recording with an IMU whose orientation says "pitched 45 deg down".
Written WriteSmall(const std::string& name, int frames = 4) {
  Written w;
  w.dir = test::ScratchDir(name);
  CanonicalRecordingMeta meta;
  meta.sensor = "unit-test";
  meta.intrinsics.width = 64;
  meta.intrinsics.height = 48;
  meta.intrinsics.cx = 32;
  meta.intrinsics.cy = 24;
  meta.depth_scale_m = 0.001;
  meta.cam_from_imu = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  meta.imu_time_offset_s = 0.01;
  CanonicalWriter writer(w.dir, meta);
  Rng rng(3);
  for (int i = 0; i < frames; ++i) {
    RawDepthImage d(64, 48);
    RgbImage c(64, 48);
    for (size_t p = 0; p < d.size(); ++p) {
      d.data[p] = rng.Uniform() < 0.1 ? 0 : static_cast<uint16_t>(500 + rng.Below(3000));
      c.data[p] = Rgb8{uint8_t(rng.Below(256)), uint8_t(rng.Below(256)), uint8_t(rng.Below(256))};
    }
    writer.WriteFrame(i, 100.0 + i / 30.0, d, &c);
    w.depth.push_back(d);
    w.rgb.push_back(c);
  }
  // world_from_cam: pitched 45 deg down, looking along world +x.
  const Eigen::Matrix3d level = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()) * level);
  std::vector<ImuSample> imu;
  for (int k = 0; k < 40; ++k) {
    ImuSample s;
    s.t_s = 100.0 + k * 0.01;
    s.has_orientation = true;
    s.world_from_imu = world_from_cam * meta.cam_from_imu;
    s.has_accel = true;
    s.accel_mps2 = meta.cam_from_imu.conjugate() * Eigen::Vector3d(0, -6.94, -6.94);
    imu.push_back(s);
  }
  writer.Finish(imu);
  return w;
}

using test::ErrorOf;

TEST(CanonicalFormat, RoundTripIsLossless) {
  const Written w = WriteSmall("canonical_roundtrip");
  const auto rec = OpenRecording(w.dir);
  EXPECT_EQ(rec->format(), "trailpatch");
  EXPECT_EQ(rec->sensor(), "unit-test");
  ASSERT_EQ(rec->size(), 4u);
  EXPECT_NEAR(rec->frame_rate_hz(), 30.0, 1e-6);
  EXPECT_EQ(rec->imu().size(), 40u);
  for (size_t i = 0; i < rec->size(); ++i) {
    const Frame f = rec->Read(i);
    EXPECT_DOUBLE_EQ(f.timestamp_s, 100.0 + i / 30.0);
    ASSERT_EQ(f.depth_raw.data, w.depth[i].data);
    ASSERT_EQ(f.rgb.data.size(), w.rgb[i].data.size());
    EXPECT_TRUE(f.rgb.data == w.rgb[i].data);
    for (size_t p = 0; p < f.depth_m.size(); ++p) {
      if (w.depth[i].data[p] == 0)
        ASSERT_TRUE(std::isnan(f.depth_m.data[p]));
      else
        ASSERT_NEAR(f.depth_m.data[p], w.depth[i].data[p] * 0.001, 1e-6);
    }
    EXPECT_EQ(f.gravity_source, GravitySource::kImuOrientation);
    EXPECT_NEAR(f.gravity_in_cam.x(), 0.0, 1e-9);
    EXPECT_NEAR(f.gravity_in_cam.y(), std::sqrt(0.5), 1e-9);
    EXPECT_NEAR(f.gravity_in_cam.z(), std::sqrt(0.5), 1e-9);
  }
  // The content hash identifies the recording and is stable.
  EXPECT_EQ(RecordingContentHash(w.dir), RecordingContentHash(w.dir));
  const Written other = WriteSmall("canonical_roundtrip_other", 3);
  EXPECT_NE(RecordingContentHash(w.dir), RecordingContentHash(other.dir));
}

TEST(CanonicalFormat, BadMetadataNamesTheField) {
  const Written w = WriteSmall("canonical_badmeta", 2);
  const std::string meta = w.dir + "/recording.json";
  std::string text = ReadFileToString(meta);
  const auto pos = text.find("\"fx\": 525");
  ASSERT_NE(pos, std::string::npos) << text;
  text.replace(pos, text.find(',', pos) - pos, "\"fx\": \"x\"");
  WriteFileAtomic(meta, text);
  EXPECT_EQ(ErrorOf([&] { OpenRecording(w.dir); }),
            meta + ": intrinsics.fx: expected a number, got string");
}

TEST(CanonicalFormat, BadFramesCsvNamesTheLine) {
  const Written w = WriteSmall("canonical_badcsv", 3);
  WriteFileAtomic(w.dir + "/frames.csv",
                  "index,timestamp_s,depth,rgb\n0,1.0,depth/000000.png,\n1,0.5,depth/000001.png,\n");
  const std::string msg = ErrorOf([&] { OpenRecording(w.dir); });
  EXPECT_NE(msg.find("frames.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("increase strictly"), std::string::npos) << msg;
  WriteFileAtomic(w.dir + "/frames.csv", "index,timestamp_s,depth,rgb\n0,abc,depth/000000.png,\n");
  EXPECT_EQ(ErrorOf([&] { OpenRecording(w.dir); }),
            w.dir + "/frames.csv:2: timestamp_s: expected a number, got 'abc'");
}

TEST(CanonicalFormat, BadFrameIsReportedAndTheRestStillReads) {
  const Written w = WriteSmall("canonical_badframe", 4);
  std::filesystem::remove(w.dir + "/depth/000001.png");
  { std::ofstream(w.dir + "/depth/000002.png") << "not a png"; }
  WriteDepth16Png(w.dir + "/depth/000003.png", RawDepthImage(10, 10, 1000));  // Wrong size.
  const auto rec = OpenRecording(w.dir);
  EXPECT_TRUE(rec->TryRead(0).ok);
  const FrameReadResult r1 = rec->TryRead(1), r2 = rec->TryRead(2), r3 = rec->TryRead(3);
  EXPECT_FALSE(r1.ok);
  EXPECT_NE(r1.error.find("000001.png"), std::string::npos) << r1.error;
  EXPECT_FALSE(r2.ok);
  EXPECT_NE(r2.error.find("000002.png: cannot decode image"), std::string::npos) << r2.error;
  EXPECT_FALSE(r3.ok);
  EXPECT_NE(r3.error.find("000003.png: image is 10x10, expected 64x48"), std::string::npos) << r3.error;
}

TEST(CanonicalFormat, ImuCsvErrorsNameLineAndField) {
  const Written w = WriteSmall("canonical_badimu", 2);
  WriteFileAtomic(w.dir + "/imu.csv", "timestamp_s,qw,qx,qy,qz,ax,ay,az\n0.1,1,0,0,,,,\n");
  EXPECT_EQ(ErrorOf([&] { OpenRecording(w.dir); }),
            w.dir + "/imu.csv:2: qw,qx,qy,qz: give all four quaternion values or none");
  WriteFileAtomic(w.dir + "/imu.csv", "timestamp_s,qw,qx,qy,qz,ax,ay,az\n0.1,nan,0,0,1,,,\n");
  const std::string msg = ErrorOf([&] { OpenRecording(w.dir); });
  EXPECT_NE(msg.find("imu.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("qw: expected a finite number, got 'nan'"), std::string::npos) << msg;
}

TEST(CanonicalFormat, WriterRefusesHolesAndWrongSizes) {
  const std::string dir = test::ScratchDir("canonical_holes");
  CanonicalRecordingMeta meta;
  meta.intrinsics.width = 8;
  meta.intrinsics.height = 6;
  CanonicalWriter w(dir, meta);
  EXPECT_THROW(w.WriteFrame(0, 0.0, RawDepthImage(9, 6), nullptr), Error);
  w.WriteFrame(1, 0.1, RawDepthImage(8, 6, 1), nullptr);
  EXPECT_THROW(w.Finish({}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/recording.json"));
}

TEST(CanonicalFormat, QuantizeRoundsAndInvalidates) {
  DepthImage d(4, 1);
  d.data = {1.2344f, NAN, -1.0f, 70.0f};
  const RawDepthImage r = CanonicalWriter::Quantize(d, 0.001);
  EXPECT_EQ(r.data, (std::vector<uint16_t>{1234, 0, 0, 0}));
}

}  // namespace
}  // namespace trailpatch
