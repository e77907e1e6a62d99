// The walk of the synthetic recording: a camera carried by a walker along the trail, and the
// 100 Hz IMU strapped to it.
//
// Position at depth time t [s] (world: x forward, y left, z up):
//   x(t) = x0 + v t
//   y(t) = A_sway sin(pi f t + phi_y)                     (lateral sway at half the step rate)
//   z(t) = G(x(t)) + height + A_bob cos(2 pi f t + phi_z) (gait bob at the step rate)
//   f = v / step_length (the step frequency, ~2 Hz), G = the terrain's base height (no rocks)
//   averaged over x +- ground_smoothing_m on the centre line (the body does not follow pebbles).
// Orientation: body frame B (x forward, y left, z up) = Rz(yaw) Ry(pitch) Rx(roll) with
//   pitch = pitch_deg + A_p sin(2 pi f t + phi_p)   (positive pitches the view down)
//   roll  = A_r sin(pi f t + phi_r),  yaw = A_y sin(pi f t + phi_w)
// and the camera optical frame C (REP-103 optical: x right, y down, z forward) fixed to it:
//   body_from_cam = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  (columns: optical x, y, z in B).
// The IMU is aligned with the body frame: cam_from_imu = body_from_cam^T (non-identity).
//
// IMU (convention of sensor/imu.h): sample k at IMU time t_k = k / rate describes the pose at
// depth time t_k - imu_time_offset_s:
//   world_from_imu = world_from_cam(t) cam_from_imu Exp(w),  w ~ N(0, (sigma/sqrt 3)^2 I)
//   specific force  f = imu_from_world (a(t) + (0, 0, g)) + N(0, sigma_a^2 I)
// so at rest the accelerometer reads +g along world up; a(t) is the second derivative of the
// position (central difference, h = 1 ms: error ~1e-6 m/s^2).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "trailpatch/sensor/imu.h"
#include "trailpatch/synth/terrain.h"

namespace trailpatch {

struct CameraPathOptions {
  double speed_mps = 1.3;          // [m/s] Walking pace along x.
  double start_x_m = 0.0;          // [m] Camera x at depth time 0.
  double height_m = 1.0;           // [m] Above the smoothed local ground.
  double pitch_deg = 45.0;         // [deg] Optical axis below the horizon.
  double step_length_m = 0.65;     // [m] Sets the gait frequency f = speed / step length.
  double bob_amplitude_m = 0.02;   // [m] Vertical, at f.
  double sway_amplitude_m = 0.02;  // [m] Lateral, at f / 2.
  double roll_wobble_deg = 1.0;    // [deg] At f / 2.
  double pitch_wobble_deg = 1.5;   // [deg] At f.
  double yaw_wobble_deg = 1.5;     // [deg] At f / 2.
  double ground_smoothing_m = 0.4; // [m] Half-width of the along-trail ground average.

  bool Check(std::string* why = nullptr) const;
};

class CameraPath {
 public:
  // Phases come from Rng(seed, kPathStream). The terrain must outlive the path.
  CameraPath(const Terrain& terrain, const CameraPathOptions& options, uint64_t seed);

  Eigen::Vector3d Position(double t_s) const;
  Eigen::Matrix3d WorldFromBody(double t_s) const;
  Eigen::Isometry3d WorldFromCam(double t_s) const;
  // Second derivative of Position [m/s^2], world frame.
  Eigen::Vector3d Acceleration(double t_s) const;
  // Gait frequency f [Hz].
  double StepFrequencyHz() const { return options_.speed_mps / options_.step_length_m; }
  const CameraPathOptions& options() const { return options_; }

  static Eigen::Matrix3d BodyFromCam();
  static Eigen::Quaterniond CamFromImu();

 private:
  const Terrain* terrain_;
  CameraPathOptions options_;
  double phase_y_, phase_z_, phase_pitch_, phase_roll_, phase_yaw_;
};

struct ImuSimOptions {
  double rate_hz = 100.0;               // [Hz]
  double time_offset_s = 0.013;         // [s] IMU time = depth time + offset.
  double orientation_noise_deg = 0.3;   // [deg] RMS of the total orientation error angle.
  double accel_noise_mps2 = 0.05;       // [m/s^2] Per-axis sigma of the accelerometer.
  double gravity_mps2 = 9.80665;        // [m/s^2]
  double margin_s = 0.05;               // [s] Samples extend this far beyond the frames.

  bool Check(std::string* why = nullptr) const;
};

// IMU samples covering IMU times [offset - margin, last_depth_time_s + offset + margin], on
// the grid k / rate. Noise from Rng(seed, kImuStream), one draw sequence per sample in order.
std::vector<ImuSample> SimulateImu(const CameraPath& path, const ImuSimOptions& options,
                                   double last_depth_time_s, uint64_t seed);

}  // namespace trailpatch
