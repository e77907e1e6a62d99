// Gravity from a gyro and an accelerometer while walking: Mahony's explicit complementary filter
// on SO(3) (Mahony, Hamel & Pflimlin, IEEE TAC 2008, Eq. 32-33 with a known gravity direction),
// as used by ROS's imu_complementary_filter / imu_filter_madgwick family of nodes.
//
// Why: the accelerometer alone measures specific force, f = R^T (a + g up). Standing still it
// points up; walking, the gait's sway and bob add a few m/s^2 at 1-2 Hz, which tilts -f/|f| by
// several degrees. The gyro's integral follows those fast rotations exactly but drifts; the filter
// trusts the gyro above ~kp / (2 pi) Hz and the accelerometer below it:
//   e       = f_hat x v_hat,  f_hat = f / |f|,  v_hat = R^T (0, 0, 1)   (tilt error, IMU frame)
//   b_dot   = -ki e                                                      (gyro bias estimate)
//   w       = gyro - b + kp e
//   R      <- R Exp(w dt)                                                (zero-order hold gyro)
// with R = world_from_imu (its yaw is arbitrary: only gravity is observable, and only gravity is
// used). Defaults kp = 0.5 /s (corner 0.08 Hz: a 1 Hz sway is attenuated ~13x) and ki = 0.05 /s^2
// (damping kp / (2 sqrt(ki)) = 1.1; a gyro bias is learnt in ~kp / ki = 10 s). Chosen on
// rosbag_test's 10 s walk (0.2 deg/s gyro bias): kp 0.2-1 x ki 0-0.05 gave rms errors of
// 0.43-0.74 deg, kp 0.5 / ki 0.05 the lowest; kp 1 lets the gait through (1.35 deg max), ki 0
// leaves the bias (0.51 deg rms).
//
// Initial tilt: the first accelerometer reading is as wrong as any while walking, and kp = 0.5
// takes ~2 s to forget it. Offline we can do better: the readings of the first `init_window_s`
// (a whole gait cycle) are rotated into the first sample's frame with the integrated gyro and
// averaged, which cancels the periodic gait accelerations.
#pragma once

#include <string>
#include <vector>

#include "trailpatch/sensor/imu.h"

namespace trailpatch {

struct AttitudeFilterOptions {
  double kp = 0.5;             // [1/s] Proportional gain on the accelerometer's tilt error.
  double ki = 0.05;            // [1/s^2] Integral gain (gyro bias).
  double init_window_s = 1.0;  // [s] Accelerometer average for the initial tilt (>= 0).
  // [s] A longer gap between samples restarts the filter (with a fresh initial tilt) instead of
  // integrating a stale gyro reading across it.
  double reset_gap_s = 0.1;
  bool Check(std::string* why = nullptr) const;
};

// `samples`: time-ordered (strictly increasing), each with accel and/or gyro. Returns the same
// samples with has_orientation and world_from_imu set from the first accelerometer sample on
// (earlier ones are dropped: there is no attitude before it), each stretch between gaps longer
// than reset_gap_s filtered on its own. Needs at least one accelerometer and one gyro sample;
// returns `samples` unchanged otherwise.
std::vector<ImuSample> MahonyAttitudeFilter(const std::vector<ImuSample>& samples,
                                            const AttitudeFilterOptions& options = {});

}  // namespace trailpatch
