// One frame of a recording: depth (+ optional RGB), time, intrinsics and gravity.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch {

// Where a frame's gravity came from. Every output that uses gravity records this.
enum class GravitySource {
  kNone,            // Unknown: no IMU sample close enough, or no estimate possible.
  kImuOrientation,  // Absolute orientation quaternions (the paper's UM6 Kalman filter), slerped.
  kAccelerometer,   // Accelerometer specific force, assumed static (-a / |a|).
  kGroundPlane,     // Estimated from the dominant plane of the depth (no IMU): not a measurement.
  kImuFilter,       // trailpatch's attitude filter of gyro + accelerometer (attitude_filter.h).
};
const char* ToString(GravitySource s);
// Throws Error naming `field` for an unknown name.
GravitySource GravitySourceFromString(const std::string& s, const std::string& file,
                                      const std::string& field);

struct Frame {
  size_t index = 0;          // 0-based position in the recording.
  double timestamp_s = 0.0;  // Depth timestamp [s].
  Intrinsics intrinsics;
  DepthImage depth_m;        // Metres, NaN where invalid.
  RawDepthImage depth_raw;   // The sensor's integers when the source has them (lossless convert).
  double depth_scale_m = 0;  // Metres per raw unit; 0 when depth_raw is empty.
  RgbImage rgb;              // Empty when the recording has no colour.
  // Unit vector, camera optical frame, pointing down (towards the ground). NaN when unknown.
  Eigen::Vector3d gravity_in_cam = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  GravitySource gravity_source = GravitySource::kNone;
  std::string gravity_note;  // Why gravity is missing, or what the estimate used.
  std::string depth_file;    // For messages.
  std::string rgb_file;

  bool has_gravity() const { return gravity_source != GravitySource::kNone; }
};

}  // namespace trailpatch
