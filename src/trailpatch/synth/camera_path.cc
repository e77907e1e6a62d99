#include "trailpatch/synth/camera_path.h"

#include <cmath>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/geometry/so3.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr double kDeg = kPi / 180.0;
constexpr uint64_t kPathStream = 0x70617468ull;  // "path"
constexpr uint64_t kImuStream = 0x696d75ull;     // "imu"
constexpr int kGroundSamples = 9;                // Samples of the along-trail ground average.

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

bool CameraPathOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!InRange(speed_mps, 0.05, 10)) return fail("path.speed_mps must be in [0.05, 10] m/s");
  if (!InRange(start_x_m, -1e4, 1e4)) return fail("path.start_x_m must be within +-1e4 m");
  if (!InRange(height_m, 0.2, 5)) return fail("path.height_m must be in [0.2, 5] m");
  if (!InRange(pitch_deg, 0, 89)) return fail("path.pitch_deg must be in [0, 89] deg");
  if (!InRange(step_length_m, 0.1, 3)) return fail("path.step_length_m must be in [0.1, 3] m");
  if (!InRange(bob_amplitude_m, 0, 0.2) || !InRange(sway_amplitude_m, 0, 0.2))
    return fail("path.bob_amplitude_m and sway_amplitude_m must be in [0, 0.2] m");
  if (!InRange(roll_wobble_deg, 0, 20) || !InRange(pitch_wobble_deg, 0, 20) ||
      !InRange(yaw_wobble_deg, 0, 20))
    return fail("path wobble amplitudes must be in [0, 20] deg");
  if (!InRange(ground_smoothing_m, 0, 5)) return fail("path.ground_smoothing_m must be in [0, 5] m");
  return true;
}

CameraPath::CameraPath(const Terrain& terrain, const CameraPathOptions& options, uint64_t seed)
    : terrain_(&terrain), options_(options) {
  ThrowIfInvalid(options_, "");
  Rng rng(seed, kPathStream);
  phase_y_ = rng.Uniform(0, 2 * kPi);
  phase_z_ = rng.Uniform(0, 2 * kPi);
  phase_pitch_ = rng.Uniform(0, 2 * kPi);
  phase_roll_ = rng.Uniform(0, 2 * kPi);
  phase_yaw_ = rng.Uniform(0, 2 * kPi);
}

Eigen::Vector3d CameraPath::Position(double t) const {
  const double f = StepFrequencyHz();
  const double x = options_.start_x_m + options_.speed_mps * t;
  const double y = options_.sway_amplitude_m * std::sin(kPi * f * t + phase_y_);
  // A smooth average of the base ground along the centre line (a fixed-weight sum of a C2
  // function of x, so the path stays smooth for the accelerometer).
  double g = 0;
  for (int k = 0; k < kGroundSamples; ++k) {
    const double s = kGroundSamples == 1 ? 0 : -1.0 + 2.0 * k / (kGroundSamples - 1);
    g += terrain_->BaseHeight(x + s * options_.ground_smoothing_m, 0.0);
  }
  g /= kGroundSamples;
  const double z = g + options_.height_m + options_.bob_amplitude_m * std::cos(2 * kPi * f * t + phase_z_);
  return {x, y, z};
}

Eigen::Matrix3d CameraPath::WorldFromBody(double t) const {
  const double f = StepFrequencyHz();
  const double pitch = (options_.pitch_deg + options_.pitch_wobble_deg * std::sin(2 * kPi * f * t + phase_pitch_)) * kDeg;
  const double roll = options_.roll_wobble_deg * std::sin(kPi * f * t + phase_roll_) * kDeg;
  const double yaw = options_.yaw_wobble_deg * std::sin(kPi * f * t + phase_yaw_) * kDeg;
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d CameraPath::BodyFromCam() {
  Eigen::Matrix3d m;
  m << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return m;
}

Eigen::Quaterniond CameraPath::CamFromImu() { return Eigen::Quaterniond(BodyFromCam().transpose()); }

Eigen::Isometry3d CameraPath::WorldFromCam(double t) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = WorldFromBody(t) * BodyFromCam();
  T.translation() = Position(t);
  return T;
}

Eigen::Vector3d CameraPath::Acceleration(double t) const {
  const double h = 1e-3;
  return (Position(t + h) - 2 * Position(t) + Position(t - h)) / (h * h);
}

bool ImuSimOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!InRange(rate_hz, 1, 10000)) return fail("imu.rate_hz must be in [1, 10000] Hz");
  if (!InRange(time_offset_s, -1, 1)) return fail("imu.time_offset_s must be within +-1 s");
  if (!InRange(orientation_noise_deg, 0, 30)) return fail("imu.orientation_noise_deg must be in [0, 30] deg");
  if (!InRange(accel_noise_mps2, 0, 10)) return fail("imu.accel_noise_mps2 must be in [0, 10] m/s^2");
  if (!InRange(gravity_mps2, 1, 100)) return fail("imu.gravity_mps2 must be in [1, 100] m/s^2");
  if (!InRange(margin_s, 0, 10)) return fail("imu.margin_s must be in [0, 10] s");
  return true;
}

std::vector<ImuSample> SimulateImu(const CameraPath& path, const ImuSimOptions& o,
                                   double last_depth_time_s, uint64_t seed) {
  ThrowIfInvalid(o, "");
  Rng rng(seed, kImuStream);
  const Eigen::Matrix3d cam_from_imu = CameraPath::CamFromImu().toRotationMatrix();
  const double t_begin = o.time_offset_s - o.margin_s;
  const double t_end = last_depth_time_s + o.time_offset_s + o.margin_s;
  const long k0 = static_cast<long>(std::ceil(t_begin * o.rate_hz - 1e-9));
  const long k1 = static_cast<long>(std::floor(t_end * o.rate_hz + 1e-9));
  // Per-axis sigma so that the RMS of the total angle is orientation_noise_deg.
  const double sigma_axis = o.orientation_noise_deg * kDeg / std::sqrt(3.0);
  std::vector<ImuSample> out;
  out.reserve(static_cast<size_t>(std::max(0L, k1 - k0 + 1)));
  for (long k = k0; k <= k1; ++k) {
    ImuSample s;
    s.t_s = static_cast<double>(k) / o.rate_hz;
    const double t_depth = s.t_s - o.time_offset_s;
    const Eigen::Matrix3d world_from_imu = path.WorldFromCam(t_depth).linear() * cam_from_imu;
    const Eigen::Vector3d w(rng.Normal(0, sigma_axis), rng.Normal(0, sigma_axis), rng.Normal(0, sigma_axis));
    Eigen::Quaterniond q(world_from_imu * ExpSO3(w));
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    s.has_orientation = true;
    s.world_from_imu = q;
    const Eigen::Vector3d specific_force_world =
        path.Acceleration(t_depth) + Eigen::Vector3d(0, 0, o.gravity_mps2);
    s.has_accel = true;
    s.accel_mps2 = world_from_imu.transpose() * specific_force_world +
                   Eigen::Vector3d(rng.Normal(0, o.accel_noise_mps2), rng.Normal(0, o.accel_noise_mps2),
                                   rng.Normal(0, o.accel_noise_mps2));
    out.push_back(s);
  }
  return out;
}

}  // namespace trailpatch
