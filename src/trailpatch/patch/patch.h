// The bounded curved contact patch (Kanoulas & Vona, ICRA 2014 Sec. II and Fig. 1; the model is
// from Vona & Kanoulas, IROS 2011; the slides' "Representing Curved Patches").
//
// Surface, in the patch's local frame (Eq. 1, written here divided by two):
//   implicit   0 = 1/2 (kx x^2 + ky y^2) - z          (Eq. 1: q^T diag(kx, ky, 0) q - 2 q^T z = 0)
//   explicit   q(u) = (u_x, u_y, 1/2 (kx u_x^2 + ky u_y^2)),   u in the local xy plane
// Pose: world_from_local = (R, c) with R = Exp(r) (r a rotation vector, geometry/so3.h), so
//   p_world = R q + c,   q = R^T (p_world - c).
// The local z axis is the surface normal at the centre c (the paraboloid's vertex) and points to
// the sensor's side, out of the terrain. Sign convention as the paper (Sec. II-A): concave (a bowl
// open toward the sensor) = both curvatures positive, convex (a rock top) = both negative, saddle
// = opposite signs. kmin = min(kx, ky), kmax = max(kx, ky) [1/m].
//
// Boundary, in the local xy plane, centred at c (slides: e(u, d) <= 0 inside):
//   ellipse    u_x^2 / dx^2 + u_y^2 / dy^2 <= 1
//   circle     |u| <= d            (d = dx = dy)
//   rectangle  |u_x| <= dx and |u_y| <= dy
//
// Surface types (chosen by a curvature tolerance kappa_tol, ClassifySurface below) and their
// boundaries (paper Sec. II: rectangles for cylindric paraboloids, ellipses otherwise, circles for
// circular paraboloids):
//   plane        |kx| < tol and |ky| < tol                      ellipse
//   cylindric    exactly one |k| < tol; canonically |kx| < tol  rectangle (x runs along the axis)
//   circular     |kx - ky| < tol                                circle
//   elliptic     kx ky > 0                                      ellipse
//   hyperbolic   kx ky < 0                                      ellipse
// The type is a label: kx and ky keep their fitted values (a "plane" still has its small k).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "trailpatch/util/random.h"

namespace trailpatch {

enum class SurfaceType { kElliptic, kHyperbolic, kCylindric, kCircular, kPlane };
enum class BoundaryType { kEllipse, kCircle, kRectangle };

// "elliptic", "hyperbolic", "cylindric", "circular", "plane".
const char* SurfaceTypeName(SurfaceType type);
// "ellipse", "circle", "rectangle".
const char* BoundaryTypeName(BoundaryType type);
// False for an unknown name.
bool ParseSurfaceType(const std::string& name, SurfaceType* type);
bool ParseBoundaryType(const std::string& name, BoundaryType* type);

// The table above. tolerance_per_m >= 0.
SurfaceType ClassifySurface(double kx, double ky, double tolerance_per_m);
BoundaryType BoundaryForSurface(SurfaceType type);

struct Patch {
  SurfaceType surface = SurfaceType::kPlane;
  BoundaryType boundary = BoundaryType::kEllipse;
  Eigen::Vector2d k = Eigen::Vector2d::Zero();  // [1/m] Principal curvatures (kx, ky).
  Eigen::Vector3d r = Eigen::Vector3d::Zero();  // [rad] Rotation vector of world_from_local.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  // [m] Centre (vertex) in the world frame.
  Eigen::Vector2d d = Eigen::Vector2d::Zero();  // [m] Boundary half-sizes (dx, dy); circle: dx == dy.

  double kmin() const { return k.minCoeff(); }
  double kmax() const { return k.maxCoeff(); }

  Eigen::Matrix3d Rotation() const;  // world_from_local rotation, Exp(r).
  Eigen::Vector3d Normal() const;    // Local z axis in the world frame (unit).

  // Frame changes (each evaluates Exp(r); loops should call Rotation() once instead).
  Eigen::Vector3d ToLocal(const Eigen::Vector3d& world) const;
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& local) const;

  // Implicit form of Eq. 1 exactly as printed, kx x^2 + ky y^2 - 2 z (twice the value above), at
  // a local / world point [m]: 0 on the surface, < 0 on the normal's (sensor's) side, > 0 below.
  double ImplicitLocal(const Eigen::Vector3d& q) const;
  double ImplicitWorld(const Eigen::Vector3d& p) const;

  // Explicit form: the surface point over u (local xy) in the local / world frame.
  Eigen::Vector3d ExplicitLocal(const Eigen::Vector2d& u) const;
  Eigen::Vector3d ExplicitWorld(const Eigen::Vector2d& u) const;

  // Boundary function e(u, d): <= 0 inside (ellipse/circle: u^T diag(1/d^2) u - 1; rectangle:
  // max(|ux|/dx, |uy|/dy) - 1). +inf when a half-size is 0 and u is off the degenerate bound.
  double BoundaryFunction(const Eigen::Vector2d& u) const;
  bool Contains(const Eigen::Vector2d& u) const { return BoundaryFunction(u) <= 0.0; }
  double Area() const;  // [m^2] of the boundary in the local xy plane.

  // All fields finite, d >= 0, circle with dx == dy. `why` names the field when false.
  bool Check(std::string* why = nullptr) const;
};

// Exact Euclidean distance [m] from a local-frame point q to the (unbounded) paraboloid
// z = 1/2 (kx x^2 + ky y^2), and the closest surface point when `closest` is given.
//
// Lagrange condition q - s = t grad F(s), F(s) = 1/2 (kx sx^2 + ky sy^2) - sz, gives
//   s_x = q_x / (1 + t kx),  s_y = q_y / (1 + t ky),  s_z = q_z + t,
// and t is the root of g(t) = q_z + t - 1/2 (kx s_x^2 + ky s_y^2). The global minimum has
// q_x s_x >= 0 and q_y s_y >= 0 (reflecting s otherwise brings it closer), i.e. 1 + t k > 0 for
// both curvatures, and on that interval g' = 1 + sum k^2 q^2 / (1 + t k)^3 > 0: g is increasing
// with exactly one root, found by Newton's method from t = 0 safeguarded by bisection, stopped
// when a step is below 1e-10 m (the error after it is ~ (g''/2g') 1e-20: nothing) or 1e-15
// relative; typically 2-4 steps. When q_x (q_y) is exactly 0 the term
// vanishes and the closest points may form a ring; the bracket end is then used as the root.
double DistanceToParaboloid(const Eigen::Vector2d& k, const Eigen::Vector3d& q,
                            Eigen::Vector3d* closest = nullptr);

// The boundary as a closed polyline on the surface, world frame (drawing): counter-clockwise
// in the local xy plane, the last point not repeated. A rectangle: max(2, points / 4) points per
// side from the corner (-dx, -dy); an ellipse or circle: `points` at equal angles from +x.
std::vector<Eigen::Vector3d> PatchBoundary(const Patch& patch, int points);

// A point u drawn uniformly over the boundary's area (ellipse/circle by sqrt-radius sampling).
Eigen::Vector2d SampleInBoundary(const Patch& patch, Rng* rng);
// `n` world points on the surface over u drawn uniformly inside the boundary (tests, pictures).
std::vector<Eigen::Vector3d> SamplePatch(const Patch& patch, size_t n, Rng* rng);

}  // namespace trailpatch
