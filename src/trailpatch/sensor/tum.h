// TUM RGB-D benchmark files (Sturm et al., IROS 2012): the text lists of a sequence directory
// and its 16-bit depth PNGs. OpenTumRecording() (recording.h) builds a Recording from them; the
// parsers are exposed for tests and fuzzing. Every error names the file and the line.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/imu.h"
#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch {

// One line of rgb.txt / depth.txt: "timestamp filename".
struct TumListEntry {
  long line = 0;           // 1-based line in the list file.
  double timestamp_s = 0;  // [s]
  std::string file;        // As written, relative to the sequence directory.
};
// '#' comments and blank lines are skipped; timestamps must increase strictly.
std::vector<TumListEntry> ParseTumFileList(std::string_view text, const std::string& name);

// accelerometer.txt: "timestamp ax ay az" [s, m/s^2] -> samples with has_accel.
std::vector<ImuSample> ParseTumAccelerometer(std::string_view text, const std::string& name);

// groundtruth.txt: "timestamp tx ty tz qx qy qz qw" (world_from_cam, [s], [m]).
struct TumPose {
  double timestamp_s = 0;
  Eigen::Vector3d world_from_cam_t = Eigen::Vector3d::Zero();               // [m]
  Eigen::Quaterniond world_from_cam_q = Eigen::Quaterniond::Identity();     // Normalized.
};
std::vector<TumPose> ParseTumGroundTruth(std::string_view text, const std::string& name);

// A TUM depth PNG: 16-bit, `depth_factor` units per metre (5000), 0 = invalid.
RawDepthImage ReadTumDepthRaw(const std::string& path, int expected_width = 0,
                              int expected_height = 0);
DepthImage ReadTumDepth(const std::string& path, double depth_factor = 5000.0,
                        int expected_width = 0, int expected_height = 0);

// The published intrinsics of the TUM sensor named in the directory name (freiburg1/2/3),
// else the ROS default 525/525/319.5/239.5; *sensor gets a description.
Intrinsics TumDefaultIntrinsics(const std::string& directory, std::string* sensor = nullptr);

}  // namespace trailpatch
