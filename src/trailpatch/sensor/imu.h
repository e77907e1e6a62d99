// IMU streams and how gravity is read from them.
//
// Conventions: `world_from_imu` is the absolute orientation the IMU's filter reports, world z up
// (gravity in world = (0, 0, -1)). The accelerometer reports specific force (at rest it points
// up, away from the ground), in the IMU frame, in m/s^2. `cam_from_imu` rotates IMU-frame vectors
// into the camera optical frame. IMU time = depth time + imu_time_offset_s.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace trailpatch {

struct ImuSample {
  double t_s = 0.0;
  bool has_orientation = false;
  Eigen::Quaterniond world_from_imu = Eigen::Quaterniond::Identity();
  bool has_accel = false;
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
  // Angular velocity of the IMU frame in the IMU frame [rad/s] (ROS bags: sensor_msgs/Imu
  // angular_velocity). Only the attitude filter reads it (attitude_filter.h).
  bool has_gyro = false;
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
};

struct ImuOptions {
  // Largest gap [s] between a frame's (offset) time and the IMU samples used for it. A frame
  // further than this from any sample gets no gravity (reported, never guessed).
  double max_gap_s = 0.05;
  bool Check(std::string* why = nullptr) const;
};

struct GravityEstimate {
  bool ok = false;
  Eigen::Vector3d gravity_in_cam = Eigen::Vector3d::Zero();  // Unit, camera frame.
  bool from_orientation = false;                              // else accelerometer
  bool from_filter = false;  // The orientation is trailpatch's attitude filter's, not the IMU's.
  std::string note;                                           // Why not, when !ok.
};

class ImuStream {
 public:
  ImuStream() = default;
  // Samples must be in strictly increasing time; throws Error naming `source` otherwise, or on a
  // NaN / zero quaternion or accelerometer reading.
  ImuStream(std::vector<ImuSample> samples, const std::string& source);
  // The same, for orientations computed by trailpatch's attitude filter from the gyro and the
  // accelerometer (attitude_filter.h) rather than reported by the IMU: GravityAt says so.
  ImuStream(std::vector<ImuSample> samples, const std::string& source,
            bool orientation_from_filter);

  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  const std::vector<ImuSample>& samples() const { return samples_; }
  bool has_orientation() const { return has_orientation_; }
  bool has_accel() const { return has_accel_; }
  bool has_gyro() const { return has_gyro_; }
  bool orientation_from_filter() const { return orientation_from_filter_; }
  double duration_s() const { return empty() ? 0.0 : samples_.back().t_s - samples_.front().t_s; }
  double rate_hz() const;
  // Gaps longer than `threshold_s` between consecutive samples: (start time, length).
  std::vector<std::pair<double, double>> Gaps(double threshold_s) const;

  // Gravity in the camera frame at IMU time `t_imu_s`: slerp between the orientation samples
  // around it (preferred) or linear interpolation of the accelerometer.
  GravityEstimate GravityAt(double t_imu_s, const Eigen::Quaterniond& cam_from_imu,
                            const ImuOptions& options) const;

 private:
  std::vector<ImuSample> samples_;
  std::vector<size_t> orientation_index_, accel_index_;
  bool has_orientation_ = false, has_accel_ = false, has_gyro_ = false;
  bool orientation_from_filter_ = false;
};

}  // namespace trailpatch
