#include "trailpatch/sensor/attitude_filter.h"

#include <cmath>

namespace trailpatch {
namespace {

// q Exp(w dt) for a body-frame angular velocity w [rad/s].
Eigen::Quaterniond Integrate(const Eigen::Quaterniond& q, const Eigen::Vector3d& w, double dt) {
  const Eigen::Vector3d r = w * dt;
  const double angle = r.norm();
  if (angle < 1e-12) return q;
  return (q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle))).normalized();
}

}  // namespace

bool AttitudeFilterOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(std::isfinite(kp) && kp >= 0)) return fail("imu_filter.kp must be >= 0 [1/s]");
  if (!(std::isfinite(ki) && ki >= 0)) return fail("imu_filter.ki must be >= 0 [1/s^2]");
  if (!(std::isfinite(init_window_s) && init_window_s >= 0))
    return fail("imu_filter.init_window_s must be >= 0 [s]");
  if (!(reset_gap_s > 0)) return fail("imu_filter.reset_gap_s must be > 0 [s]");
  return true;
}

namespace {

// One stretch without long gaps.
std::vector<ImuSample> FilterStretch(const std::vector<ImuSample>& in,
                                     const AttitudeFilterOptions& o) {
  size_t first = in.size();
  bool any_gyro = false;
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i].has_accel && first == in.size()) first = i;
    any_gyro |= in[i].has_gyro;
  }
  if (first == in.size() || !any_gyro) return in;
  const Eigen::Vector3d up(0, 0, 1);

  // Initial tilt: accelerometer readings of the first window, in the first sample's frame.
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  for (size_t i = 0; i <= first; ++i)
    if (in[i].has_gyro) gyro = in[i].gyro_radps;
  {
    Eigen::Quaterniond first_from_k = Eigen::Quaterniond::Identity();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d w = gyro;
    for (size_t k = first; k < in.size() && in[k].t_s - in[first].t_s <= o.init_window_s; ++k) {
      if (k > first) first_from_k = Integrate(first_from_k, w, in[k].t_s - in[k - 1].t_s);
      if (in[k].has_gyro) w = in[k].gyro_radps;
      if (in[k].has_accel) sum += first_from_k * in[k].accel_mps2.normalized();
    }
    // world_from_imu maps the measured up direction onto world up (yaw left at zero).
    Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(sum.normalized(), up);
    std::vector<ImuSample> out;
    out.reserve(in.size() - first);
    Eigen::Vector3d bias = Eigen::Vector3d::Zero(), error = Eigen::Vector3d::Zero();
    for (size_t k = first; k < in.size(); ++k) {
      ImuSample s = in[k];
      if (k > first) {
        // The gyro and the tilt error are held between their samples (zero-order hold).
        const double dt = s.t_s - in[k - 1].t_s;
        q = Integrate(q, gyro - bias + o.kp * error, dt);
        bias -= o.ki * error * dt;  // b_dot = -ki e: learns a constant gyro offset.
      }
      if (s.has_gyro) gyro = s.gyro_radps;
      if (s.has_accel) {
        const Eigen::Vector3d v_hat = q.conjugate() * up;  // Estimated up, IMU frame.
        error = s.accel_mps2.normalized().cross(v_hat);
      }
      s.has_orientation = true;
      s.world_from_imu = q;
      out.push_back(s);
    }
    return out;
  }
}

}  // namespace

std::vector<ImuSample> MahonyAttitudeFilter(const std::vector<ImuSample>& in,
                                            const AttitudeFilterOptions& o) {
  bool accel = false, gyro = false;
  for (const ImuSample& s : in) {
    accel |= s.has_accel;
    gyro |= s.has_gyro;
  }
  if (!accel || !gyro) return in;
  std::vector<ImuSample> out, stretch;
  for (size_t k = 0; k <= in.size(); ++k) {
    if (k == in.size() || (k > 0 && in[k].t_s - in[k - 1].t_s > o.reset_gap_s)) {
      // A stretch without both sensors is kept as it is: without orientations its frames get no
      // gravity from this stream (GravityAt reads orientations once any sample has one).
      for (const ImuSample& s : FilterStretch(stretch, o)) out.push_back(s);
      stretch.clear();
    }
    if (k < in.size()) stretch.push_back(in[k]);
  }
  return out;
}

}  // namespace trailpatch
