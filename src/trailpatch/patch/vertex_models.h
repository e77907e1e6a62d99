// Internal to the patch fit: step 5's parametrisations of the paraboloid (fit.h, step 5,
// "Centre"). A model has N parameters (scaled by Scales(rho) for the solver), a linearisation
// Lin at a state, a Jacobian row per point (Row) and an update (Update); lm_solver.h solves over
// any of them. vertex_models.cc chooses between them (kAuto's F test). Include only from
// src/trailpatch/patch/*.cc.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "trailpatch/geometry/so3.h"
#include "trailpatch/patch/fit_internal.h"

namespace trailpatch::fit_internal {

// All 8 parameters: (dk, dw, dc). The frame does not turn about the vertex but about pivots that
// keep the surface near the data in place: dw_x (which bends the y-z section) about
// O_x = P + z/ky, dw_y about O_y = P + z/kx (the centres of curvature over P, |1/k| clamped to
// 10 rho), dw_z about O_z = P, where P = (o_x, o_y, 1/2 (kx o_x^2 + ky o_y^2)) is the surface
// point over the centroid (o = R^T (m - c)). The update composes the three turns:
//   T(x) = T_z(T_y(T_x(x))),  T_a(x) = O_a + Exp(dw_a e_a) (x - O_a),
//   R <- R Exp(dw_z e_z) Exp(dw_y e_y) Exp(dw_x e_x),  c <- c + R (T(0) + dc),
// so de/dw_a = [g x (q - O_a)]_a. To first order this is a linear change of variables (the same
// Gauss-Newton step), but the near-symmetry of the free fit (turning about the centre of
// curvature, see fit.h) becomes almost linear and LM needs far fewer iterations.
// The vertex moves in-plane only along the local axes whose curvature is determined (`slide`):
// along a straight axis (a cylinder's, a plane's) it is a pure gauge freedom.
struct FreeModel {
  static constexpr int N = 8;
  static constexpr int M = 0;  // No higher-order terms.
  static constexpr bool kFreeVertex = true;
  using Vec = Eigen::Matrix<double, N, 1>;
  Eigen::Vector3d line = Eigen::Vector3d::Zero();  // Unused.
  double rho = 1.0;  // [m] Clamp scale of the pivots.
  bool slide_x = true, slide_y = true;
  bool spin = true;  // Turning about z: a gauge freedom of a circular patch (kx == ky).
  struct Lin {
    Eigen::Matrix3d pivots;  // Column a: O_a in the local frame.
  };
  static Vec Scales(double rho) {
    Vec s;
    s << rho, rho, 1, 1, 1, 1 / rho, 1 / rho, 1 / rho;
    return s;
  }
  // |1/k| of the pivots is clamped to this many rho: a nearly flat axis turns about a point
  // well above the data instead of one at infinity.
  static constexpr double kPivotCapRho = 10.0;
  Eigen::Matrix3d Pivots(const State& s) const {
    const Eigen::Vector3d o = s.R.transpose() * (-s.c);  // Centroid (origin) in the local frame.
    const Eigen::Vector3d P(o.x(), o.y(), 0.5 * (s.k.x() * o.x() * o.x() + s.k.y() * o.y() * o.y()));
    const double cap = kPivotCapRho * rho;
    auto height = [cap](double k) {  // 1/k clamped to [-cap, cap].
      return std::abs(k) * cap > 1.0 ? 1.0 / k : (k < 0.0 ? -cap : cap);
    };
    Eigen::Matrix3d O;
    O.col(0) = P + Eigen::Vector3d(0, 0, height(s.k.y()));
    O.col(1) = P + Eigen::Vector3d(0, 0, height(s.k.x()));
    O.col(2) = P;
    return O;
  }
  Lin Linearize(const State& s) const { return {Pivots(s)}; }
  Vec Row(const Lin& lin, const PointTerms& t) const {
    Vec j;
    j[0] = 0.5 * t.q.x() * t.q.x();
    j[1] = 0.5 * t.q.y() * t.q.y();
    for (int a = 0; a < 3; ++a) j[2 + a] = t.g.cross(t.q - lin.pivots.col(a))[a];
    if (!spin) j[4] = 0.0;
    j[5] = slide_x ? -t.g.x() : 0.0;
    j[6] = slide_y ? -t.g.y() : 0.0;
    j[7] = -t.g.z();
    return j;
  }
  State Update(const State& s, const Vec& d) const {
    const Eigen::Matrix3d O = Pivots(s);
    Eigen::Vector3d x = Eigen::Vector3d::Zero();  // The old vertex, carried through T.
    Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
    for (int a = 0; a < 3; ++a) {
      const Eigen::Matrix3d Ea = ExpSO3(d[2 + a] * Eigen::Vector3d::Unit(a));
      x = O.col(a) + Ea * (x - O.col(a));
      E = Ea * E;
    }
    State out;
    out.k = s.k + d.head<2>();
    out.R = s.R * E;
    out.c = s.c + s.R * (x + d.segment<3>(5));
    return out;
  }
  // dc / dw to first order: column a = O_a x e_a (local frame).
  Eigen::Matrix3d CenterByTurn(const State& s) const {
    const Eigen::Matrix3d O = Pivots(s);
    Eigen::Matrix3d D;
    for (int a = 0; a < 3; ++a) D.col(a) = O.col(a).cross(Eigen::Vector3d::Unit(a));
    return D;
  }
};

// SPL's centre constraint: c = t * line (line = n0 through the centroid, or kRay's ray):
// (dk, dw, dt), then the M higher-order coefficients da (FitOptions::surface_order), which enter
// linearly. M > 0 serves the jets' covariance only (Row, Scales): the jets are solved linearly by
// JetAtRay, and Update moves (k, R, c) alone.
template <int kM>
struct LineModelT {
  static constexpr int M = kM;
  static constexpr int N = 6 + M;
  static constexpr bool kFreeVertex = false;
  using Vec = Eigen::Matrix<double, N, 1>;
  Eigen::Vector3d line;
  bool spin = true;  // Turning about z (off only for the covariance of circular / plane patches).
  struct Lin {
    Eigen::Vector3d line_local;  // R^T line.
  };
  static Vec Scales(double rho) {
    Vec s;
    s.template head<6>() << rho, rho, 1, 1, 1, 1 / rho;
    // Columns x^i y^j ~ rho^d scaled to ~rho like the others.
    for (int k = 0; k < M; ++k) s[6 + k] = k < 4 ? rho * rho : rho * rho * rho;
    return s;
  }
  Lin Linearize(const State& s) const { return {s.R.transpose() * line}; }
  Vec Row(const Lin& lin, const PointTerms& t) const {
    Vec j;
    j[0] = 0.5 * t.q.x() * t.q.x();
    j[1] = 0.5 * t.q.y() * t.q.y();
    j.template segment<3>(2) = t.g.cross(t.q);
    if (!spin) j[4] = 0.0;
    j[5] = -t.g.dot(lin.line_local);
    if constexpr (M > 0) Monomials<M>(t.q, j.data() + 6);
    return j;
  }
  State Update(const State& s, const Vec& d) const {
    State out = s;
    out.k = s.k + d.template head<2>();
    out.c = s.c + d[5] * line;
    out.R = s.R * ExpSO3(d.template segment<3>(2));
    return out;
  }
};
using LineModel = LineModelT<0>;

// Calls f(model) with the line model of the given surface order (2, 3 or 4) on `line`.
template <typename F>
auto WithLineModel(int surface_order, const Eigen::Vector3d& line, F&& f) {
  if (surface_order >= 4) return f(LineModelT<9>{line});
  if (surface_order == 3) return f(LineModelT<4>{line});
  return f(LineModelT<0>{line});
}

}  // namespace trailpatch::fit_internal
