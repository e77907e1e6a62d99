#include "trailpatch/patch/fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "trailpatch/geometry/so3.h"

namespace trailpatch {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kStackPoints = 64;
constexpr int kMaxCoverageCells = 32;  // Per axis; FitOptions::Check enforces it.

bool Fail(std::string* why, const std::string& what) {
  if (why) *why = what;
  return false;
}

// A buffer of doubles that lives on the stack for the usual neighbourhood sizes (n_f = 50).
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

// --- Step 5 parametrisations --------------------------------------------------------------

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
  Eigen::Matrix3d Pivots(const State& s) const {
    const Eigen::Vector3d o = s.R.transpose() * (-s.c);  // Centroid (origin) in the local frame.
    const Eigen::Vector3d P(o.x(), o.y(), 0.5 * (s.k.x() * o.x() * o.x() + s.k.y() * o.y() * o.y()));
    const double cap = 10.0 * rho;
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

template <typename Model>
struct Normal {
  Eigen::Matrix<double, Model::N, Model::N> A;
  typename Model::Vec b;
  double cost = 0.0;
};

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

// Why a solve stopped (fit.h, step 5).
enum class LmExit {
  kStep, kGradient, kCost, kExact, kStalled, kMaxIterations, kNonFinite,
  kHopeless,  // The caller's target cost is out of the quadratic model's reach.
};

struct LmResult {
  bool converged = false;
  int iterations = 0;
  LmExit exit = LmExit::kMaxIterations;
};

constexpr int kStallWindow = 5;  // Iterations over which a cost that no longer falls is a stall.

// Levenberg-Marquardt as documented in fit.h, step 5. With target_cost >= 0 the solve gives up
// (not converged) as soon as, at a new linearisation, even the undamped Gauss-Newton model
// predicts a cost above target_cost: kAuto's free refinement is only kept below that cost.
template <typename Model>
LmResult SolveLm(const Model& model, const Neighbourhood& nb, const double* w,
                 const FitOptions& options, int max_iterations, double lambda0, State* state,
                 double target_cost = -1.0) {
  constexpr int N = Model::N;
  using Vec = typename Model::Vec;
  using Mat = Eigen::Matrix<double, N, N>;
  const Vec scale = Model::Scales(nb.rho);
  const Vec inv_scale = scale.cwiseInverse();
  double w_mean = 1.0;
  if (w) {
    w_mean = 0.0;
    for (size_t i = 0; i < nb.n; ++i) w_mean += w[i];
    w_mean /= static_cast<double>(nb.n);
  }
  const double exact_cost = 1e-28 * static_cast<double>(nb.n) * nb.rho * nb.rho * w_mean;

  LmResult result;
  auto stop = [&result](LmExit why, bool converged) {
    result.exit = why;
    result.converged = converged;
    return result;
  };
  Normal<Model> ne = Evaluate(model, *state, nb, w);
  if (!std::isfinite(ne.cost)) return stop(LmExit::kNonFinite, false);
  if (!(ne.cost > exact_cost)) return stop(LmExit::kExact, true);
  // cost_at[i % (kStallWindow + 1)]: the cost when iteration i began.
  std::array<double, kStallWindow + 1> cost_at{};
  double lambda = lambda0, nu = 2.0;
  bool fresh = true;  // `ne` is a new linearisation (start, or an accepted step).
  bool cost_first = false;  // The last step was rejected: test the next one's cost alone first.
  Mat As;
  Vec bs, D;
  while (result.iterations < max_iterations) {
    cost_at[result.iterations % (kStallWindow + 1)] = ne.cost;
    ++result.iterations;
    if (fresh) {
      // Scaled problem: delta = S^-1 delta_s with S = diag(scale), A_s = S^-1 A S^-1.
      As = inv_scale.asDiagonal() * ne.A * inv_scale.asDiagonal();
      bs = inv_scale.cwiseProduct(ne.b);
      D = As.diagonal();
      const double floor = 1e-12 * std::max(D.sum(), 1e-300) / N;
      D = D.cwiseMax(floor);
      // Stationary: the undamped Gauss-Newton step would remove at most gradient_tolerance of
      // the cost (b^T A^-1 b, the squared Newton decrement; the D floor regularises gauge
      // directions).
      Mat A0 = As;
      A0.diagonal() += 1e-12 * D;
      const Eigen::LLT<Mat> llt0(A0);
      if (llt0.info() == Eigen::Success) {
        const double decrement = bs.dot(llt0.solve(bs));
        if (decrement <= options.gradient_tolerance * ne.cost)
          return stop(LmExit::kGradient, true);
        if (target_cost >= 0.0 && ne.cost - decrement > target_cost)
          return stop(LmExit::kHopeless, false);
      }
      fresh = false;
    }
    Mat H = As;
    H.diagonal() += lambda * D;
    Eigen::LLT<Mat> llt(H);
    if (llt.info() != Eigen::Success) {
      lambda *= nu;
      nu *= 2.0;
      continue;
    }
    const Vec step_s = llt.solve(-bs);
    if (!step_s.allFinite()) return stop(LmExit::kNonFinite, false);
    if (step_s.cwiseAbs().maxCoeff() <= options.step_tolerance) return stop(LmExit::kStep, true);
    // Decrease the (damped Gauss-Newton) model predicts for this step: delta^T A delta +
    // 2 lambda delta^T D delta = -b^T delta + lambda delta^T D delta.
    const double predicted = step_s.dot(lambda * D.cwiseProduct(step_s) - bs);
    const Vec step = inv_scale.cwiseProduct(step_s);
    const State trial = model.Update(*state, step);
    // The normal equations at the trial point usually come in the same pass as its cost (most
    // steps are accepted, so this saves a pass per iteration). After a rejected step the next
    // trial's cost is computed alone first: the kAuto free refinement often rejects many steps
    // in a row while lambda grows, and a cost pass is a fraction of a normal-equations pass.
    // Either way the accepted state, its normal equations and its cost are the same bits.
    // A trial is accepted when the model predicts a decrease and the cost does decrease.
    const auto lowers = [&](double cost) { return std::isfinite(cost) && ne.cost - cost > 0.0; };
    bool accepted = predicted > 0.0 && (!cost_first || lowers(CostOnly<Model::M>(trial, nb, w)));
    Normal<Model> trial_ne;
    if (accepted) {
      trial_ne = Evaluate(model, trial, nb, w);
      accepted = lowers(trial_ne.cost);
    }
    cost_first = !accepted;
    if (accepted) {
      const double actual = ne.cost - trial_ne.cost;
      const double gain = actual / predicted;
      const double old_cost = ne.cost;
      *state = trial;
      ne = trial_ne;
      fresh = true;
      const double g3 = (2.0 * gain - 1.0) * (2.0 * gain - 1.0) * (2.0 * gain - 1.0);
      lambda *= std::max(1.0 / 3.0, 1.0 - g3);
      nu = 2.0;
      if (ne.cost <= exact_cost) return stop(LmExit::kExact, true);
      if (actual <= options.cost_tolerance * old_cost) return stop(LmExit::kCost, true);
    } else {
      lambda *= nu;
      nu *= 2.0;
      if (!(lambda < 1e32)) break;  // No step of any length lowers the cost: see below.
    }
  }
  // Out of iterations, or every step rejected up to lambda = 1e32. If the cost has not fallen
  // by more than kStallWindow * cost_tolerance of itself over the last kStallWindow iterations,
  // the solve sits at its floor (quantised or rounded data leave no measurable descent).
  if (result.iterations >= kStallWindow) {
    const double before = cost_at[(result.iterations - kStallWindow) % (kStallWindow + 1)];
    if (before - ne.cost <= kStallWindow * options.cost_tolerance * ne.cost)
      return stop(LmExit::kStalled, true);
  }
  return stop(LmExit::kMaxIterations, false);
}

// --- Weights (IROS 2011) ----------------------------------------------------------------------

template <int M>
void ComputeVariances(const State& s, const Neighbourhood& nb, const Eigen::Matrix3d* cov,
                      double* variance) {
  for (size_t i = 0; i < nb.n; ++i) {
    const PointTerms t = Terms<M>(s, nb.q[i]);
    const Eigen::Vector3d gw = s.R * t.g;  // de/dp in the world frame.
    variance[i] = std::max(gw.dot(cov[i] * gw), 1e-30);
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

// --- Steps 1-4 ----------------------------------------------------------------------------

// A gap of at least `limit` between consecutive depths, with at least `side` points on each side.
// Without sorting: in buckets of width `limit` over the depth range, two depths of one bucket are
// less than `limit` apart, so such a gap can only lie between one non-empty bucket's largest depth
// and the next non-empty bucket's smallest. With the default gap fraction (a gap must be half the
// range) there are at most three buckets: O(n) instead of a sort of the n depths.
FitStatus DepthJump(const Neighbourhood& nb, const FitOptions& options) {
  const Eigen::Vector3d ray = -nb.viewpoint_c;  // Viewpoint -> centroid.
  const double len = ray.norm();
  if (!(len > 0.0)) return FitStatus::kOk;
  const Eigen::Vector3d v = ray / len;
  SmallBuffer<double> s(nb.n);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < nb.n; ++i) {
    s[i] = nb.q[i].dot(v);
    lo = std::min(lo, s[i]);
    hi = std::max(hi, s[i]);
  }
  const double range = hi - lo;
  const double limit = std::max(options.depth_jump_min_gap_m, options.depth_jump_gap_fraction * range);
  const size_t side = static_cast<size_t>(std::max(1, options.depth_jump_min_side_points));
  if (nb.n < 2 * side || !(range >= limit) || !(limit > 0.0)) return FitStatus::kOk;
  const size_t buckets = static_cast<size_t>(range / limit) + 1;
  if (buckets > nb.n) {  // A tiny gap fraction: sorting is cheaper.
    std::sort(s.data(), s.data() + nb.n);
    for (size_t j = side - 1; j + side < nb.n; ++j)
      if (s[j + 1] - s[j] >= limit) return FitStatus::kDepthJump;
    return FitStatus::kOk;
  }
  struct Bucket {
    double min = std::numeric_limits<double>::infinity();
    double max = -std::numeric_limits<double>::infinity();
    size_t count = 0;
  };
  SmallBuffer<Bucket> b(buckets);  // Default-constructed: empty.
  for (size_t i = 0; i < nb.n; ++i) {
    const size_t k = std::min(buckets - 1, static_cast<size_t>((s[i] - lo) / limit));
    b[k].min = std::min(b[k].min, s[i]);
    b[k].max = std::max(b[k].max, s[i]);
    ++b[k].count;
  }
  size_t below = 0;  // Points in the buckets before the current one.
  double prev_max = 0.0;
  for (size_t k = 0; k < buckets; ++k) {
    if (b[k].count == 0) continue;
    if (below >= side && nb.n - below >= side && b[k].min - prev_max >= limit)
      return FitStatus::kDepthJump;
    below += b[k].count;
    prev_max = b[k].max;
  }
  return FitStatus::kOk;
}

// The osculating paraboloid of a graph z = g(x, y) in the frame R0 (Step 4): k and R from the
// slopes (d, e) = grad g and the Hessian [a b; b c] of g at the point (shape operator I^-1 II).
void Osculate(const Eigen::Matrix3d& R0, double d, double e, double a, double b, double c,
              State* guess) {
  const double W = std::sqrt(1.0 + d * d + e * e);
  const Eigen::Vector3d normal = Eigen::Vector3d(-d, -e, 1.0) / W;
  const double l11 = std::sqrt(1.0 + d * d);
  const double l21 = d * e / l11;
  const double l22 = std::sqrt(std::max(1e-300, 1.0 + e * e - l21 * l21));
  Eigen::Matrix2d L;
  L << l11, 0.0, l21, l22;
  Eigen::Matrix2d II;
  II << a, b, b, c;
  II /= W;
  const Eigen::Matrix2d Linv = L.inverse();
  const Eigen::Matrix2d S = Linv * II * Linv.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es2;
  es2.computeDirect(0.5 * (S + S.transpose()));
  const Eigen::Vector2d v1 = Linv.transpose() * es2.eigenvectors().col(0);
  Eigen::Vector3d t1(v1.x(), v1.y(), d * v1.x() + e * v1.y());
  t1 = (t1 - t1.dot(normal) * normal).normalized();
  Eigen::Matrix3d Rl;
  Rl.col(0) = t1;
  Rl.col(1) = normal.cross(t1);
  Rl.col(2) = normal;
  guess->k = es2.eigenvalues();
  guess->R = R0 * Rl;
}

// Steps 2-4 on centred points: PCA frame, rho, and the osculating initial guess: over the
// centroid, or (`ray`, a unit direction from the viewpoint) where that ray first meets the
// quadric graph (the closest point of the ray to the centroid when it misses it).
FitStatus Prepare(Neighbourhood* nb, const FitOptions& options, State* guess,
                  const Eigen::Vector3d* ray = nullptr) {
  if (DepthJump(*nb, options) != FitStatus::kOk) return FitStatus::kDepthJump;

  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < nb->n; ++i) C.noalias() += nb->q[i] * nb->q[i].transpose();
  C /= static_cast<double>(nb->n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d l = es.eigenvalues().cwiseMax(0.0);
  if (!(std::sqrt(l[2]) >= options.min_extent_m)) return FitStatus::kDegenerate;
  if (!(std::sqrt(l[1]) >= options.min_aspect * std::sqrt(l[2]))) return FitStatus::kDegenerate;
  Eigen::Vector3d n0 = es.eigenvectors().col(0).normalized();
  if (n0.dot(nb->viewpoint_c) < 0.0) n0 = -n0;
  const Eigen::Vector3d x0 = es.eigenvectors().col(2).normalized();
  nb->R0.col(0) = x0;
  nb->R0.col(1) = n0.cross(x0);
  nb->R0.col(2) = n0;
  nb->pca_values = l;
  nb->pca_vectors.col(0) = n0;
  nb->pca_vectors.col(1) = es.eigenvectors().col(1).normalized();
  nb->pca_vectors.col(2) = x0;
  nb->rho = std::sqrt(l[1] + l[2]);
  const double rho = nb->rho;

  // Quadric graph in the PCA frame, coordinates scaled by 1/rho (Step 4).
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
  for (size_t i = 0; i < nb->n; ++i) {
    const Eigen::Vector3d p = nb->R0.transpose() * nb->q[i] / rho;
    Eigen::Matrix<double, 6, 1> phi;
    phi << 0.5 * p.x() * p.x(), p.x() * p.y(), 0.5 * p.y() * p.y(), p.x(), p.y(), 1.0;
    AddOuterUpper<6>(&M, phi, 1.0);
    v.noalias() += p.z() * phi;
  }
  Symmetrize<6>(&M);
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(M);
  const Eigen::Matrix<double, 6, 1> piv = ldlt.vectorD().cwiseAbs();
  if (ldlt.info() != Eigen::Success || !(piv.minCoeff() > 1e-12 * piv.maxCoeff()))
    return FitStatus::kDegenerate;
  const Eigen::Matrix<double, 6, 1> sol = ldlt.solve(v);
  if (!sol.allFinite()) return FitStatus::kDegenerate;
  const double a = sol[0] / rho, b = sol[1] / rho, c = sol[2] / rho;
  double d = sol[3], e = sol[4], f = sol[5] * rho;
  // Where the paraboloid osculates the graph, in the PCA frame (the centroid's column: x = y = 0).
  Eigen::Vector3d at(0.0, 0.0, f);
  if (ray) {
    // z(x, y) = 1/2 (a x^2 + 2 b xy + c y^2) + d x + e y + f along o + s u: A s^2 + B s + C = 0.
    const Eigen::Vector3d o = nb->R0.transpose() * nb->viewpoint_c;
    const Eigen::Vector3d u = nb->R0.transpose() * *ray;
    auto quad = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
      return 0.5 * (a * p.x() * q.x() + b * (p.x() * q.y() + p.y() * q.x()) + c * p.y() * q.y());
    };
    const double A = quad(u, u);
    const double B = 2.0 * quad(o, u) + d * u.x() + e * u.y() - u.z();
    const double C = quad(o, o) + d * o.x() + e * o.y() + f - o.z();
    // Of the (up to two) crossings the one nearest the data: the quadric is only known near
    // the points, and a curved one can meet the ray again far from them (a bowl's rim between
    // the sensor and the surface). Fallback: the ray's point closest to the centroid.
    const double s_near = -o.dot(u);
    double s_hit = s_near;
    auto consider = [&](double root, bool* any) {
      if (!std::isfinite(root) || !(root > 0.0)) return;
      if (!*any || std::abs(root - s_near) < std::abs(s_hit - s_near)) s_hit = root;
      *any = true;
    };
    bool any = false;
    if (std::abs(A) * rho * rho > 1e-12 * std::abs(B) * rho) {
      const double disc = B * B - 4.0 * A * C;
      if (disc >= 0.0) {
        const double sq = std::sqrt(disc);
        const double q = -0.5 * (B + (B >= 0.0 ? sq : -sq));  // Stable roots q / A, C / q.
        consider(q / A, &any);
        if (q != 0.0) consider(C / q, &any);
      }
    } else if (B != 0.0) {
      consider(-C / B, &any);
    }
    // A crossing farther than the neighbourhood's own extent from the centroid is no crossing of
    // the surface the points sample.
    if (any && std::abs(s_hit - s_near) > 3.0 * rho) s_hit = s_near;
    at = o + s_hit * u;
    // Tangent plane of the graph at (x, y): its slopes there.
    const double x = at.x(), y = at.y();
    d += a * x + b * y;
    e += b * x + c * y;
  }

  Osculate(nb->R0, d, e, a, b, c, guess);
  // Without a ray (0, 0, f) of the PCA frame: on the centroid line.
  guess->c = ray ? Eigen::Vector3d(nb->R0 * at) : Eigen::Vector3d(f * n0);
  if (!guess->k.allFinite() || !guess->R.allFinite()) return FitStatus::kDegenerate;
  return FitStatus::kOk;
}

// The higher-order terms that best fit the points' residuals from the paraboloid of `s` (a
// weighted linear least-squares fit in its local frame): the line model then starts with terms
// that belong to its frame.
template <int M>
void SeedHigherTerms(const Neighbourhood& nb, const double* w, State* s) {
  if constexpr (M > 0) {
    Eigen::Matrix<double, M, M> A = Eigen::Matrix<double, M, M>::Zero();
    Eigen::Matrix<double, M, 1> b = Eigen::Matrix<double, M, 1>::Zero();
    s->a.setZero();
    for (size_t i = 0; i < nb.n; ++i) {
      const PointTerms t = Terms<0>(*s, nb.q[i]);
      Eigen::Matrix<double, M, 1> m;
      Monomials<M>(t.q, m.data());
      const double wi = w ? w[i] : 1.0;
      AddOuterUpper<M>(&A, m, wi);
      b.noalias() -= (wi * t.e) * m;
    }
    Symmetrize<M>(&A);
    const Eigen::LDLT<Eigen::Matrix<double, M, M>> ldlt(A);
    const Eigen::Matrix<double, M, 1> a = ldlt.solve(b);
    if (ldlt.info() == Eigen::Success && a.allFinite()) s->a.template head<M>() = a;
  }
}

// Step 5 of kRay without Levenberg-Marquardt (surface_order 3, 4), and the start of the
// paraboloid's solve (2): the jet of the surface, a graph z = g(x, y) in `frame` about `origin`
// (centred coordinates) fitted to the points by weighted linear least squares (g the quadric plus
// the higher-order terms of surface_order; coordinates scaled by 1/rho; Cazals & Pouget 2005,
// "Estimating differential quantities using polynomial fitting of osculating jets"), and its
// osculating paraboloid where the ray meets it (Newton from the crossing of `guess`). The
// state's higher-order terms are zero (SeedHigherTerms gives them in the patch's frame). Keeps
// `guess` (false) when the fit or the crossing is not determined. A graph in a frame tilted by
// t from the surface's tangent plane is not a polynomial (a tilted paraboloid's series does not
// end), so the jet is off by O(t) of the truncated terms: FitCentred fits it twice, in the PCA
// frame, then in the first jet's tangent frame at its vertex (exact for a paraboloid to O(t^2)).
bool JetAtRay(const Neighbourhood& nb, const double* w, int surface_order,
              const Eigen::Vector3d& ray, const Eigen::Matrix3d& frame,
              const Eigen::Vector3d& origin, State* guess, double* residuals = nullptr) {
  constexpr int kMaxP = 6 + kMaxHigherTerms;
  // Terms: 1/2 x^2, x y, 1/2 y^2, x, y, 1, then the monomials of State::a.
  constexpr int kEx[kMaxP] = {2, 1, 0, 1, 0, 0, 3, 2, 1, 0, 4, 3, 2, 1, 0};
  constexpr int kEy[kMaxP] = {0, 1, 2, 0, 1, 0, 0, 1, 2, 3, 0, 1, 2, 3, 4};
  constexpr double kF[kMaxP] = {0.5, 1, 0.5, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  using Basis = Eigen::Matrix<double, kMaxP, 1>;
  const int P = 6 + kHigherTerms[std::clamp(surface_order, 2, 4)];  // Terms used.
  const double rho = nb.rho;
  auto basis = [](const Eigen::Vector3d& p) {
    const double x = p.x(), y = p.y(), xx = x * x, xy = x * y, yy = y * y;
    Basis phi;
    phi.head<6>() << 0.5 * xx, xy, 0.5 * yy, x, y, 1.0;
    phi.tail<kMaxHigherTerms>() << xx * x, xx * y, x * yy, yy * y, xx * xx, xx * xy, xx * yy,
        xy * yy, yy * yy;
    return phi;
  };
  Eigen::Matrix<double, kMaxP, kMaxP> A = Eigen::Matrix<double, kMaxP, kMaxP>::Zero();
  Basis v = Basis::Zero();
  // With `residuals`: each point's basis row and height, kept for them.
  Eigen::Matrix<double, Eigen::Dynamic, kMaxP + 1, Eigen::RowMajor> rows(residuals ? nb.n : 0,
                                                                       kMaxP + 1);
  for (size_t i = 0; i < nb.n; ++i) {
    const Eigen::Vector3d p = frame.transpose() * (nb.q[i] - origin) / rho;
    const Basis phi = basis(p);
    if (residuals) {
      rows.row(i).head<kMaxP>() = phi.transpose();
      rows(i, kMaxP) = p.z();
    }
    const double wi = w ? w[i] : 1.0;
    AddOuterUpper<kMaxP>(&A, phi, wi);
    v.noalias() += (wi * p.z()) * phi;
  }
  Symmetrize<kMaxP>(&A);
  // The least-squares jet of its P terms (false: not determined).
  Basis sol = Basis::Zero();
  auto solve = [&](auto size) {
    constexpr int S = decltype(size)::value;
    const Eigen::LDLT<Eigen::Matrix<double, S, S>> ldlt(A.template topLeftCorner<S, S>());
    const Eigen::Matrix<double, S, 1> piv = ldlt.vectorD().cwiseAbs();
    if (ldlt.info() != Eigen::Success || !(piv.minCoeff() > 1e-12 * piv.maxCoeff())) return false;
    sol.template head<S>() = ldlt.solve(v.template head<S>());
    return sol.allFinite();
  };
  const bool solved = P == kMaxP ? solve(std::integral_constant<int, kMaxP>())
                      : P == 10  ? solve(std::integral_constant<int, 10>())
                                 : solve(std::integral_constant<int, 6>());
  if (!solved) return false;
  auto ipow = [](double b, int e) {
    double r = 1.0;
    for (int i = 0; i < e; ++i) r *= b;
    return r;
  };
  // g and its first and second derivatives at (x, y), scaled coordinates.
  struct Jet {
    double g = 0, gx = 0, gy = 0, gxx = 0, gxy = 0, gyy = 0;
  };
  auto eval = [&](double x, double y) {
    Jet j;
    for (int t = 0; t < P; ++t) {
      const int ex = kEx[t], ey = kEy[t];
      const double c = kF[t] * sol[t];
      j.g += c * ipow(x, ex) * ipow(y, ey);
      if (ex > 0) j.gx += c * ex * ipow(x, ex - 1) * ipow(y, ey);
      if (ey > 0) j.gy += c * ey * ipow(x, ex) * ipow(y, ey - 1);
      if (ex > 1) j.gxx += c * ex * (ex - 1) * ipow(x, ex - 2) * ipow(y, ey);
      if (ex > 0 && ey > 0) j.gxy += c * ex * ey * ipow(x, ex - 1) * ipow(y, ey - 1);
      if (ey > 1) j.gyy += c * ey * (ey - 1) * ipow(x, ex) * ipow(y, ey - 2);
    }
    return j;
  };
  const Eigen::Vector3d o = frame.transpose() * (nb.viewpoint_c - origin) / rho;
  const Eigen::Vector3d u = frame.transpose() * ray;
  const double s0 = (frame.transpose() * (guess->c - origin) / rho - o).dot(u);
  double s = s0;
  bool hit = false;
  for (int it = 0; it < 8 && !hit; ++it) {
    const Eigen::Vector3d at = o + s * u;
    const Jet j = eval(at.x(), at.y());
    const double f = j.g - at.z(), df = j.gx * u.x() + j.gy * u.y() - u.z();
    if (!(std::abs(df) > 1e-12)) return false;
    const double ds = -f / df;
    s += ds;
    hit = std::abs(ds) <= 1e-12 * std::max(1.0, std::abs(s));
  }
  // Not converged, or a crossing off the data (farther than their own extent from the start).
  if (!hit || !(std::abs(s - s0) <= 3.0) || !std::isfinite(s)) return false;
  const Eigen::Vector3d at = o + s * u;
  const Jet j = eval(at.x(), at.y());
  if (residuals) {
    // z - g at each point (the same basis as the fit; unused terms have sol 0): [m].
    Eigen::Map<Eigen::VectorXd> e(residuals, nb.n);
    e.noalias() = rows.col(kMaxP) - rows.leftCols<kMaxP>() * sol;
    e *= rho;
  }
  State jet;
  Osculate(frame, j.gx, j.gy, j.gxx / rho, j.gxy / rho, j.gyy / rho, &jet);
  jet.c = origin + frame * (rho * at);
  if (!jet.k.allFinite() || !jet.R.allFinite() || !jet.c.allFinite()) return false;
  *guess = jet;
  return true;
}

// --- Step 6 ---------------------------------------------------------------------------------

SurfaceType Canonicalize(const Eigen::Vector3d& viewpoint_c, double tolerance, State* s) {
  if (s->R.col(2).dot(viewpoint_c - s->c) < 0.0) {
    s->R.col(1) = -s->R.col(1);
    s->R.col(2) = -s->R.col(2);
    s->k = -s->k;
  }
  auto turn90 = [s] {  // New x = old y, new y = -old x: k swaps.
    const Eigen::Vector3d x = s->R.col(0);
    s->R.col(0) = s->R.col(1);
    s->R.col(1) = -x;
    std::swap(s->k.x(), s->k.y());
  };
  SurfaceType type = ClassifySurface(s->k.x(), s->k.y(), tolerance);
  if (type == SurfaceType::kCylindric) {
    if (!(std::abs(s->k.x()) < tolerance)) turn90();
  } else if (s->k.x() > s->k.y()) {
    turn90();
  }
  // Of R and R Rz(pi) keep the smaller rotation: a deterministic, compact r.
  Eigen::Matrix3d flipped = s->R;
  flipped.col(0) = -flipped.col(0);
  flipped.col(1) = -flipped.col(1);
  if (flipped.trace() > s->R.trace()) s->R = flipped;
  // Remove the rounding a few dozen products leave (Gram-Schmidt from the normal, which the
  // fit determines best).
  const Eigen::Vector3d z = s->R.col(2).normalized();
  const Eigen::Vector3d x = (s->R.col(0) - s->R.col(0).dot(z) * z).normalized();
  s->R.col(0) = x;
  s->R.col(1) = z.cross(x);
  s->R.col(2) = z;
  return ClassifySurface(s->k.x(), s->k.y(), tolerance);
}

// --- Steps 7-9 on centred points ----------------------------------------------------------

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

// --- Step 10 ------------------------------------------------------------------------------

// Pseudo-inverse of a symmetric PSD matrix, eigenvalues below 1e-10 of the largest dropped.
// (Dynamic size: one instantiation of the iterative eigensolver serves both models.)
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& A, int* rank) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double top = std::max(ev.maxCoeff(), 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(ev.size());
  *rank = 0;
  for (int i = 0; i < ev.size(); ++i) {
    if (top > 0.0 && ev[i] > 1e-10 * top) {
      inv[i] = 1.0 / ev[i];
      ++*rank;
    }
  }
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

// First-order propagation of the point covariances to (k, r, c) by the implicit function
// theorem (IROS 2011) with the Gauss-Newton Hessian H = sum w J J^T: for each point
//   dtheta/dp_i = -H^+ (w_i J_i (R g_i)^T + G_c dc_line/dp_i),
// G_c = sum_j w_j J_j (-R g_j)^T the effect of moving the centroid line, whose point moves by
// dc_line/dp_i = I/n + t dn0/dp_i (c = m + t n0, m the centroid, n0 the PCA normal; free model:
// no line). dn0/dp_i = sum_{k=1,2} v_k [(q_i.n0) v_k^T + (v_k.q_i) n0^T] / (n (l0 - l_k)), the
// eigenvector perturbation of the scatter matrix. Cov = sum_i M_i Sigma_i M_i^T with M_i the
// derivative of (k, r, c) built from dtheta/dp_i. Weighted fits use w_i = 1/sigma_i^2 (then the
// covariance is H^+ to first order), unweighted ones w_i = 1 (the sandwich form).
template <typename Model>
void Covariance(const Model& model, bool on_line, const State& s, const Neighbourhood& nb,
                const Eigen::Matrix3d* cov, bool weighted, const Eigen::Vector3d& r,
                const double* kernel, PatchFit* fit) {
  constexpr int N = Model::N;
  using Vec = typename Model::Vec;
  using Mat = Eigen::Matrix<double, N, N>;
  using MatN3 = Eigen::Matrix<double, N, 3>;
  const Vec inv_scale = Model::Scales(nb.rho).cwiseInverse();
  const size_t n = nb.n;
  SmallBuffer<double> w(n);
  Mat H = Mat::Zero();
  MatN3 Gc = MatN3::Zero();
  const typename Model::Lin lin = model.Linearize(s);
  for (size_t i = 0; i < n; ++i) {
    const PointTerms t = Terms<Model::M>(s, nb.q[i]);
    const Eigen::Vector3d gw = s.R * t.g;
    w[i] = (weighted ? 1.0 / std::max(gw.dot(cov[i] * gw), 1e-30) : 1.0) * (kernel ? kernel[i] : 1.0);
    const Vec j = inv_scale.cwiseProduct(model.Row(lin, t));
    H.noalias() += (w[i] * j) * j.transpose();
    if (on_line) Gc.noalias() -= (w[i] * j) * gw.transpose();
  }
  int rank = 0;
  const Mat Hinv = PseudoInverse(H, &rank);
  const Eigen::Vector3d n0 = nb.pca_vectors.col(0);
  const double t_line = s.c.dot(n0);
  const Eigen::Matrix3d Jrinv = RightJacobianInverseSO3(r);
  Eigen::Matrix<double, 8, 8> C = Eigen::Matrix<double, 8, 8>::Zero();
  for (size_t i = 0; i < n; ++i) {
    const PointTerms t = Terms<Model::M>(s, nb.q[i]);
    const Eigen::Vector3d gw = s.R * t.g;
    const Vec j = inv_scale.cwiseProduct(model.Row(lin, t));
    MatN3 rhs = (w[i] * j) * gw.transpose();
    Eigen::Matrix3d dline = Eigen::Matrix3d::Zero();
    if (on_line) {
      Eigen::Matrix3d dn0 = Eigen::Matrix3d::Zero();
      const double qn = nb.q[i].dot(n0);
      for (int k = 1; k < 3; ++k) {
        const Eigen::Vector3d v = nb.pca_vectors.col(k);
        const double gap = nb.pca_values[0] - nb.pca_values[k];
        if (!(gap < 0.0)) continue;  // Repeated eigenvalue: no first-order change defined.
        dn0.noalias() += v * (qn * v.transpose() + v.dot(nb.q[i]) * n0.transpose()) /
                         (static_cast<double>(n) * gap);
      }
      dline = Eigen::Matrix3d::Identity() / static_cast<double>(n) + t_line * dn0;
      rhs.noalias() += Gc * dline;
    }
    const MatN3 dtheta = inv_scale.asDiagonal() * (-(Hinv * rhs));
    Eigen::Matrix<double, 8, 3> M;
    M.template topRows<2>() = dtheta.template topRows<2>();
    M.template middleRows<3>(2) = Jrinv * dtheta.template middleRows<3>(2);
    if constexpr (Model::kFreeVertex) {
      // c' = c + R (dc + sum_a (O_a x e_a) dw_a) to first order (turns about the pivots).
      M.template bottomRows<3>() =
          s.R * (dtheta.template bottomRows<3>() +
                 model.CenterByTurn(s) * dtheta.template middleRows<3>(2));
    } else {
      // (The higher-order coefficients, rows 6.., are nuisance parameters: left out.)
      M.template bottomRows<3>() = model.line * dtheta.template middleRows<1>(5) + dline;
    }
    C.noalias() += M * cov[i] * M.transpose();
  }
  fit->covariance = 0.5 * (C + C.transpose());
  // Of the patch's parameters: the higher-order terms are nuisance unknowns.
  fit->covariance_rank = std::max(0, rank - Model::M);
  fit->has_covariance = fit->covariance.allFinite();
  if (!fit->has_covariance) {
    fit->covariance.setZero();
    fit->covariance_rank = 0;
  }
}

// FitOptions::robust_c: e (n residuals [m]) becomes the weights base_i (1 when base is null)
// times Tukey's biweight (1 - (e_i / (c s))^2)^2, 0 where |e_i| >= c s, s = 1.4826 median |e_i|.
// All residuals 0 (noise-free data the jet describes exactly): the base weights.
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

// --- The whole fit --------------------------------------------------------------------------

// Steps 2-10 on points already centred on their centroid m (FitImpl below does step 1).
PatchFit FitCentred(Eigen::Vector3d* q, size_t n, const Eigen::Vector3d& m,
                    const FitOptions& options, const Eigen::Matrix3d* point_covariances,
                    const Eigen::Vector3d* anchor, bool guess_only) {
  PatchFit fit;
  fit.num_points = static_cast<int>(std::min<size_t>(n, std::numeric_limits<int>::max()));
  Neighbourhood nb;
  nb.q = q;
  nb.n = n;
  nb.m = m;
  nb.viewpoint_c = options.viewpoint - m;
  // kRay: the viewing ray through the anchor (through the centroid without one).
  const bool on_ray = options.center == CenterMode::kRay;
  Eigen::Vector3d ray = (anchor ? *anchor : m) - options.viewpoint;
  if (on_ray && !(ray.norm() > 0.0)) ray = -nb.viewpoint_c;  // Anchor at the viewpoint.
  if (on_ray && !(ray.norm() > 0.0)) {
    fit.status = FitStatus::kDegenerate;  // Centroid, anchor and viewpoint coincide.
    return fit;
  }
  ray.normalize();
  State guess;
  const FitStatus prep = Prepare(&nb, options, &guess, on_ray ? &ray : nullptr);
  if (prep != FitStatus::kOk) {
    fit.status = prep;
    return fit;
  }

  // Point covariances for weights and Step 10.
  const bool need_cov = options.weighted || options.compute_covariance;
  SmallBuffer<Eigen::Matrix3d> model_cov(need_cov && !point_covariances ? n : 0);
  const Eigen::Matrix3d* cov = point_covariances;
  if (need_cov && !cov) {
    for (size_t i = 0; i < n; ++i) model_cov[i] = options.noise.Covariance(q[i] + m, options.viewpoint);
    cov = model_cov.data();
  }
  SmallBuffer<double> weights(options.weighted ? n : 0);
  // kRay's kernel: w_i = exp(-|p_i - a|^2 / (2 s^2)) about the guess's vertex a (on the ray).
  const bool use_kernel = on_ray && options.ray_kernel_m > 0.0 && !guess_only;
  SmallBuffer<double> kernel(use_kernel ? n : 0);
  auto centre_kernel = [&](const Eigen::Vector3d& a) {
    const double inv = 1.0 / (2.0 * options.ray_kernel_m * options.ray_kernel_m);
    for (size_t i = 0; i < n; ++i) kernel[i] = std::exp(-(q[i] - a).squaredNorm() * inv);
  };
  if (use_kernel) centre_kernel(guess.c);
  const double* kernel_ptr = use_kernel ? kernel.data() : nullptr;

  // kRay: the jet where the ray meets the surface (JetAtRay, weighted by the kernel about the
  // step-4 guess's vertex). surface_order 3, 4: that is step 5's solution. 2 with a kernel: the
  // start of the paraboloid's solve, whose kernel is then centred on the jet's vertex. Where the
  // jet is not determined, the paraboloid's solve from the step-4 guess.
  bool jet_solution = false;
  if (on_ray && !guess_only && (use_kernel || options.surface_order > 2)) {
    const State step4 = guess;
    // robust_c: the second jet's weights also get Tukey's biweight of the first jet's residuals.
    const bool robust = options.robust_c > 0.0 && options.surface_order > 2;
    SmallBuffer<double> jet_w(robust ? n : 0);  // First the residuals, then the weights.
    if (JetAtRay(nb, kernel_ptr, options.surface_order, ray, step4.R, step4.c, &guess,
                 robust ? jet_w.data() : nullptr)) {
      if (use_kernel) centre_kernel(guess.c);
      if (robust) TukeyWeights(options.robust_c, kernel_ptr, n, jet_w.data());
      if (options.surface_order > 2) {
        // Again in the first jet's tangent frame at its vertex (JetAtRay: the tilt's error).
        const State first = guess;
        jet_solution = JetAtRay(nb, robust ? jet_w.data() : kernel_ptr, options.surface_order,
                                ray, first.R, first.c, &guess);
        if (!jet_solution) guess = first;  // Then the paraboloid's solve from the first jet.
      }
    }
  }

  // Step 5: the centroid-line model first (well conditioned), then, unless kCentroidLine, the
  // free vertex where the data ask for it.
  State s = guess;
  bool converged = true, on_line = true;
  const Eigen::Vector3d line_direction = on_ray ? ray : Eigen::Vector3d(nb.R0.col(2));
  FreeModel free_model;
  free_model.rho = nb.rho;
  if (!guess_only && !jet_solution) {
    const LmResult line = Solve(LineModel{line_direction}, nb, cov, options,
                                options.max_iterations, 1e-4, weights.data(), &s, -1.0, kernel_ptr);
    fit.iterations += line.iterations;
    converged = line.converged;
    if (options.center != CenterMode::kCentroidLine && !on_ray && nb.n > 8) {
      // A curvature below tol, or below 5% of the other one (a cylinder's axis seen through the
      // line solution's error), leaves the vertex fixed along that axis.
      const double kbig = s.k.cwiseAbs().maxCoeff();
      const double slide_min = std::max(options.curvature_tolerance_per_m, 0.05 * kbig);
      free_model.slide_x = std::abs(s.k.x()) >= slide_min;
      free_model.slide_y = std::abs(s.k.y()) >= slide_min;
      free_model.spin = std::abs(s.k.x() - s.k.y()) >= options.curvature_tolerance_per_m;
      const double* w = options.weighted ? weights.data() : nullptr;
      const double dof = static_cast<double>(nb.n) - 8.0;
      // F statistic of the two extra parameters: ((RSS_line - RSS_free) / 2) / (RSS_free / dof).
      auto f_stat = [&](double rss_line, double rss_free) {
        const double gain = std::max(0.0, rss_line - rss_free);
        return rss_free > 0.0 ? 0.5 * gain * dof / rss_free
                              : (gain > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
      };
      auto offset_ok = [&](const State& st) {
        const Eigen::Vector3d o = st.R.transpose() * (-st.c);  // Centroid in the local frame.
        return o.head<2>().norm() <= options.max_center_offset_ratio * nb.rho;
      };
      bool attempt = options.center == CenterMode::kFree;
      if (options.center == CenterMode::kAuto && converged) {
        // Probe: one Gauss-Newton step of the free model from the line solution predicts the
        // cost it can remove; skip the refinement when that is not significant. (The prediction,
        // not the probe point's actual cost: near-spherical patches need several damped steps
        // along the turn about the centre of curvature, where a full step overshoots.)
        const Normal<FreeModel> ne = Evaluate(free_model, s, nb, w);
        const FreeModel::Vec scale = FreeModel::Scales(nb.rho);
        const FreeModel::Vec inv_scale = scale.cwiseInverse();
        Eigen::Matrix<double, 8, 8> As = inv_scale.asDiagonal() * ne.A * inv_scale.asDiagonal();
        const FreeModel::Vec bs = inv_scale.cwiseProduct(ne.b);
        const FreeModel::Vec D = As.diagonal().cwiseMax(1e-12 * std::max(As.trace(), 1e-300) / 8);
        As.diagonal() += 1e-9 * D;
        const Eigen::LLT<Eigen::Matrix<double, 8, 8>> llt(As);
        if (llt.info() == Eigen::Success) {
          const FreeModel::Vec step_s = llt.solve(-bs);
          const double predicted = -step_s.dot(bs);
          attempt = step_s.allFinite() &&
                    f_stat(ne.cost, ne.cost - predicted) >= options.free_center_min_f;
        }
      }
      if (attempt) {
        State free_state = s;
        // Starts at a converged point with a probe that predicted the step well: little damping.
        // kAuto keeps the refinement only if its F passes, i.e. below this cost: a solve whose
        // own Gauss-Newton model no longer reaches it is crawling along the turn about the centre
        // of curvature for nothing (smooth, filtered real data), and stops.
        const double target =
            options.center == CenterMode::kAuto
                ? CostOnly(s, nb, w) / (1.0 + 2.0 * options.free_center_min_f / dof)
                : -1.0;
        const LmResult free = Solve(free_model, nb, cov, options, options.max_free_iterations,
                                    1e-8, weights.data(), &free_state, target);
        fit.iterations += free.iterations;
        bool accept = options.center == CenterMode::kFree;
        if (!accept && free.converged && offset_ok(free_state)) {
          accept = f_stat(CostOnly(s, nb, w), CostOnly(free_state, nb, w)) >=
                   options.free_center_min_f;
        }
        if (accept) {
          s = free_state;
          on_line = false;
          converged = free.converged;
        }
      }
    }
  }

  const SurfaceType type = Canonicalize(nb.viewpoint_c, options.curvature_tolerance_per_m, &s);
  Patch& patch = fit.patch;
  patch.surface = type;
  patch.boundary = BoundaryForSurface(type);
  patch.k = s.k;
  patch.r = LogSO3(s.R);
  patch.c = s.c + m;
  patch.d = FitBounds(s, nb, patch.boundary, options.boundary_probability);
  fit.center_on_centroid_line = on_line && !on_ray;

  double alg = 0.0, euc = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const PointTerms t = Terms(s, q[i]);
    alg += t.e * t.e;
    const double dist = DistanceToParaboloid(s.k, t.q);
    euc += dist * dist;
  }
  fit.algebraic_rms_m = std::sqrt(alg / n);
  fit.residual_rms_m = std::sqrt(euc / n);
  const Coverage coverage = CoverageImpl(
      patch, n, [&](size_t i) { return Eigen::Vector2d((s.R.transpose() * (q[i] - s.c)).head<2>()); },
      options.coverage_cells_per_axis, options.coverage_min_points_per_cell);
  fit.coverage = coverage.fraction;
  fit.coverage_good_cells = coverage.good_cells;
  fit.coverage_cells = coverage.cells;

  if (options.compute_covariance && !guess_only) {
    // A circular or plane patch is by its type symmetric about its normal: that turn is a gauge
    // freedom (its Jacobian column, (kx - ky) x y, only carries the noise in kx - ky) and is
    // left out, showing as covariance_rank 5 (line) / 7 (free).
    const bool spin = type != SurfaceType::kCircular && type != SurfaceType::kPlane;
    if (on_line) {
      // The centroid line moves with the points; the ray of a pixel does not. A jet's covariance:
      // the same first-order propagation through the line model with the higher-order terms as
      // nuisance unknowns (SeedHigherTerms: their values in the patch's frame).
      const int order = jet_solution ? options.surface_order : 2;
      if (order >= 4) SeedHigherTerms<9>(nb, kernel_ptr, &s);
      if (order == 3) SeedHigherTerms<4>(nb, kernel_ptr, &s);
      WithLineModel(order, line_direction, [&](auto line) {
        line.spin = spin;
        Covariance(line, !on_ray, s, nb, cov, options.weighted, patch.r, kernel_ptr, &fit);
      });
    } else {
      FreeModel all;  // Every other direction, gauge ones included (they show as rank < 8).
      all.rho = nb.rho;
      all.spin = spin;
      Covariance(all, false, s, nb, cov, options.weighted, patch.r, nullptr, &fit);
    }
  }

  std::string why;
  const bool finite = patch.Check(&why) && std::isfinite(fit.residual_rms_m) &&
                      std::isfinite(fit.algebraic_rms_m);
  if (!finite) {
    // Never a NaN in an output: report the failure with zeroed fields.
    PatchFit failed;
    failed.num_points = fit.num_points;
    failed.iterations = fit.iterations;
    failed.status = FitStatus::kNotConverged;
    return failed;
  }
  fit.status = converged ? FitStatus::kOk : FitStatus::kNotConverged;
  return fit;
}

// Step 1 and the centring, for either point type.
template <typename P>
PatchFit FitImpl(const P* points, size_t n, const FitOptions& options,
                 const Eigen::Matrix3d* point_covariances, const Eigen::Vector3d* anchor,
                 bool guess_only) {
  PatchFit fit;
  fit.num_points = static_cast<int>(std::min<size_t>(n, std::numeric_limits<int>::max()));
  for (size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite() || (point_covariances && !point_covariances[i].allFinite())) {
      fit.status = FitStatus::kNonFiniteInput;
      return fit;
    }
  }
  if (n < 6) {
    fit.status = FitStatus::kTooFewPoints;
    return fit;
  }
  // Centred coordinates keep the digits of a patch 1-2 m from the sensor (plain sequential sums:
  // identical results on every run and thread count).
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) m += points[i].template cast<double>();
  m /= static_cast<double>(n);
  SmallBuffer<Eigen::Vector3d> q(n);
  for (size_t i = 0; i < n; ++i) q[i] = points[i].template cast<double>() - m;
  if (anchor && !anchor->allFinite()) {
    fit.status = FitStatus::kNonFiniteInput;
    return fit;
  }
  return FitCentred(q.data(), n, m, options, point_covariances, anchor, guess_only);
}

}  // namespace

bool KinectNoiseModel::Check(std::string* why) const {
  if (!(axial_base_m >= 0.0) || !std::isfinite(axial_base_m))
    return Fail(why, "noise.axial_base_m: expected a finite value >= 0");
  if (!(axial_quadratic_per_m >= 0.0) || !std::isfinite(axial_quadratic_per_m))
    return Fail(why, "noise.axial_quadratic_per_m: expected a finite value >= 0");
  if (!std::isfinite(axial_offset_m)) return Fail(why, "noise.axial_offset_m: expected a finite value");
  if (!(lateral_px >= 0.0) || !std::isfinite(lateral_px))
    return Fail(why, "noise.lateral_px: expected a finite value >= 0");
  if (!(focal_px > 0.0) || !std::isfinite(focal_px))
    return Fail(why, "noise.focal_px: expected a finite value > 0");
  return true;
}

Eigen::Matrix3d KinectNoiseModel::Covariance(const Eigen::Vector3d& p,
                                             const Eigen::Vector3d& viewpoint) const {
  const Eigen::Vector3d ray = p - viewpoint;
  const double z = ray.norm();
  const double dz = z - axial_offset_m;
  const double axial = axial_base_m + axial_quadratic_per_m * dz * dz;
  const double lateral = lateral_px * z / focal_px;
  if (!(z > 0.0)) return Eigen::Matrix3d::Identity() * (axial * axial);
  const Eigen::Vector3d v = ray / z;
  const Eigen::Matrix3d vv = v * v.transpose();
  return axial * axial * vv + lateral * lateral * (Eigen::Matrix3d::Identity() - vv);
}

const char* CenterModeName(CenterMode mode) {
  switch (mode) {
    case CenterMode::kAuto: return "auto";
    case CenterMode::kFree: return "free";
    case CenterMode::kCentroidLine: return "centroid_line";
    case CenterMode::kRay: return "ray";
  }
  return "auto";
}

bool ParseCenterMode(const std::string& name, CenterMode* mode) {
  for (CenterMode m :
       {CenterMode::kAuto, CenterMode::kFree, CenterMode::kCentroidLine, CenterMode::kRay}) {
    if (name == CenterModeName(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

bool FitOptions::Check(std::string* why) const {
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!(std::isfinite(curvature_tolerance_per_m) && curvature_tolerance_per_m >= 0.0))
    return Fail(why, "curvature_tolerance_per_m: expected a finite value >= 0");
  if (!(boundary_probability > 0.0 && boundary_probability < 1.0))
    return Fail(why, "boundary_probability: expected a value in (0, 1)");
  if (!viewpoint.allFinite()) return Fail(why, "viewpoint: expected finite coordinates");
  if (!finite_pos(max_center_offset_ratio))
    return Fail(why, "max_center_offset_ratio: expected a finite value > 0");
  if (!(free_center_min_f >= 0.0)) return Fail(why, "free_center_min_f: expected a value >= 0");
  if (max_iterations < 1) return Fail(why, "max_iterations: expected >= 1");
  if (max_free_iterations < 1) return Fail(why, "max_free_iterations: expected >= 1");
  if (!finite_pos(step_tolerance)) return Fail(why, "step_tolerance: expected a finite value > 0");
  if (!(std::isfinite(cost_tolerance) && cost_tolerance >= 0.0))
    return Fail(why, "cost_tolerance: expected a finite value >= 0");
  if (!(std::isfinite(gradient_tolerance) && gradient_tolerance >= 0.0))
    return Fail(why, "gradient_tolerance: expected a finite value >= 0");
  if (!(std::isfinite(ray_kernel_m) && ray_kernel_m >= 0.0))
    return Fail(why, "ray_kernel_m: expected a finite value >= 0");
  if (surface_order < 2 || surface_order > 4)
    return Fail(why, "surface_order: expected 2, 3 or 4");
  if (!(std::isfinite(robust_c) && robust_c >= 0.0))
    return Fail(why, "robust_c: expected a finite value >= 0 (0: off)");
  if (surface_order > 2 && center != CenterMode::kRay)
    return Fail(why, "surface_order: " + std::to_string(surface_order) +
                         " needs center ray (the other centres fit the paraboloid alone: "
                         "surface_order 2)");
  if (!noise.Check(why)) return false;
  if (!(std::isfinite(min_extent_m) && min_extent_m >= 0.0))
    return Fail(why, "min_extent_m: expected a finite value >= 0");
  if (!(std::isfinite(min_aspect) && min_aspect >= 0.0 && min_aspect < 1.0))
    return Fail(why, "min_aspect: expected a value in [0, 1)");
  if (!(std::isfinite(depth_jump_min_gap_m) && depth_jump_min_gap_m >= 0.0))
    return Fail(why, "depth_jump_min_gap_m: expected a finite value >= 0");
  if (!(depth_jump_gap_fraction > 0.0 && depth_jump_gap_fraction <= 1.0))
    return Fail(why, "depth_jump_gap_fraction: expected a value in (0, 1]");
  if (depth_jump_min_side_points < 1) return Fail(why, "depth_jump_min_side_points: expected >= 1");
  if (coverage_cells_per_axis < 1 || coverage_cells_per_axis > kMaxCoverageCells)
    return Fail(why, "coverage_cells_per_axis: expected 1.." + std::to_string(kMaxCoverageCells));
  if (coverage_min_points_per_cell < 1)
    return Fail(why, "coverage_min_points_per_cell: expected >= 1");
  return true;
}

FitOptions AccurateFitOptions() {
  FitOptions f;
  f.center = CenterMode::kRay;
  f.ray_kernel_m = 0.03;
  f.surface_order = 4;
  f.robust_c = 3.0;
  return f;
}

const char* FitStatusName(FitStatus status) {
  switch (status) {
    case FitStatus::kOk: return "ok";
    case FitStatus::kTooFewPoints: return "too_few_points";
    case FitStatus::kNonFiniteInput: return "non_finite_input";
    case FitStatus::kDegenerate: return "degenerate";
    case FitStatus::kDepthJump: return "depth_jump";
    case FitStatus::kNotConverged: return "not_converged";
    case FitStatus::kRejectedCurvature: return "rejected_curvature";
    case FitStatus::kRejectedResidual: return "rejected_residual";
    case FitStatus::kRejectedCoverage: return "rejected_coverage";
  }
  return "not_converged";
}

Eigen::Matrix3d PatchFit::NormalCovariance() const {
  const Eigen::Matrix3d R = patch.Rotation();
  const Eigen::Matrix3d Jn = -R * Hat(Eigen::Vector3d::UnitZ()) * RightJacobianSO3(patch.r);
  return Jn * covariance.block<3, 3>(2, 2) * Jn.transpose();
}

PatchFit FitPatch(const Eigen::Vector3d* points, size_t n, const FitOptions& options,
                  const Eigen::Matrix3d* point_covariances, const Eigen::Vector3d* anchor) {
  return FitImpl(points, n, options, point_covariances, anchor, false);
}

PatchFit FitPatch(const Eigen::Vector3f* points, size_t n, const FitOptions& options,
                  const Eigen::Vector3d* anchor) {
  return FitImpl(points, n, options, nullptr, anchor, false);
}

PatchFit InitialPatchGuess(const Eigen::Vector3d* points, size_t n, const FitOptions& options,
                           const Eigen::Vector3d* anchor) {
  return FitImpl(points, n, options, nullptr, anchor, true);
}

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
  return CoverageImpl(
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

bool ValidationOptions::Check(std::string* why) const {
  if (!std::isfinite(min_curvature_per_m))
    return Fail(why, "min_curvature_per_m: expected a finite value");
  if (!std::isfinite(max_curvature_per_m))
    return Fail(why, "max_curvature_per_m: expected a finite value");
  if (!(min_curvature_per_m <= max_curvature_per_m))
    return Fail(why, "min_curvature_per_m: expected <= max_curvature_per_m");
  if (!(std::isfinite(max_residual_rms_m) && max_residual_rms_m >= 0.0))
    return Fail(why, "max_residual_rms_m: expected a finite value >= 0");
  if (!(min_coverage >= 0.0 && min_coverage <= 1.0))
    return Fail(why, "min_coverage: expected a value in [0, 1]");
  return true;
}

FitStatus ValidatePatch(const PatchFit& fit, const ValidationOptions& options) {
  if (fit.status != FitStatus::kOk) return fit.status;
  if (fit.patch.kmin() < options.min_curvature_per_m ||
      fit.patch.kmax() > options.max_curvature_per_m)
    return FitStatus::kRejectedCurvature;
  if (fit.residual_rms_m > options.max_residual_rms_m) return FitStatus::kRejectedResidual;
  if (options.check_coverage && fit.coverage < options.min_coverage)
    return FitStatus::kRejectedCoverage;
  return FitStatus::kOk;
}

PatchFit FitAndValidatePatch(const Eigen::Vector3d* points, size_t n, const FitOptions& fit_options,
                             const ValidationOptions& validation_options,
                             const Eigen::Matrix3d* point_covariances,
                             const Eigen::Vector3d* anchor) {
  PatchFit fit = FitPatch(points, n, fit_options, point_covariances, anchor);
  fit.status = ValidatePatch(fit, validation_options);
  return fit;
}

}  // namespace trailpatch
