// The walk (optical frame conventions, pace, height, pitch, gait) and the simulated IMU
// (orientation with the known cam_from_imu and time offset, specific force).
#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "trailpatch/geometry/so3.h"
#include "trailpatch/synth/camera_path.h"

namespace trailpatch {
namespace {

constexpr double kPi = 3.14159265358979323846;

Terrain RollingGround() {
  TerrainOptions o;
  o.kind = "rocks";
  o.x_min_m = -2;
  o.x_max_m = 20;
  return Terrain(GenerateTerrain(o, 4));
}

TEST(CameraPathTest, OpticalFrameAndWalk) {
  const Terrain t = RollingGround();
  const CameraPathOptions o;
  const CameraPath path(t, o, 1);
  double min_pitch = 90, max_pitch = 0, min_h = 10, max_h = -10, max_y = 0;
  for (int i = 0; i <= 300; ++i) {
    const double ts = i / 30.0;
    const Eigen::Isometry3d T = path.WorldFromCam(ts);
    const Eigen::Matrix3d R = T.linear();
    ASSERT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    ASSERT_NEAR(R.determinant(), 1, 1e-12);
    // REP-103 optical: x right (world -y), y down (has a negative world z), z forward (+x, down).
    ASSERT_LT(R.col(0).y(), -0.99);
    ASSERT_LT(R.col(1).z(), -0.6);
    ASSERT_GT(R.col(2).x(), 0.6);
    const double pitch = std::asin(-R.col(2).z()) * 180 / kPi;  // Optical axis below the horizon.
    min_pitch = std::min(min_pitch, pitch);
    max_pitch = std::max(max_pitch, pitch);
    const Eigen::Vector3d p = T.translation();
    ASSERT_NEAR(p.x(), o.speed_mps * ts, 1e-12);
    double ground = 0;
    for (int k = 0; k < 9; ++k) ground += t.BaseHeight(p.x() - 0.4 + 0.1 * k, 0.0) / 9;
    min_h = std::min(min_h, p.z() - ground);
    max_h = std::max(max_h, p.z() - ground);
    max_y = std::max(max_y, std::abs(p.y()));
  }
  // ~45 deg down with a degree or two of wobble; ~1 m above the ground with ~2 cm of bob.
  EXPECT_GT(min_pitch, 45 - 1.5 - 1e-6);
  EXPECT_LT(max_pitch, 45 + 1.5 + 1e-6);
  EXPECT_LT(min_pitch, 44.0);
  EXPECT_GT(max_pitch, 46.0);
  EXPECT_NEAR(min_h, 0.98, 0.002);
  EXPECT_NEAR(max_h, 1.02, 0.002);
  EXPECT_NEAR(max_y, 0.02, 0.002);
  EXPECT_NEAR(path.StepFrequencyHz(), 2.0, 1e-12);
  // Body vs optical axes of the IMU: IMU x = optical z, y = -optical x, z = -optical y.
  const Eigen::Matrix3d cam_from_imu = CameraPath::CamFromImu().toRotationMatrix();
  EXPECT_NEAR((cam_from_imu * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR((cam_from_imu * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  EXPECT_NEAR((cam_from_imu * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
}

TEST(CameraPathTest, AccelerationIsTheSecondDerivative) {
  const Terrain t = RollingGround();
  const CameraPath path(t, CameraPathOptions{}, 3);
  for (double ts : {0.1, 1.37, 4.2}) {
    const double h = 1e-2;
    const Eigen::Vector3d fd = (path.Position(ts + h) - 2 * path.Position(ts) + path.Position(ts - h)) / (h * h);
    EXPECT_NEAR((path.Acceleration(ts) - fd).norm(), 0, 0.02 * (1 + fd.norm()));
  }
  // Bob: z'' amplitude (2 pi f)^2 A = (4 pi)^2 0.02 = 3.2 m/s^2 over a flat ground.
  const Terrain flat;
  const CameraPath level(flat, CameraPathOptions{}, 3);
  double amax = 0;
  for (int i = 0; i < 200; ++i) amax = std::max(amax, std::abs(level.Acceleration(i * 0.005).z()));
  EXPECT_NEAR(amax, std::pow(4 * kPi, 2) * 0.02, 0.05);
}

TEST(ImuSimTest, OrientationIsWorldFromCamTimesCamFromImuAtTheOffsetTime) {
  const Terrain t = RollingGround();
  const CameraPath path(t, CameraPathOptions{}, 3);
  ImuSimOptions o;
  o.orientation_noise_deg = 0;
  o.accel_noise_mps2 = 0;
  const double last = 299 / 30.0;
  const std::vector<ImuSample> imu = SimulateImu(path, o, last, 3);
  ASSERT_FALSE(imu.empty());
  EXPECT_LE(imu.front().t_s, o.time_offset_s);
  EXPECT_GE(imu.back().t_s, last + o.time_offset_s);
  const Eigen::Matrix3d cam_from_imu = CameraPath::CamFromImu().toRotationMatrix();
  for (size_t k = 0; k < imu.size(); ++k) {
    const ImuSample& s = imu[k];
    if (k > 0) {
      ASSERT_NEAR(s.t_s - imu[k - 1].t_s, 0.01, 1e-12);
    }
    ASSERT_TRUE(s.has_orientation && s.has_accel);
    const Eigen::Matrix3d expected = path.WorldFromCam(s.t_s - o.time_offset_s).linear() * cam_from_imu;
    ASSERT_LT(RotationAngleBetween(s.world_from_imu.toRotationMatrix(), expected), 1e-12);
    // Specific force = imu_from_world (a + g up).
    const Eigen::Vector3d f = expected.transpose() *
                              (path.Acceleration(s.t_s - o.time_offset_s) + Eigen::Vector3d(0, 0, o.gravity_mps2));
    ASSERT_NEAR((s.accel_mps2 - f).norm(), 0, 1e-9);
  }
  // At rest the accelerometer reads +g along world up (expressed in the IMU frame).
  const Terrain flat;
  CameraPathOptions still;
  still.speed_mps = 0.05;
  still.bob_amplitude_m = still.sway_amplitude_m = 0;
  still.roll_wobble_deg = still.pitch_wobble_deg = still.yaw_wobble_deg = 0;
  const CameraPath rest(flat, still, 3);
  const std::vector<ImuSample> r = SimulateImu(rest, o, 1.0, 3);
  for (const ImuSample& s : r) {
    const Eigen::Vector3d up_in_imu = s.world_from_imu.conjugate() * Eigen::Vector3d::UnitZ();
    ASSERT_NEAR((s.accel_mps2 - o.gravity_mps2 * up_in_imu).norm(), 0, 1e-6);
  }
}

TEST(ImuSimTest, NoiseHasTheRequestedSize) {
  const Terrain t = RollingGround();
  const CameraPath path(t, CameraPathOptions{}, 3);
  ImuSimOptions o;  // 0.3 deg RMS, 0.05 m/s^2.
  ImuSimOptions clean = o;
  clean.orientation_noise_deg = 0;
  clean.accel_noise_mps2 = 0;
  const std::vector<ImuSample> a = SimulateImu(path, o, 60.0, test::BaseSeed());
  const std::vector<ImuSample> b = SimulateImu(path, clean, 60.0, test::BaseSeed());
  ASSERT_EQ(a.size(), b.size());
  double s2 = 0, a2 = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    s2 += std::pow(RotationAngleBetween(a[k].world_from_imu.toRotationMatrix(), b[k].world_from_imu.toRotationMatrix()), 2);
    a2 += (a[k].accel_mps2 - b[k].accel_mps2).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(s2 / a.size()) * 180 / kPi, 0.3, 0.02);
  EXPECT_NEAR(std::sqrt(a2 / (3 * a.size())), 0.05, 0.004);
  // Same seed, same samples.
  const std::vector<ImuSample> a2v = SimulateImu(path, o, 60.0, test::BaseSeed());
  for (size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k].world_from_imu.coeffs(), a2v[k].world_from_imu.coeffs());
}

TEST(CameraPathTest, BadOptions) {
  CameraPathOptions o;
  o.pitch_deg = 95;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("pitch_deg"), std::string::npos);
  ImuSimOptions i;
  i.rate_hz = 0;
  EXPECT_FALSE(i.Check(&why));
  EXPECT_NE(why.find("rate_hz"), std::string::npos);
}

}  // namespace
}  // namespace trailpatch
