#include "trailpatch/sensor/imu.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

const Eigen::Vector3d kGravityInWorld(0.0, 0.0, -1.0);  // World z is up.

// Index of the last sample in `idx` with time <= t, or -1.
long LastAtOrBefore(const std::vector<ImuSample>& s, const std::vector<size_t>& idx, double t) {
  const auto it = std::upper_bound(idx.begin(), idx.end(), t,
                                   [&](double tt, size_t i) { return tt < s[i].t_s; });
  return static_cast<long>(it - idx.begin()) - 1;
}

}  // namespace

bool ImuOptions::Check(std::string* why) const {
  if (!(std::isfinite(max_gap_s) && max_gap_s > 0)) {
    if (why) *why = "imu.max_gap_s must be a positive number of seconds";
    return false;
  }
  return true;
}

ImuStream::ImuStream(std::vector<ImuSample> samples, const std::string& source,
                     bool orientation_from_filter)
    : ImuStream(std::move(samples), source) {
  orientation_from_filter_ = orientation_from_filter && has_orientation_;
}

ImuStream::ImuStream(std::vector<ImuSample> samples, const std::string& source)
    : samples_(std::move(samples)) {
  for (size_t i = 0; i < samples_.size(); ++i) {
    ImuSample& s = samples_[i];
    const std::string where = "sample " + std::to_string(i) + " (t=" + FormatDouble(s.t_s) + ")";
    if (!std::isfinite(s.t_s)) ThrowError(source, 0, where, "timestamp is not finite");
    if (i > 0 && !(s.t_s > samples_[i - 1].t_s))
      ThrowError(source, 0, where, "timestamps must increase strictly (previous " +
                                       FormatDouble(samples_[i - 1].t_s) + ")");
    if (s.has_orientation) {
      const Eigen::Vector4d c = s.world_from_imu.coeffs();
      if (!c.allFinite()) ThrowError(source, 0, where, "orientation quaternion has NaN/inf");
      const double n = c.norm();
      if (n < 0.5 || n > 1.5)
        ThrowError(source, 0, where, "orientation quaternion norm " + FormatDouble(n) +
                                         " is far from 1 (expected a unit quaternion)");
      s.world_from_imu.normalize();
      orientation_index_.push_back(i);
    }
    if (s.has_accel) {
      if (!s.accel_mps2.allFinite()) ThrowError(source, 0, where, "accelerometer has NaN/inf");
      if (s.accel_mps2.norm() < 1e-6) ThrowError(source, 0, where, "accelerometer reads zero");
      accel_index_.push_back(i);
    }
    if (s.has_gyro) {
      if (!s.gyro_radps.allFinite()) ThrowError(source, 0, where, "gyro has NaN/inf");
      has_gyro_ = true;
    }
  }
  has_orientation_ = !orientation_index_.empty();
  has_accel_ = !accel_index_.empty();
}

double ImuStream::rate_hz() const {
  if (samples_.size() < 2 || duration_s() <= 0) return 0.0;
  return static_cast<double>(samples_.size() - 1) / duration_s();
}

std::vector<std::pair<double, double>> ImuStream::Gaps(double threshold_s) const {
  std::vector<std::pair<double, double>> gaps;
  for (size_t i = 1; i < samples_.size(); ++i) {
    const double dt = samples_[i].t_s - samples_[i - 1].t_s;
    if (dt > threshold_s) gaps.emplace_back(samples_[i - 1].t_s, dt);
  }
  return gaps;
}

GravityEstimate ImuStream::GravityAt(double t, const Eigen::Quaterniond& cam_from_imu,
                                     const ImuOptions& options) const {
  GravityEstimate g;
  auto bracket = [&](const std::vector<size_t>& idx, size_t* a, size_t* b, double* alpha) {
    if (idx.empty()) return false;
    const long k = LastAtOrBefore(samples_, idx, t);
    if (k < 0) {  // Before the first sample.
      *a = *b = idx.front();
      *alpha = 0;
      return samples_[*a].t_s - t <= options.max_gap_s;
    }
    if (static_cast<size_t>(k) + 1 >= idx.size()) {  // After the last.
      *a = *b = idx.back();
      *alpha = 0;
      return t - samples_[*a].t_s <= options.max_gap_s;
    }
    *a = idx[k];
    *b = idx[k + 1];
    const double ta = samples_[*a].t_s, tb = samples_[*b].t_s;
    // Interpolating across a gap is a guess: refuse when the nearer sample is too far.
    if (std::min(t - ta, tb - t) > options.max_gap_s) return false;
    *alpha = (t - ta) / (tb - ta);
    return true;
  };
  size_t a = 0, b = 0;
  double alpha = 0;
  std::ostringstream why;
  if (has_orientation_) {
    if (bracket(orientation_index_, &a, &b, &alpha)) {
      const Eigen::Quaterniond world_from_imu =
          samples_[a].world_from_imu.slerp(alpha, samples_[b].world_from_imu);
      g.gravity_in_cam =
          (cam_from_imu * world_from_imu.conjugate() * kGravityInWorld).normalized();
      g.ok = true;
      g.from_orientation = true;
      g.from_filter = orientation_from_filter_;
      return g;
    }
    why << "no IMU orientation sample within " << options.max_gap_s << " s of IMU time "
        << FormatDouble(t);
  } else if (has_accel_) {
    if (bracket(accel_index_, &a, &b, &alpha)) {
      const Eigen::Vector3d f =
          (1 - alpha) * samples_[a].accel_mps2 + alpha * samples_[b].accel_mps2;
      // Specific force points up at rest: gravity is its opposite.
      g.gravity_in_cam = -(cam_from_imu * f).normalized();
      g.ok = true;
      return g;
    }
    why << "no accelerometer sample within " << options.max_gap_s << " s of IMU time "
        << FormatDouble(t);
  } else {
    why << "the recording has no IMU";
  }
  g.note = why.str();
  return g;
}

}  // namespace trailpatch
