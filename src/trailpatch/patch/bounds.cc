// Steps 7-9 of the patch fit (fit.h): the bounds from the points' second moments, the Euclidean
// residual and the coverage grid, on the fit's centred points and, for any patch and points, in
// the public functions of fit.h; and the step 7 quantiles.
#include <algorithm>
#include <array>
#include <cmath>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/patch/fit_internal.h"

namespace trailpatch {
namespace fit_internal {
namespace {

// Local-frame coverage on points given through a functor returning u.
template <typename LocalU>
Coverage CoverageImpl(const Patch& patch, size_t n, const LocalU& local_u, int cells_per_axis,
                      int min_points) {
  Coverage cov;
  const int N = std::clamp(cells_per_axis, 1, kMaxCoverageCells);
  const double dx = patch.d.x(), dy = patch.d.y();
  if (!(dx > 0.0) || !(dy > 0.0)) return cov;
  std::array<int, kMaxCoverageCells * kMaxCoverageCells> count{};
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d u = local_u(i);
    const double fx = (u.x() + dx) / (2.0 * dx), fy = (u.y() + dy) / (2.0 * dy);
    if (!(fx >= 0.0 && fx <= 1.0 && fy >= 0.0 && fy <= 1.0)) continue;
    const int ix = std::min(N - 1, static_cast<int>(fx * N));
    const int iy = std::min(N - 1, static_cast<int>(fy * N));
    ++count[iy * N + ix];
  }
  for (int iy = 0; iy < N; ++iy) {
    for (int ix = 0; ix < N; ++ix) {
      const Eigen::Vector2d centre(((ix + 0.5) / N * 2.0 - 1.0) * dx,
                                   ((iy + 0.5) / N * 2.0 - 1.0) * dy);
      if (!patch.Contains(centre)) continue;
      ++cov.cells;
      if (count[iy * N + ix] >= min_points) ++cov.good_cells;
    }
  }
  cov.fraction = cov.cells > 0 ? static_cast<double>(cov.good_cells) / cov.cells : 0.0;
  return cov;
}

}  // namespace

Eigen::Vector2d FitBounds(const State& s, const Neighbourhood& nb, BoundaryType boundary,
                          double probability) {
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < nb.n; ++i) {
    const Eigen::Vector2d u = (s.R.transpose() * (nb.q[i] - s.c)).head<2>();
    S.noalias() += u * u.transpose();
  }
  S /= static_cast<double>(nb.n);
  switch (boundary) {
    case BoundaryType::kRectangle: {
      const double z = RectangleQuantile(probability);
      return {z * std::sqrt(S(0, 0)), z * std::sqrt(S(1, 1))};
    }
    case BoundaryType::kCircle: {
      const double r = std::sqrt(EllipseQuantile(probability) * 0.5 * S.trace());
      return {r, r};
    }
    case BoundaryType::kEllipse:
    default: {
      const double q2 = EllipseQuantile(probability);
      return {std::sqrt(q2 * S(0, 0)), std::sqrt(q2 * S(1, 1))};
    }
  }
}

void FitResiduals(const State& s, const Neighbourhood& nb, const FitOptions& options,
                  PatchFit* fit) {
  const size_t n = nb.n;
  double alg = 0.0, euc = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const PointTerms t = Terms(s, nb.q[i]);
    alg += t.e * t.e;
    const double dist = DistanceToParaboloid(s.k, t.q);
    euc += dist * dist;
  }
  fit->algebraic_rms_m = std::sqrt(alg / n);
  fit->residual_rms_m = std::sqrt(euc / n);
  const Coverage coverage = CoverageImpl(
      fit->patch, n,
      [&](size_t i) { return Eigen::Vector2d((s.R.transpose() * (nb.q[i] - s.c)).head<2>()); },
      options.coverage_cells_per_axis, options.coverage_min_points_per_cell);
  fit->coverage = coverage.fraction;
  fit->coverage_good_cells = coverage.good_cells;
  fit->coverage_cells = coverage.cells;
}

}  // namespace fit_internal


double EuclideanResidualRms(const Patch& patch, const Eigen::Vector3d* points, size_t n) {
  if (n == 0) return 0.0;
  const Eigen::Matrix3d Rt = patch.Rotation().transpose();
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double d = DistanceToParaboloid(patch.k, Rt * (points[i] - patch.c));
    sum += d * d;
  }
  return std::sqrt(sum / n);
}

Coverage ComputeCoverage(const Patch& patch, const Eigen::Vector3d* points, size_t n,
                         int cells_per_axis, int min_points_per_cell) {
  const Eigen::Matrix3d Rt = patch.Rotation().transpose();
  return fit_internal::CoverageImpl(
      patch, n, [&](size_t i) { return Eigen::Vector2d((Rt * (points[i] - patch.c)).head<2>()); },
      cells_per_axis, min_points_per_cell);
}

double EllipseQuantile(double probability) { return -2.0 * std::log1p(-probability); }

double RectangleQuantile(double probability) {
  // Solve erf(z / sqrt 2) = P by Newton's method from z = 2 (the function is concave for z > 0,
  // so the iterates decrease monotonically to the root).
  double z = 2.0;
  for (int i = 0; i < 60; ++i) {
    const double f = std::erf(z / std::sqrt(2.0)) - probability;
    const double df = std::sqrt(2.0 / kPi) * std::exp(-0.5 * z * z);
    const double next = z - f / df;
    if (!(next > 0.0)) {
      z *= 0.5;
      continue;
    }
    if (std::abs(next - z) <= 1e-15 * z) return next;
    z = next;
  }
  return z;
}

}  // namespace trailpatch
