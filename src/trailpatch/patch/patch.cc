#include "trailpatch/patch/patch.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/geometry/so3.h"

namespace trailpatch {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool AllFinite(const Eigen::Ref<const Eigen::VectorXd>& v) { return v.allFinite(); }

bool Fail(std::string* why, const std::string& what) {
  if (why) *why = what;
  return false;
}

}  // namespace

const char* SurfaceTypeName(SurfaceType type) {
  switch (type) {
    case SurfaceType::kElliptic: return "elliptic";
    case SurfaceType::kHyperbolic: return "hyperbolic";
    case SurfaceType::kCylindric: return "cylindric";
    case SurfaceType::kCircular: return "circular";
    case SurfaceType::kPlane: return "plane";
  }
  return "plane";
}

const char* BoundaryTypeName(BoundaryType type) {
  switch (type) {
    case BoundaryType::kEllipse: return "ellipse";
    case BoundaryType::kCircle: return "circle";
    case BoundaryType::kRectangle: return "rectangle";
  }
  return "ellipse";
}

bool ParseSurfaceType(const std::string& name, SurfaceType* type) {
  for (SurfaceType t : {SurfaceType::kElliptic, SurfaceType::kHyperbolic, SurfaceType::kCylindric,
                        SurfaceType::kCircular, SurfaceType::kPlane}) {
    if (name == SurfaceTypeName(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

bool ParseBoundaryType(const std::string& name, BoundaryType* type) {
  for (BoundaryType t : {BoundaryType::kEllipse, BoundaryType::kCircle, BoundaryType::kRectangle}) {
    if (name == BoundaryTypeName(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

SurfaceType ClassifySurface(double kx, double ky, double tolerance_per_m) {
  const bool flat_x = std::abs(kx) < tolerance_per_m;
  const bool flat_y = std::abs(ky) < tolerance_per_m;
  if (flat_x && flat_y) return SurfaceType::kPlane;
  if (flat_x || flat_y) return SurfaceType::kCylindric;
  if (std::abs(kx - ky) < tolerance_per_m) return SurfaceType::kCircular;
  return (kx > 0) == (ky > 0) ? SurfaceType::kElliptic : SurfaceType::kHyperbolic;
}

BoundaryType BoundaryForSurface(SurfaceType type) {
  switch (type) {
    case SurfaceType::kCylindric: return BoundaryType::kRectangle;
    case SurfaceType::kCircular: return BoundaryType::kCircle;
    default: return BoundaryType::kEllipse;
  }
}

Eigen::Matrix3d Patch::Rotation() const { return ExpSO3(r); }
Eigen::Vector3d Patch::Normal() const { return Rotation().col(2); }

Eigen::Vector3d Patch::ToLocal(const Eigen::Vector3d& world) const {
  return Rotation().transpose() * (world - c);
}

Eigen::Vector3d Patch::ToWorld(const Eigen::Vector3d& local) const {
  return Rotation() * local + c;
}

double Patch::ImplicitLocal(const Eigen::Vector3d& q) const {
  return k.x() * q.x() * q.x() + k.y() * q.y() * q.y() - 2.0 * q.z();
}

double Patch::ImplicitWorld(const Eigen::Vector3d& p) const { return ImplicitLocal(ToLocal(p)); }

Eigen::Vector3d Patch::ExplicitLocal(const Eigen::Vector2d& u) const {
  return {u.x(), u.y(), 0.5 * (k.x() * u.x() * u.x() + k.y() * u.y() * u.y())};
}

Eigen::Vector3d Patch::ExplicitWorld(const Eigen::Vector2d& u) const {
  return ToWorld(ExplicitLocal(u));
}

double Patch::BoundaryFunction(const Eigen::Vector2d& u) const {
  // A zero half-size admits only u = 0 along that axis.
  auto ratio = [](double x, double half) {
    if (half > 0.0) return std::abs(x) / half;
    return x == 0.0 ? 0.0 : kInf;
  };
  const double ax = ratio(u.x(), d.x());
  const double ay = ratio(u.y(), d.y());
  if (boundary == BoundaryType::kRectangle) return std::max(ax, ay) - 1.0;
  return ax * ax + ay * ay - 1.0;
}

double Patch::Area() const {
  if (boundary == BoundaryType::kRectangle) return 4.0 * d.x() * d.y();
  return kPi * d.x() * d.y();
}

bool Patch::Check(std::string* why) const {
  if (!AllFinite(k)) return Fail(why, "k: not finite");
  if (!AllFinite(r)) return Fail(why, "r: not finite");
  if (!AllFinite(c)) return Fail(why, "center: not finite");
  if (!AllFinite(d)) return Fail(why, "d: not finite");
  if (d.x() < 0.0 || d.y() < 0.0) return Fail(why, "d: half-sizes must be >= 0");
  if (boundary == BoundaryType::kCircle && d.x() != d.y())
    return Fail(why, "d: a circle boundary needs dx == dy");
  return true;
}

namespace {

// Bracket of admissible t for DistanceToParaboloid: 1 + t k_i > 0. Ends from axes with q_i != 0
// are poles of g (g -> -inf at the lower end, +inf at the upper end); ends from axes with
// q_i == 0 are "ring" ends where g stays finite and the closest points may leave the axis plane.
struct DistanceBracket {
  double pole_lo = -kInf, pole_hi = kInf, ring_lo = -kInf, ring_hi = kInf;
  int ring_lo_axis = -1, ring_hi_axis = -1;

  DistanceBracket(const Eigen::Vector2d& k, const Eigen::Vector3d& q) {
    for (int i = 0; i < 2; ++i) {
      if (k[i] == 0.0) continue;
      const double end = -1.0 / k[i];
      const bool pole = q[i] != 0.0;
      if (k[i] > 0.0) {
        if (pole) pole_lo = std::max(pole_lo, end);
        else if (end > ring_lo) ring_lo = end, ring_lo_axis = i;
      } else {
        if (pole) pole_hi = std::min(pole_hi, end);
        else if (end < ring_hi) ring_hi = end, ring_hi_axis = i;
      }
    }
  }
};

}  // namespace

double DistanceToParaboloid(const Eigen::Vector2d& k, const Eigen::Vector3d& q,
                            Eigen::Vector3d* closest) {
  const DistanceBracket br(k, q);
  const double pole_lo = br.pole_lo, pole_hi = br.pole_hi, ring_lo = br.ring_lo,
               ring_hi = br.ring_hi;
  // c_i = k_i q_i^2 (0 for an axis that drops out): g = q_z + t - 1/2 sum c_i w_i^2 and
  // g' = 1 + sum k_i c_i w_i^3 with w_i = 1 / (1 + t k_i).
  const double cx = k.x() * q.x() * q.x(), cy = k.y() * q.y() * q.y();
  auto g_of = [&](double t, double* dg) {
    const double wx = 1.0 / (1.0 + t * k.x()), wy = 1.0 / (1.0 + t * k.y());
    // An axis with c_i = 0 drops out (also at a ring end, where w_i is infinite).
    const double ax = cx == 0.0 ? 0.0 : cx * wx * wx, ay = cy == 0.0 ? 0.0 : cy * wy * wy;
    if (dg) *dg = 1.0 + k.x() * ax * wx + k.y() * ay * wy;
    return q.z() + t - 0.5 * (ax + ay);
  };
  // Surface point for parameter t; `free_axis` (ring case) takes its coordinate from the surface
  // equation instead of q_i / (1 + t k_i) = 0 / 0.
  auto surface_point = [&](double t, int free_axis) {
    Eigen::Vector3d s;
    for (int i = 0; i < 2; ++i) {
      const double den = 1.0 + t * k[i];
      s[i] = (q[i] == 0.0 || den == 0.0) ? 0.0 : q[i] / den;
    }
    if (free_axis >= 0) {
      const int j = 1 - free_axis;
      const double sz = q.z() + t;
      const double s2 = (2.0 * sz - k[j] * s[j] * s[j]) / k[free_axis];
      s[free_axis] = std::sqrt(std::max(0.0, s2));
    }
    s.z() = 0.5 * (k.x() * s.x() * s.x() + k.y() * s.y() * s.y());
    return s;
  };

  double t = 0.0;
  int free_axis = -1;
  const double lo = std::max(pole_lo, ring_lo), hi = std::min(pole_hi, ring_hi);
  if (ring_lo > pole_lo && g_of(ring_lo, nullptr) >= 0.0) {
    t = ring_lo, free_axis = br.ring_lo_axis;
  } else if (ring_hi < pole_hi && g_of(ring_hi, nullptr) <= 0.0) {
    t = ring_hi, free_axis = br.ring_hi_axis;
  } else {
    // Newton from t = 0 (always admissible), safeguarded by bisection inside [a, b]. At t = 0
    // all w_i = 1: the first evaluation needs no division.
    double a = lo, b = hi;
    for (int it = 0; it < 100; ++it) {
      double dg;
      const double g = it == 0 ? q.z() - 0.5 * (cx + cy) : g_of(t, &dg);
      if (it == 0) dg = 1.0 + k.x() * cx + k.y() * cy;
      if (g == 0.0) break;
      if (g < 0.0) a = t;
      else b = t;
      double next = t - g / dg;
      // Newton's error after a step h is ~ (g'' / 2 g') h^2: a step below 1e-10 m leaves nothing
      // measurable (or rounding is reached: 1e-15 relative).
      if (std::abs(next - t) <= std::max(1e-10, 1e-15 * std::abs(t))) {
        t = next;
        break;
      }
      // Outside the bracket: bisect. One end was just set to t and Newton moves away from it,
      // so leaving the bracket means crossing the other end, which is then finite.
      if (next <= a || next >= b) next = 0.5 * (a + b);
      t = next;
    }
  }
  const Eigen::Vector3d s = surface_point(t, free_axis);
  if (closest) *closest = s;
  return (q - s).norm();
}

Eigen::Vector2d SampleInBoundary(const Patch& patch, Rng* rng) {
  if (patch.boundary == BoundaryType::kRectangle) {
    return {rng->Uniform(-patch.d.x(), patch.d.x()), rng->Uniform(-patch.d.y(), patch.d.y())};
  }
  const double rho = std::sqrt(rng->Uniform());
  const double theta = 2.0 * kPi * rng->Uniform();
  return {patch.d.x() * rho * std::cos(theta), patch.d.y() * rho * std::sin(theta)};
}

std::vector<Eigen::Vector3d> SamplePatch(const Patch& patch, size_t n, Rng* rng) {
  const Eigen::Matrix3d R = patch.Rotation();
  std::vector<Eigen::Vector3d> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i)
    out.push_back(R * patch.ExplicitLocal(SampleInBoundary(patch, rng)) + patch.c);
  return out;
}

std::vector<Eigen::Vector3d> PatchBoundary(const Patch& patch, int points) {
  std::vector<Eigen::Vector2d> rim;  // Local xy.
  const double dx = patch.d.x(), dy = patch.d.y();
  if (patch.boundary == BoundaryType::kRectangle) {
    const int per_side = std::max(2, points / 4);
    const Eigen::Vector2d corners[4] = {{-dx, -dy}, {dx, -dy}, {dx, dy}, {-dx, dy}};
    for (int e = 0; e < 4; ++e)
      for (int i = 0; i < per_side; ++i)
        rim.push_back(corners[e] + (corners[(e + 1) % 4] - corners[e]) * (double(i) / per_side));
  } else {
    for (int a = 0; a < points; ++a) {
      const double t = 2.0 * kPi * a / points;
      rim.push_back({dx * std::cos(t), dy * std::sin(t)});
    }
  }
  const Eigen::Matrix3d R = patch.Rotation();
  std::vector<Eigen::Vector3d> out;
  out.reserve(rim.size());
  for (const Eigen::Vector2d& u : rim) out.push_back(R * patch.ExplicitLocal(u) + patch.c);
  return out;
}

}  // namespace trailpatch
