// The reference fit: the same algebraic residual of Eq. 1 minimised by a full ceres::Problem with
// automatic derivatives (DENSE_QR Levenberg-Marquardt), independent of lm_solver.h's hand-written
// Jacobians and LM loop. Used by the tests (agreement) and the benchmark (speed ratio).
//   free:  parameters k (2), r (3, angle-axis of world_from_local), c (3)
//   line:  parameters k (2), r (3), t (1) with c = m + t n0 (SPL's centroid-line constraint),
//          m the centroid, n0 the PCA normal turned toward the viewpoint (computed here again).
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <vector>

#include "trailpatch/geometry/so3.h"
#include "trailpatch/patch/patch.h"

namespace trailpatch::test {

struct CeresReferenceResult {
  bool converged = false;
  int iterations = 0;
  Eigen::Vector2d k = Eigen::Vector2d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double cost = 0.0;  // 1/2 sum e_i^2 (Ceres' convention).
  Eigen::Vector3d Normal() const { return ExpSO3(r).col(2); }
};

struct AlgebraicResidual {
  AlgebraicResidual(const Eigen::Vector3d& p, const Eigen::Vector3d& m, const Eigen::Vector3d& n0)
      : p_(p), m_(m), n0_(n0) {}
  // Free model: c given directly.
  template <typename T>
  bool operator()(const T* k, const T* r, const T* c, T* e) const {
    return Eval(k, r, c, e);
  }
  template <typename T>
  bool Eval(const T* k, const T* r, const T* c, T* e) const {
    const T d[3] = {T(p_.x()) - c[0], T(p_.y()) - c[1], T(p_.z()) - c[2]};
    const T rinv[3] = {-r[0], -r[1], -r[2]};
    T q[3];
    ceres::AngleAxisRotatePoint(rinv, d, q);
    e[0] = T(0.5) * (k[0] * q[0] * q[0] + k[1] * q[1] * q[1]) - q[2];
    return true;
  }
  Eigen::Vector3d p_, m_, n0_;
};

struct LineResidual : AlgebraicResidual {
  using AlgebraicResidual::AlgebraicResidual;
  template <typename T>
  bool operator()(const T* k, const T* r, const T* t, T* e) const {
    const T c[3] = {T(m_.x()) + t[0] * T(n0_.x()), T(m_.y()) + t[0] * T(n0_.y()),
                    T(m_.z()) + t[0] * T(n0_.z())};
    return Eval(k, r, c, e);
  }
};

// Fits from `start` (e.g. InitialPatchGuess) with the centroid line (line = true) or freely.
inline CeresReferenceResult CeresReferenceFit(const std::vector<Eigen::Vector3d>& points,
                                              const Patch& start, bool line,
                                              const Eigen::Vector3d& viewpoint = Eigen::Vector3d::Zero()) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : points) m += p;
  m /= static_cast<double>(points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : points) C += (p - m) * (p - m).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d n0 = es.eigenvectors().col(0);
  if (n0.dot(viewpoint - m) < 0) n0 = -n0;

  double k[2] = {start.k.x(), start.k.y()};
  double r[3] = {start.r.x(), start.r.y(), start.r.z()};
  double c[3] = {start.c.x(), start.c.y(), start.c.z()};
  double t[1] = {(start.c - m).dot(n0)};
  ceres::Problem problem;
  for (const auto& p : points) {
    if (line) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<LineResidual, 1, 2, 3, 1>(new LineResidual(p, m, n0)),
          nullptr, k, r, t);
    } else {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AlgebraicResidual, 1, 2, 3, 3>(
                                   new AlgebraicResidual(p, m, n0)),
                               nullptr, k, r, c);
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  CeresReferenceResult out;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.k = {k[0], k[1]};
  out.r = {r[0], r[1], r[2]};
  out.c = line ? Eigen::Vector3d(m + t[0] * n0) : Eigen::Vector3d(c[0], c[1], c[2]);
  out.cost = summary.final_cost;
  return out;
}

}  // namespace trailpatch::test
