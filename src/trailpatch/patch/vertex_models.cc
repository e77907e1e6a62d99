// Step 5 by Levenberg-Marquardt: the line model first (SPL's "ccon", well conditioned), then,
// for kFree and kAuto, the free vertex where the data ask for it (kAuto: an F test of the two
// extra parameters; fit.h, step 5, "Centre").
#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/patch/fit_internal.h"
#include "trailpatch/patch/lm_solver.h"
#include "trailpatch/patch/vertex_models.h"

namespace trailpatch::fit_internal {
namespace {

// Damping of kAuto's probe step: Gauss-Newton, regularised just enough to factor a gauge
// direction.
constexpr double kProbeDamping = 1e-9;
// A curvature below tol, or below this fraction of the other one (a cylinder's axis seen through
// the line solution's error), leaves the vertex fixed along that axis.
constexpr double kMinSlideCurvatureRatio = 0.05;

// The free model at the line solution `s`: it does not slide the vertex along an axis whose
// curvature is not determined, nor turn about z when the patch is circular (gauge freedoms).
FreeModel FreeModelAt(const State& s, const FitOptions& options, double rho) {
  FreeModel free_model;
  free_model.rho = rho;
  const double kbig = s.k.cwiseAbs().maxCoeff();
  const double slide_min =
      std::max(options.curvature_tolerance_per_m, kMinSlideCurvatureRatio * kbig);
  free_model.slide_x = std::abs(s.k.x()) >= slide_min;
  free_model.slide_y = std::abs(s.k.y()) >= slide_min;
  free_model.spin = std::abs(s.k.x() - s.k.y()) >= options.curvature_tolerance_per_m;
  return free_model;
}

// kAuto's F test of the free vertex's two extra parameters over n points.
struct FTest {
  double dof;  // n - 8.
  double min_f;
  // ((RSS_line - RSS_free) / 2) / (RSS_free / dof).
  double F(double rss_line, double rss_free) const {
    const double gain = std::max(0.0, rss_line - rss_free);
    return rss_free > 0.0 ? 0.5 * gain * dof / rss_free
                          : (gain > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
  }
  bool Passes(double rss_line, double rss_free) const { return F(rss_line, rss_free) >= min_f; }
};

// Probe: one Gauss-Newton step of the free model from the line solution predicts the cost it
// can remove; the refinement is worth trying when that is significant. (The prediction, not the
// probe point's actual cost: near-spherical patches need several damped steps along the turn
// about the centre of curvature, where a full step overshoots.)
bool ProbeSuggestsFree(const FreeModel& free_model, const State& s, const Neighbourhood& nb,
                       const double* w, const FTest& test) {
  const Normal<FreeModel> ne = Evaluate(free_model, s, nb, w);
  const FreeModel::Vec scale = FreeModel::Scales(nb.rho);
  const FreeModel::Vec inv_scale = scale.cwiseInverse();
  Eigen::Matrix<double, 8, 8> As = inv_scale.asDiagonal() * ne.A * inv_scale.asDiagonal();
  const FreeModel::Vec bs = inv_scale.cwiseProduct(ne.b);
  // (As.trace(), not ScaledSystem's D.sum(): the same floor up to the order of the sum.)
  const FreeModel::Vec D =
      As.diagonal().cwiseMax(kDampingFloor * std::max(As.trace(), 1e-300) / 8);
  As.diagonal() += kProbeDamping * D;
  const Eigen::LLT<Eigen::Matrix<double, 8, 8>> llt(As);
  if (llt.info() != Eigen::Success) return false;
  const FreeModel::Vec step_s = llt.solve(-bs);
  const double predicted = -step_s.dot(bs);
  return step_s.allFinite() && test.Passes(ne.cost, ne.cost - predicted);
}

// The free refinement from the line solution `s` (kFree always keeps it; kAuto only when it
// converges within max_center_offset_ratio of the centroid's axis and passes the F test).
void RefineFreeVertex(const Neighbourhood& nb, const Eigen::Matrix3d* cov,
                      const FitOptions& options, double* weights, State* s, Step5Result* out) {
  const FreeModel free_model = FreeModelAt(*s, options, nb.rho);
  const double* w = options.weighted ? weights : nullptr;
  const FTest test{static_cast<double>(nb.n) - 8.0, options.free_center_min_f};
  const bool is_auto = options.center == CenterMode::kAuto;
  bool attempt = options.center == CenterMode::kFree;
  if (is_auto && out->converged) attempt = ProbeSuggestsFree(free_model, *s, nb, w, test);
  if (!attempt) return;
  State free_state = *s;
  // kAuto keeps the refinement only if its F passes, i.e. below this cost: a solve whose own
  // Gauss-Newton model no longer reaches it is crawling along the turn about the centre of
  // curvature for nothing (smooth, filtered real data), and stops.
  const double target =
      is_auto ? CostOnly(*s, nb, w) / (1.0 + 2.0 * options.free_center_min_f / test.dof) : -1.0;
  const LmResult free = Solve(free_model, nb, cov, options, options.max_free_iterations,
                              kFreeInitialDamping, weights, &free_state, target);
  out->iterations += free.iterations;
  bool accept = options.center == CenterMode::kFree;
  if (!accept && free.converged) {
    const Eigen::Vector3d o = free_state.R.transpose() * (-free_state.c);  // Centroid, local.
    const bool offset_ok = o.head<2>().norm() <= options.max_center_offset_ratio * nb.rho;
    accept = offset_ok && test.Passes(CostOnly(*s, nb, w), CostOnly(free_state, nb, w));
  }
  if (!accept) return;
  *s = free_state;
  out->on_line = false;
  out->converged = free.converged;
  out->exit = free.exit;
}

}  // namespace

Step5Result SolveVertexModels(const Neighbourhood& nb, const Eigen::Matrix3d* cov,
                              const FitOptions& options, const Eigen::Vector3d& line_direction,
                              double* weights, const double* kernel, State* s) {
  Step5Result out;
  const LmResult line = Solve(LineModel{line_direction}, nb, cov, options, options.max_iterations,
                              kLineInitialDamping, weights, s, -1.0, kernel);
  out.iterations = line.iterations;
  out.converged = line.converged;
  out.exit = line.exit;
  const bool on_ray = options.center == CenterMode::kRay;
  if (options.center != CenterMode::kCentroidLine && !on_ray && nb.n > 8)
    RefineFreeVertex(nb, cov, options, weights, s, &out);
  return out;
}

}  // namespace trailpatch::fit_internal
