// The Mahony attitude filter (attitude_filter.h) on known motions; its accuracy while walking is
// measured on bags in test/formats/rosbag_test.cc.
#include <gtest/gtest.h>

#include <cmath>

#include "trailpatch/sensor/attitude_filter.h"

namespace trailpatch {
namespace {

// Specific force of a still IMU whose up direction (IMU frame) is `up`.
ImuSample Still(double t, const Eigen::Vector3d& up, const Eigen::Vector3d& gyro) {
  ImuSample s;
  s.t_s = t;
  s.has_accel = true;
  s.accel_mps2 = 9.81 * up.normalized();
  s.has_gyro = true;
  s.gyro_radps = gyro;
  return s;
}

Eigen::Vector3d UpInImu(const ImuSample& s) {
  return s.world_from_imu.conjugate() * Eigen::Vector3d(0, 0, 1);
}

TEST(AttitudeFilter, StillIsTheAccelerometerAndStartsAtTheFirstAccelSample) {
  std::vector<ImuSample> in;
  ImuSample gyro_only;
  gyro_only.t_s = 0;
  gyro_only.has_gyro = true;
  in.push_back(gyro_only);
  const Eigen::Vector3d up = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  for (int k = 1; k <= 200; ++k) in.push_back(Still(0.01 * k, up, Eigen::Vector3d::Zero()));
  const std::vector<ImuSample> out = MahonyAttitudeFilter(in);
  ASSERT_EQ(out.size(), 200u);
  for (const ImuSample& s : out) {
    ASSERT_TRUE(s.has_orientation);
    EXPECT_LT((UpInImu(s) - up).norm(), 1e-9);
  }
}

TEST(AttitudeFilter, FollowsTheGyroAndRestartsAfterAGap) {
  // Turning at 0.5 rad/s about IMU x for 2 s: up rotates the other way in the IMU frame. The
  // accelerometer agrees, so the estimate stays on the truth.
  std::vector<ImuSample> in;
  const Eigen::Vector3d w(0.5, 0, 0);
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    const Eigen::Vector3d up = Eigen::AngleAxisd(-0.5 * t, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
    in.push_back(Still(t, up, w));
  }
  // After a 1 s gap (nothing recorded) the IMU is upside down and still; a stale gyro held across
  // the gap would have turned the estimate by another 0.5 rad.
  for (int k = 0; k <= 50; ++k) in.push_back(Still(3.0 + 0.01 * k, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()));
  const std::vector<ImuSample> out = MahonyAttitudeFilter(in);
  ASSERT_EQ(out.size(), in.size());
  for (int k = 0; k <= 200; ++k) {
    const Eigen::Vector3d up = in[k].accel_mps2.normalized();
    EXPECT_LT(std::acos(std::min(1.0, UpInImu(out[k]).dot(up))), 1e-3) << "sample " << k;
  }
  for (size_t k = 201; k < out.size(); ++k)
    EXPECT_LT((UpInImu(out[k]) + Eigen::Vector3d::UnitZ()).norm(), 1e-9) << "sample " << k;
}

TEST(AttitudeFilter, WithoutAGyroTheSamplesAreUnchanged) {
  std::vector<ImuSample> in = {Still(0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())};
  in[0].has_gyro = false;
  const std::vector<ImuSample> out = MahonyAttitudeFilter(in);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0].has_orientation);
  AttitudeFilterOptions bad;
  bad.kp = -1;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_EQ(why, "imu_filter.kp must be >= 0 [1/s]");
}

}  // namespace
}  // namespace trailpatch
