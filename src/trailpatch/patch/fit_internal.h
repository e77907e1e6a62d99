// Internal to the patch fit (fit.h steps 1-10): the types and helpers its files share. Not part of
// the public interface: include it only from src/trailpatch/patch/*.cc.
//
// The fit is split by concept:
//   fit.cc            the whole fit: steps 1 and 5-10 in order (FitCentred), public entry points
//   initial_guess.cc  steps 2-4: depth jump, PCA frame, quadric graph, osculating guess
//   lm_solver.h       step 5's Levenberg-Marquardt solver and its weighted rounds (IROS 2011)
//   vertex_models.h   step 5's parametrisations: the line model (SPL's "ccon", kRay) and the free
//                     vertex; vertex_models.cc chooses between them (kAuto's F test)
//   ray_jet.cc        step 5 of kRay: the jet where the ray meets the surface, its robust pass
//   bounds.cc         steps 7-9: bounds, Euclidean residual, coverage (and the step 7 quantiles)
//   covariance.cc     step 10
//   fit_options.cc    the options' Check bodies and the enums' names
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "trailpatch/patch/fit.h"
#include "trailpatch/patch/fit_option_tables.h"

namespace trailpatch::fit_internal {

constexpr size_t kStackPoints = 64;
constexpr int kMaxCoverageCells = kMaxCoverageCellsPerAxis;  // FitOptionsTable() enforces it.
// [m^2] Floor of a residual's first-order variance (weights and step 10): a point exactly on a
// ridge of zero gradient must not get an infinite weight.
constexpr double kMinResidualVariance = 1e-30;

inline bool Fail(std::string* why, const std::string& what) {
  if (why) *why = what;
  return false;
}

// A buffer that lives on the stack for the usual neighbourhood sizes (n_f = 50).
template <typename T>
class SmallBuffer {
 public:
  explicit SmallBuffer(size_t n) {
    if (n > kStackPoints) heap_.resize(n);
    data_ = n > kStackPoints ? heap_.data() : stack_.data();
  }
  T* data() { return data_; }
  T& operator[](size_t i) { return data_[i]; }

 private:
  std::array<T, kStackPoints> stack_;
  std::vector<T> heap_;
  T* data_;
};

// Higher-order terms of the local surface (FitOptions::surface_order): z = 1/2 (kx x^2 + ky y^2)
// + sum_k a_k m_k(x, y) over the monomials of Monomials() below: the cubic ones first, then the
// quartic ones, each degree in decreasing powers of x.
constexpr int kMaxHigherTerms = 9;
constexpr int kHigherTerms[5] = {0, 0, 0, 4, 9};  // By surface order.
using HigherTerms = Eigen::Matrix<double, kMaxHigherTerms, 1>;

// The fit state in centred coordinates (c relative to the centroid m).
struct State {
  Eigen::Vector2d k = Eigen::Vector2d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  HigherTerms a = HigherTerms::Zero();  // Only the first kHigherTerms[order] are used.
};

// The centred neighbourhood and what steps 1-3 learnt about it.
struct Neighbourhood {
  const Eigen::Vector3d* q = nullptr;  // Centred points.
  size_t n = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();   // Centroid (world).
  Eigen::Vector3d viewpoint_c = Eigen::Vector3d::Zero();  // Viewpoint, centred.
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();      // PCA frame, z = n0.
  Eigen::Vector3d pca_values = Eigen::Vector3d::Zero();   // l0 <= l1 <= l2 [m^2].
  Eigen::Matrix3d pca_vectors = Eigen::Matrix3d::Identity();  // Columns n0, v1, v2.
  double rho = 0.0;  // RMS in-plane radius [m].
};

// Common per-point quantities: local point q, residual e, gradient g = de/dq.
struct PointTerms {
  Eigen::Vector3d q;
  Eigen::Vector3d g;
  double e;
};

// M higher-order terms (0: the paraboloid alone, 4: cubic, 9: cubic and quartic).
template <int M = 0>
inline PointTerms Terms(const State& s, const Eigen::Vector3d& p) {
  PointTerms t;
  t.q.noalias() = s.R.transpose() * (p - s.c);
  const double x = t.q.x(), y = t.q.y();
  t.e = 0.5 * (s.k.x() * x * x + s.k.y() * y * y) - t.q.z();
  t.g = {s.k.x() * x, s.k.y() * y, -1.0};
  if constexpr (M >= 4) {
    const double xx = x * x, xy = x * y, yy = y * y;
    const double* a = s.a.data();
    t.e += (a[0] * x + a[1] * y) * xx + (a[2] * x + a[3] * y) * yy;
    t.g.x() += 3.0 * a[0] * xx + 2.0 * a[1] * xy + a[2] * yy;
    t.g.y() += a[1] * xx + 2.0 * a[2] * xy + 3.0 * a[3] * yy;
    if constexpr (M >= 9) {
      t.e += (a[4] * xx + a[5] * xy + a[6] * yy) * xx + (a[7] * xy + a[8] * yy) * yy;
      t.g.x() += (4.0 * a[4] * xx + 3.0 * a[5] * xy + 2.0 * a[6] * yy) * x + a[7] * yy * y;
      t.g.y() += a[5] * xx * x + (2.0 * a[6] * xx + 3.0 * a[7] * xy + 4.0 * a[8] * yy) * y;
    }
  }
  return t;
}

// The first M monomials x^i_k y^j_k at the local point q (d e / d a_k).
template <int M>
inline void Monomials(const Eigen::Vector3d& q, double* m) {
  const double x = q.x(), y = q.y(), xx = x * x, xy = x * y, yy = y * y;
  if constexpr (M >= 4) {
    m[0] = xx * x;
    m[1] = xx * y;
    m[2] = x * yy;
    m[3] = yy * y;
  }
  if constexpr (M >= 9) {
    m[4] = xx * xx;
    m[5] = xx * xy;
    m[6] = xx * yy;
    m[7] = xy * yy;
    m[8] = yy * yy;
  }
}

// A += w j j^T on the upper triangle only (half the work of Eigen's dense outer product, which
// also does not inline at these sizes); Symmetrize() copies it down once per pass.
template <int N>
inline void AddOuterUpper(Eigen::Matrix<double, N, N>* A, const Eigen::Matrix<double, N, 1>& j,
                          double w) {
  for (int c = 0; c < N; ++c) {
    const double wc = w * j[c];
    for (int r = 0; r <= c; ++r) (*A)(r, c) += wc * j[r];
  }
}

template <int N>
inline void Symmetrize(Eigen::Matrix<double, N, N>* A) {
  for (int c = 0; c < N; ++c)
    for (int r = c + 1; r < N; ++r) (*A)(r, c) = (*A)(c, r);
}

// --- Steps 2-4 (initial_guess.cc) -------------------------------------------------------------

// Step 2: kDepthJump or kOk.
FitStatus DepthJump(const Neighbourhood& nb, const FitOptions& options);
// The osculating paraboloid of a graph z = g(x, y) in the frame R0 (Step 4): k and R from the
// slopes (d, e) = grad g and the Hessian [a b; b c] of g at the point (shape operator I^-1 II).
void Osculate(const Eigen::Matrix3d& R0, double d, double e, double a, double b, double c,
              State* guess);
// Steps 2-4 on centred points: PCA frame, rho, and the osculating initial guess: over the
// centroid, or (`ray`, a unit direction from the viewpoint) where that ray first meets the
// quadric graph (the closest point of the ray to the centroid when it misses it).
FitStatus Prepare(Neighbourhood* nb, const FitOptions& options, State* guess,
                  const Eigen::Vector3d* ray = nullptr);

// --- Step 5 of kRay (ray_jet.cc) --------------------------------------------------------------

// The jet where `ray` meets the surface (ray_jet.cc says how); false keeps `guess`.
bool JetAtRay(const Neighbourhood& nb, const double* w, int surface_order,
              const Eigen::Vector3d& ray, const Eigen::Matrix3d& frame,
              const Eigen::Vector3d& origin, State* guess, double* residuals = nullptr);
// FitOptions::robust_c: e (n residuals [m]) becomes the weights base_i (1 when base is null)
// times Tukey's biweight (1 - (e_i / (c s))^2)^2, 0 where |e_i| >= c s, s = 1.4826 median |e_i|.
// All residuals 0 (noise-free data the jet describes exactly): the base weights.
void TukeyWeights(double c, const double* base, size_t n, double* e);

// kRay's kernel weights w_i = exp(-|q_i - a|^2 / (2 s^2)) about a vertex a (on the ray), s =
// ray_kernel_m; `weights` is null when there is no kernel.
struct RayKernel {
  double* weights = nullptr;
  double ray_kernel_m = 0.0;
  void CentreOn(const Neighbourhood& nb, const Eigen::Vector3d& a) const;
};

// The jet pass of step 5, kRay: the jet where the ray meets the surface, weighted by the kernel
// about the step-4 guess's vertex. surface_order 3, 4: that is step 5's solution (true). 2 with
// a kernel: the start of the paraboloid's solve (`guess`), the kernel then centred on the jet's
// vertex. Where the jet is not determined, `guess` is left for the paraboloid's solve.
bool RayJetPass(const Neighbourhood& nb, const FitOptions& options, const Eigen::Vector3d& ray,
                const RayKernel& kernel, State* guess);

// --- Step 5: the vertex models (vertex_models.cc) ---------------------------------------------

// How step 5 went: LM iterations over all solves, the exit of the solve that was kept.
struct Step5Result {
  bool converged = true;
  bool on_line = true;  // The vertex stayed on the line (centroid line or ray).
  int iterations = 0;
  SolverExit exit = SolverExit::kNone;
};

// Step 5 by LM from `s`: the line model on `line_direction` (the centroid line, or kRay's ray),
// then, for kFree and kAuto, the free vertex where the data ask for it. `weights`: n doubles
// for the weighted fit (else unused), `kernel` kRay's kernel weights or null.
Step5Result SolveVertexModels(const Neighbourhood& nb, const Eigen::Matrix3d* cov,
                              const FitOptions& options, const Eigen::Vector3d& line_direction,
                              double* weights, const double* kernel, State* s);

// --- Steps 6-9 --------------------------------------------------------------------------------

// Step 6 (fit.cc): the canonical frame and the surface type.
SurfaceType Canonicalize(const Eigen::Vector3d& viewpoint_c, double tolerance, State* s);
// Step 7 (bounds.cc): the half-sizes of `boundary` about the vertex.
Eigen::Vector2d FitBounds(const State& s, const Neighbourhood& nb, BoundaryType boundary,
                          double probability);
// Steps 8-9 (bounds.cc) on the centred points, into `fit`: algebraic and Euclidean RMS, coverage.
void FitResiduals(const State& s, const Neighbourhood& nb, const FitOptions& options,
                  PatchFit* fit);

// --- Step 10 (covariance.cc) ------------------------------------------------------------------

// The covariance of the solution `s` into `fit`: through the line model (`on_line`; for a jet of
// `jet_order` 3 or 4 with its higher-order terms as nuisance unknowns, else jet_order 2) or the
// free model. `spin` false leaves out the turn about the normal (a circular or plane patch's
// gauge freedom).
void FitCovariance(const Neighbourhood& nb, const Eigen::Matrix3d* cov, const FitOptions& options,
                   bool on_line, int jet_order, bool spin, const Eigen::Vector3d& line_direction,
                   const double* kernel, State* s, PatchFit* fit);

}  // namespace trailpatch::fit_internal
