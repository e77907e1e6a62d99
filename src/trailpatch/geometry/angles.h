// Angles: pi, degrees per radian, and the angle between two directions (DoN, DoNG, Table I).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace trailpatch {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;

// [deg] The angle between directions a and b (any lengths), from the clamped cosine of their
// unit vectors: what steps 8-9 and the patch DoNG measure. (study/accuracy.cc's error angles use
// atan2 instead, exact near 0 where these differ by hundredths of a degree.)
inline double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

}  // namespace trailpatch
