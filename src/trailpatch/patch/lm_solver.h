// Internal to the patch fit: step 5's Levenberg-Marquardt solver (fit.h, step 5, states the
// algorithm and every stopping rule) over a vertex model (vertex_models.h: N parameters, a
// Jacobian row per point and an update), and its two weighted rounds (IROS 2011). Header-only:
// each model's solve is instantiated, and inlined, where it is called. Include only from
// src/trailpatch/patch/*.cc.
#pragma once

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>

#include "trailpatch/patch/fit_internal.h"

namespace trailpatch::fit_internal {

// Initial damping lambda (relative to diag(A) of the scaled problem). The line model starts
// from step 4's guess: Marquardt's usual 1e-4, nearly Gauss-Newton but safe far from the
// minimum.
constexpr double kLineInitialDamping = 1e-4;
// The free refinement starts at the line model's converged point with a probe step that
// predicted its decrease well: almost undamped Gauss-Newton.
constexpr double kFreeInitialDamping = 1e-8;
// Entries of D = diag(A_s) are clamped to >= this times trace / N, so that directions a model
// leaves out (a gauge freedom, its Jacobian column 0) are still damped and A_s + lambda D stays
// positive definite.
constexpr double kDampingFloor = 1e-12;
// Regularisation of A_s (times D) for the Newton decrement of the gradient rule: small enough
// not to change it where A_s is well conditioned, large enough to factor a gauge direction.
constexpr double kDecrementRegularization = 1e-12;
// Step rejected up to this lambda: no step of any length lowers the cost (the stall test decides).
constexpr double kMaxDamping = 1e32;
// "exact": cost <= kExactCostPerPoint n rho^2 w, i.e. an RMS residual of 1e-14 rho (the
// rounding of doubles in the centred frame).
constexpr double kExactCostPerPoint = 1e-28;
constexpr int kStallWindow = 5;  // Iterations over which a cost that no longer falls is a stall.

template <typename Model>
struct Normal {
  Eigen::Matrix<double, Model::N, Model::N> A;
  typename Model::Vec b;
  double cost = 0.0;
};

// The normal equations A = J^T W J, b = J^T W e and the cost e^T W e at `s` (w null: W = I).
template <typename Model>
Normal<Model> Evaluate(const Model& model, const State& s, const Neighbourhood& nb,
                       const double* w) {
  Normal<Model> ne;
  ne.A.setZero();
  ne.b.setZero();
  const typename Model::Lin lin = model.Linearize(s);
  for (size_t i = 0; i < nb.n; ++i) {
    const PointTerms t = Terms<Model::M>(s, nb.q[i]);
    const typename Model::Vec j = model.Row(lin, t);
    const double wi = w ? w[i] : 1.0;
    AddOuterUpper<Model::N>(&ne.A, j, wi);
    ne.b.noalias() += (wi * t.e) * j;
    ne.cost += wi * t.e * t.e;
  }
  Symmetrize<Model::N>(&ne.A);
  return ne;
}

template <int M = 0>
double CostOnly(const State& s, const Neighbourhood& nb, const double* w) {
  double cost = 0.0;
  for (size_t i = 0; i < nb.n; ++i) {
    const PointTerms t = Terms<M>(s, nb.q[i]);
    cost += (w ? w[i] : 1.0) * t.e * t.e;
  }
  return cost;
}

struct LmResult {
  bool converged = false;
  int iterations = 0;
  SolverExit exit = SolverExit::kMaxIterations;
};

// The damped system of a new linearisation: A_s = S^-1 A S^-1, b_s = S^-1 b with S = diag(scale)
// (delta = S^-1 delta_s), and the damping matrix D = diag(A_s) with its floor.
template <typename Model>
struct ScaledSystem {
  using Vec = typename Model::Vec;
  using Mat = Eigen::Matrix<double, Model::N, Model::N>;
  Mat As;
  Vec bs, D;
  void Linearize(const Normal<Model>& ne, const Vec& inv_scale) {
    As = inv_scale.asDiagonal() * ne.A * inv_scale.asDiagonal();
    bs = inv_scale.cwiseProduct(ne.b);
    D = As.diagonal();
    const double floor = kDampingFloor * std::max(D.sum(), 1e-300) / Model::N;
    D = D.cwiseMax(floor);
  }
  // The squared Newton decrement b_s^T A_s^-1 b_s: the cost the undamped Gauss-Newton step would
  // remove (the D floor regularises gauge directions); false when A_s does not factor.
  bool NewtonDecrement(double* decrement) const {
    Mat A0 = As;
    A0.diagonal() += kDecrementRegularization * D;
    const Eigen::LLT<Mat> llt0(A0);
    if (llt0.info() != Eigen::Success) return false;
    *decrement = bs.dot(llt0.solve(bs));
    return true;
  }
};

// Nielsen's damping rule after an accepted step with gain ratio `gain` (actual / predicted).
inline void DampingAfterAccept(double gain, double* lambda, double* nu) {
  const double g3 = (2.0 * gain - 1.0) * (2.0 * gain - 1.0) * (2.0 * gain - 1.0);
  *lambda *= std::max(1.0 / 3.0, 1.0 - g3);
  *nu = 2.0;
}

inline void DampingAfterReject(double* lambda, double* nu) {
  *lambda *= *nu;
  *nu *= 2.0;
}

// "exact": the cost a fit of exact data leaves, kExactCostPerPoint n rho^2 w_mean (w null: 1).
inline double ExactCost(const Neighbourhood& nb, const double* w) {
  double w_mean = 1.0;
  if (w) {
    w_mean = 0.0;
    for (size_t i = 0; i < nb.n; ++i) w_mean += w[i];
    w_mean /= static_cast<double>(nb.n);
  }
  return kExactCostPerPoint * static_cast<double>(nb.n) * nb.rho * nb.rho * w_mean;
}

// Whether the trial point of a step whose model predicts a decrease `predicted` lowers `cost`;
// its normal equations into `trial_ne` when it does. They usually come in the same pass as its
// cost (most steps are accepted, so this saves a pass per iteration). After a rejected step
// (`cost_first`) the trial's cost is computed alone first: the kAuto free refinement often
// rejects many steps in a row while lambda grows, and a cost pass is a fraction of a
// normal-equations pass. Either way the accepted state, its normal equations and its cost are
// the same bits.
template <typename Model>
bool AcceptTrial(const Model& model, const State& trial, const Neighbourhood& nb, const double* w,
                 double cost, double predicted, bool cost_first, Normal<Model>* trial_ne) {
  const auto lowers = [cost](double c) { return std::isfinite(c) && cost - c > 0.0; };
  if (!(predicted > 0.0)) return false;
  if (cost_first && !lowers(CostOnly<Model::M>(trial, nb, w))) return false;
  *trial_ne = Evaluate(model, trial, nb, w);
  return lowers(trial_ne->cost);
}

// cost_at[i % (kStallWindow + 1)]: the cost when iteration i began.
using CostHistory = std::array<double, kStallWindow + 1>;

// Out of iterations, or every step rejected up to kMaxDamping: if the cost has not fallen by
// more than kStallWindow * cost_tolerance of itself over the last kStallWindow iterations, the
// solve sits at its floor (quantised or rounded data leave no measurable descent).
inline bool Stalled(const CostHistory& cost_at, int iterations, double cost,
                    double cost_tolerance) {
  if (iterations < kStallWindow) return false;
  const double before = cost_at[(iterations - kStallWindow) % (kStallWindow + 1)];
  return before - cost <= kStallWindow * cost_tolerance * cost;
}

// Levenberg-Marquardt as documented in fit.h, step 5. With target_cost >= 0 the solve gives up
// (not converged) as soon as, at a new linearisation, even the undamped Gauss-Newton model
// predicts a cost above target_cost: kAuto's free refinement is only kept below that cost.
template <typename Model>
LmResult SolveLm(const Model& model, const Neighbourhood& nb, const double* w,
                 const FitOptions& options, int max_iterations, double lambda0, State* state,
                 double target_cost = -1.0) {
  using Vec = typename Model::Vec;
  using Mat = typename ScaledSystem<Model>::Mat;
  const Vec inv_scale = Model::Scales(nb.rho).cwiseInverse();
  const double exact_cost = ExactCost(nb, w);
  LmResult result;
  auto stop = [&result](SolverExit why, bool converged) {
    result.exit = why;
    result.converged = converged;
    return result;
  };
  Normal<Model> ne = Evaluate(model, *state, nb, w);
  if (!std::isfinite(ne.cost)) return stop(SolverExit::kNonFinite, false);
  if (!(ne.cost > exact_cost)) return stop(SolverExit::kConvergedExact, true);
  CostHistory cost_at{};
  double lambda = lambda0, nu = 2.0;
  bool fresh = true;  // `ne` is a new linearisation (start, or an accepted step).
  bool cost_first = false;  // The last step was rejected: test the next one's cost alone first.
  ScaledSystem<Model> sys;
  while (result.iterations < max_iterations) {
    cost_at[result.iterations % (kStallWindow + 1)] = ne.cost;
    ++result.iterations;
    if (fresh) {
      sys.Linearize(ne, inv_scale);
      double decrement = 0.0;
      if (sys.NewtonDecrement(&decrement)) {
        if (decrement <= options.gradient_tolerance * ne.cost)
          return stop(SolverExit::kConvergedGradient, true);
        if (target_cost >= 0.0 && ne.cost - decrement > target_cost)
          return stop(SolverExit::kTargetOutOfReach, false);
      }
      fresh = false;
    }
    Mat H = sys.As;
    H.diagonal() += lambda * sys.D;
    Eigen::LLT<Mat> llt(H);
    if (llt.info() != Eigen::Success) {
      DampingAfterReject(&lambda, &nu);
      continue;
    }
    const Vec step_s = llt.solve(-sys.bs);
    if (!step_s.allFinite()) return stop(SolverExit::kNonFinite, false);
    if (step_s.cwiseAbs().maxCoeff() <= options.step_tolerance)
      return stop(SolverExit::kConvergedStep, true);
    // Decrease the (damped Gauss-Newton) model predicts for this step: delta^T A delta +
    // 2 lambda delta^T D delta = -b^T delta + lambda delta^T D delta.
    const double predicted = step_s.dot(lambda * sys.D.cwiseProduct(step_s) - sys.bs);
    const State trial = model.Update(*state, inv_scale.cwiseProduct(step_s));
    Normal<Model> trial_ne;
    const bool accepted =
        AcceptTrial(model, trial, nb, w, ne.cost, predicted, cost_first, &trial_ne);
    cost_first = !accepted;
    if (!accepted) {
      DampingAfterReject(&lambda, &nu);
      if (!(lambda < kMaxDamping)) break;  // No step of any length lowers the cost: Stalled().
      continue;
    }
    const double actual = ne.cost - trial_ne.cost;
    const double old_cost = ne.cost;
    *state = trial;
    ne = trial_ne;
    fresh = true;
    DampingAfterAccept(actual / predicted, &lambda, &nu);
    if (ne.cost <= exact_cost) return stop(SolverExit::kConvergedExact, true);
    if (actual <= options.cost_tolerance * old_cost) return stop(SolverExit::kConvergedCost, true);
  }
  if (Stalled(cost_at, result.iterations, ne.cost, options.cost_tolerance))
    return stop(SolverExit::kStalled, true);
  return stop(SolverExit::kMaxIterations, false);
}

// --- Weights (IROS 2011) ----------------------------------------------------------------------

template <int M>
void ComputeVariances(const State& s, const Neighbourhood& nb, const Eigen::Matrix3d* cov,
                      double* variance) {
  for (size_t i = 0; i < nb.n; ++i) {
    const PointTerms t = Terms<M>(s, nb.q[i]);
    const Eigen::Vector3d gw = s.R * t.g;  // de/dp in the world frame.
    variance[i] = std::max(gw.dot(cov[i] * gw), kMinResidualVariance);
  }
}

// One model's solve, weighted in two rounds when asked (weights from the start, then from the
// first solution).
// `kernel` (kRay's weights around the vertex, or null) multiplies every weight.
template <typename Model>
LmResult Solve(const Model& model, const Neighbourhood& nb, const Eigen::Matrix3d* cov,
               const FitOptions& options, int max_iterations, double lambda0, double* weights,
               State* state, double target_cost = -1.0, const double* kernel = nullptr) {
  // The target applies to the unweighted cost only (weights change between the rounds).
  if (!options.weighted)
    return SolveLm(model, nb, kernel, options, max_iterations, lambda0, state, target_cost);
  LmResult total;
  for (int round = 0; round < 2; ++round) {
    ComputeVariances<Model::M>(*state, nb, cov, weights);
    for (size_t i = 0; i < nb.n; ++i) weights[i] = (kernel ? kernel[i] : 1.0) / weights[i];
    const LmResult r = SolveLm(model, nb, weights, options, max_iterations, lambda0, state);
    total.iterations += r.iterations;
    total.converged = r.converged;
    total.exit = r.exit;
  }
  return total;
}

}  // namespace trailpatch::fit_internal
