// Step 5 of kRay without Levenberg-Marquardt (surface_order 3, 4), and the start of the
// paraboloid's solve (2): the jet of the surface where the viewing ray meets it (fit.h, step 5,
// kRay), its robust second pass (FitOptions::robust_c) and the kernel weights about the vertex.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "trailpatch/patch/fit_internal.h"

namespace trailpatch::fit_internal {
namespace {

constexpr int kMaxP = 6 + kMaxHigherTerms;
// Terms: 1/2 x^2, x y, 1/2 y^2, x, y, 1, then the monomials of State::a.
constexpr int kEx[kMaxP] = {2, 1, 0, 1, 0, 0, 3, 2, 1, 0, 4, 3, 2, 1, 0};
constexpr int kEy[kMaxP] = {0, 1, 2, 0, 1, 0, 0, 1, 2, 3, 0, 1, 2, 3, 4};
constexpr double kF[kMaxP] = {0.5, 1, 0.5, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
using Basis = Eigen::Matrix<double, kMaxP, 1>;
// Newton's iterations for the ray's crossing, and its stop (relative step).
constexpr int kMaxCrossingIterations = 8;
constexpr double kCrossingTolerance = 1e-12;

Basis BasisAt(const Eigen::Vector3d& p) {
  const double x = p.x(), y = p.y(), xx = x * x, xy = x * y, yy = y * y;
  Basis phi;
  phi.head<6>() << 0.5 * xx, xy, 0.5 * yy, x, y, 1.0;
  phi.tail<kMaxHigherTerms>() << xx * x, xx * y, x * yy, yy * y, xx * xx, xx * xy, xx * yy,
      xy * yy, yy * yy;
  return phi;
}

double IntPow(double b, int e) {
  double r = 1.0;
  for (int i = 0; i < e; ++i) r *= b;
  return r;
}

// g and its first and second derivatives at (x, y), scaled coordinates.
struct JetValue {
  double g = 0, gx = 0, gy = 0, gxx = 0, gxy = 0, gyy = 0;
};

// The graph z = g(x, y) of the jet's P terms (coordinates scaled by 1/rho).
struct PolynomialJet {
  Basis sol = Basis::Zero();
  int P = 6;
  JetValue At(double x, double y) const {
    JetValue j;
    for (int t = 0; t < P; ++t) {
      const int ex = kEx[t], ey = kEy[t];
      const double c = kF[t] * sol[t];
      j.g += c * IntPow(x, ex) * IntPow(y, ey);
      if (ex > 0) j.gx += c * ex * IntPow(x, ex - 1) * IntPow(y, ey);
      if (ey > 0) j.gy += c * ey * IntPow(x, ex) * IntPow(y, ey - 1);
      if (ex > 1) j.gxx += c * ex * (ex - 1) * IntPow(x, ex - 2) * IntPow(y, ey);
      if (ex > 0 && ey > 0) j.gxy += c * ex * ey * IntPow(x, ex - 1) * IntPow(y, ey - 1);
      if (ey > 1) j.gyy += c * ey * (ey - 1) * IntPow(x, ex) * IntPow(y, ey - 2);
    }
    return j;
  }
};

// The weighted least-squares jet of its P terms from the normal equations (A, v); false: not
// determined (a pivot ratio below 1e-12).
bool SolveJet(const Eigen::Matrix<double, kMaxP, kMaxP>& A, const Basis& v, PolynomialJet* jet) {
  auto solve = [&](auto size) {
    constexpr int S = decltype(size)::value;
    const Eigen::LDLT<Eigen::Matrix<double, S, S>> ldlt(A.template topLeftCorner<S, S>());
    const Eigen::Matrix<double, S, 1> piv = ldlt.vectorD().cwiseAbs();
    if (ldlt.info() != Eigen::Success || !(piv.minCoeff() > 1e-12 * piv.maxCoeff())) return false;
    jet->sol.template head<S>() = ldlt.solve(v.template head<S>());
    return jet->sol.allFinite();
  };
  return jet->P == kMaxP ? solve(std::integral_constant<int, kMaxP>())
         : jet->P == 10  ? solve(std::integral_constant<int, 10>())
                         : solve(std::integral_constant<int, 6>());
}

// Newton for the parameter s of the ray o + s u (scaled jet frame) where it meets the graph,
// from s0; false when it does not converge or the crossing is off the data (farther than
// their own extent from the start).
bool CrossRay(const PolynomialJet& jet, const Eigen::Vector3d& o, const Eigen::Vector3d& u,
              double s0, double* s_out) {
  double s = s0;
  bool hit = false;
  for (int it = 0; it < kMaxCrossingIterations && !hit; ++it) {
    const Eigen::Vector3d at = o + s * u;
    const JetValue j = jet.At(at.x(), at.y());
    const double f = j.g - at.z(), df = j.gx * u.x() + j.gy * u.y() - u.z();
    if (!(std::abs(df) > kCrossingTolerance)) return false;
    const double ds = -f / df;
    s += ds;
    hit = std::abs(ds) <= kCrossingTolerance * std::max(1.0, std::abs(s));
  }
  if (!hit || !(std::abs(s - s0) <= 3.0) || !std::isfinite(s)) return false;
  *s_out = s;
  return true;
}

}  // namespace

// The jet of the surface, a graph z = g(x, y) in `frame` about `origin` (centred coordinates)
// fitted to the points by weighted linear least squares (g the quadric plus the higher-order
// terms of surface_order; coordinates scaled by 1/rho; Cazals & Pouget 2005, "Estimating
// differential quantities using polynomial fitting of osculating jets"), and its osculating
// paraboloid where the ray meets it (Newton from the crossing of `guess`). The state's
// higher-order terms are zero (covariance.cc's SeedHigherTerms gives them in the patch's frame).
// Keeps `guess` (false) when the fit or the crossing is not determined. A graph in a frame tilted
// by t from the surface's tangent plane is not a polynomial (a tilted paraboloid's series does
// not end), so the jet is off by O(t) of the truncated terms: RayJetPass fits it twice, in the
// PCA frame, then in the first jet's tangent frame at its vertex (exact for a paraboloid to
// O(t^2)). With `residuals` (n of them): z - g at each point [m].
bool JetAtRay(const Neighbourhood& nb, const double* w, int surface_order,
              const Eigen::Vector3d& ray, const Eigen::Matrix3d& frame,
              const Eigen::Vector3d& origin, State* guess, double* residuals) {
  PolynomialJet jet;
  jet.P = 6 + kHigherTerms[std::clamp(surface_order, 2, 4)];  // Terms used.
  const double rho = nb.rho;
  Eigen::Matrix<double, kMaxP, kMaxP> A = Eigen::Matrix<double, kMaxP, kMaxP>::Zero();
  Basis v = Basis::Zero();
  // With `residuals`: each point's basis row and height, kept for them.
  Eigen::Matrix<double, Eigen::Dynamic, kMaxP + 1, Eigen::RowMajor> rows(residuals ? nb.n : 0,
                                                                       kMaxP + 1);
  for (size_t i = 0; i < nb.n; ++i) {
    const Eigen::Vector3d p = frame.transpose() * (nb.q[i] - origin) / rho;
    const Basis phi = BasisAt(p);
    if (residuals) {
      rows.row(i).head<kMaxP>() = phi.transpose();
      rows(i, kMaxP) = p.z();
    }
    const double wi = w ? w[i] : 1.0;
    AddOuterUpper<kMaxP>(&A, phi, wi);
    v.noalias() += (wi * p.z()) * phi;
  }
  Symmetrize<kMaxP>(&A);
  if (!SolveJet(A, v, &jet)) return false;
  const Eigen::Vector3d o = frame.transpose() * (nb.viewpoint_c - origin) / rho;
  const Eigen::Vector3d u = frame.transpose() * ray;
  const double s0 = (frame.transpose() * (guess->c - origin) / rho - o).dot(u);
  double s = s0;
  if (!CrossRay(jet, o, u, s0, &s)) return false;
  const Eigen::Vector3d at = o + s * u;
  const JetValue j = jet.At(at.x(), at.y());
  if (residuals) {
    // z - g at each point (the same basis as the fit; unused terms have sol 0): [m].
    Eigen::Map<Eigen::VectorXd> e(residuals, nb.n);
    e.noalias() = rows.col(kMaxP) - rows.leftCols<kMaxP>() * jet.sol;
    e *= rho;
  }
  State osculating;
  Osculate(frame, j.gx, j.gy, j.gxx / rho, j.gxy / rho, j.gyy / rho, &osculating);
  osculating.c = origin + frame * (rho * at);
  if (!osculating.k.allFinite() || !osculating.R.allFinite() || !osculating.c.allFinite())
    return false;
  *guess = osculating;
  return true;
}

void TukeyWeights(double c, const double* base, size_t n, double* e) {
  SmallBuffer<double> a(n);
  for (size_t i = 0; i < n; ++i) a[i] = std::abs(e[i]);
  std::nth_element(a.data(), a.data() + n / 2, a.data() + n);
  const double scale = c * 1.4826 * a[n / 2];
  for (size_t i = 0; i < n; ++i) {
    const double b = base ? base[i] : 1.0;
    if (!(scale > 0.0)) {
      e[i] = b;
      continue;
    }
    const double t = e[i] / scale;
    e[i] = std::abs(t) < 1.0 ? b * (1.0 - t * t) * (1.0 - t * t) : 0.0;
  }
}

void RayKernel::CentreOn(const Neighbourhood& nb, const Eigen::Vector3d& a) const {
  const double inv = 1.0 / (2.0 * ray_kernel_m * ray_kernel_m);
  for (size_t i = 0; i < nb.n; ++i) weights[i] = std::exp(-(nb.q[i] - a).squaredNorm() * inv);
}

bool RayJetPass(const Neighbourhood& nb, const FitOptions& options, const Eigen::Vector3d& ray,
                const RayKernel& kernel, State* guess) {
  const State step4 = *guess;
  // robust_c: the second jet's weights also get Tukey's biweight of the first jet's residuals.
  const bool robust = options.robust_c > 0.0 && options.surface_order > 2;
  SmallBuffer<double> jet_w(robust ? nb.n : 0);  // First the residuals, then the weights.
  if (!JetAtRay(nb, kernel.weights, options.surface_order, ray, step4.R, step4.c, guess,
                robust ? jet_w.data() : nullptr))
    return false;
  if (kernel.weights) kernel.CentreOn(nb, guess->c);
  if (robust) TukeyWeights(options.robust_c, kernel.weights, nb.n, jet_w.data());
  if (options.surface_order <= 2) return false;
  // Again in the first jet's tangent frame at its vertex (JetAtRay: the tilt's error).
  const State first = *guess;
  const bool solved = JetAtRay(nb, robust ? jet_w.data() : kernel.weights, options.surface_order,
                               ray, first.R, first.c, guess);
  if (!solved) *guess = first;  // Then the paraboloid's solve from the first jet.
  return solved;
}

}  // namespace trailpatch::fit_internal
