// trailpatch's own recording format (README "Recording format"):
//   DIR/recording.json  format "trailpatch-recording", format_version 1, sensor, intrinsics,
//                       depth_scale_m, cam_from_imu_wxyz, imu_time_offset_s, frames_file,
//                       imu_file (optional), source (free object: who wrote it, from what)
//   DIR/frames.csv      index,timestamp_s,depth,rgb   (paths relative to DIR; rgb may be empty)
//   DIR/depth/NNNNNN.png  16-bit depth, metres = value * depth_scale_m, 0 = invalid
//   DIR/rgb/NNNNNN.png    8-bit RGB (optional)
//   DIR/imu.csv         timestamp_s,qw,qx,qy,qz,ax,ay,az  (orientation world_from_imu, world z up;
//                       accelerometer specific force [m/s^2]; either group may be empty)
#pragma once

#include <Eigen/Geometry>
#include <mutex>
#include <string>
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/imu.h"
#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

constexpr int kCanonicalFormatVersion = 1;

struct CanonicalRecordingMeta {
  std::string sensor = "unknown";
  Intrinsics intrinsics;
  double depth_scale_m = 0.001;  // Metres per depth PNG unit.
  Eigen::Quaterniond cam_from_imu = Eigen::Quaterniond::Identity();
  double imu_time_offset_s = 0.0;  // IMU time = depth time + offset.
  Json source = Json::object();    // Provenance (tool, input path, synth parameters, ...).
};

// Writes a canonical recording. WriteFrame() may be called from several threads for distinct
// indices; Finish() writes frames.csv, imu.csv and, last, recording.json (so a directory with a
// recording.json is always complete).
class CanonicalWriter {
 public:
  CanonicalWriter(std::string dir, CanonicalRecordingMeta meta);

  void WriteFrame(size_t index, double timestamp_s, const RawDepthImage& depth,
                  const RgbImage* rgb);
  void Finish(const std::vector<ImuSample>& imu);

  // Metres -> raw units (rounded; NaN, <= 0 and out-of-range -> 0).
  static RawDepthImage Quantize(const DepthImage& depth_m, double depth_scale_m);
  const std::string& dir() const { return dir_; }
  // Provenance written into recording.json by Finish() (may be extended until then).
  Json& mutable_source() { return meta_.source; }

 private:
  struct Row {
    bool written = false;
    double t = 0;
    bool rgb = false;
  };
  std::string dir_;
  CanonicalRecordingMeta meta_;
  std::mutex mutex_;
  std::vector<Row> rows_;
};

// "sha256:..." over recording.json, frames.csv and imu.csv (when present) of a canonical recording:
// identifies the recording an annotation or a report was made on. Throws Error when unreadable.
std::string RecordingContentHash(const std::string& dir);

}  // namespace trailpatch
