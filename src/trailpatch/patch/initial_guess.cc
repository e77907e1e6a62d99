// Steps 2-4 of the patch fit (fit.h): the depth-jump test, the PCA frame and the initial guess,
// the osculating paraboloid of a quadric graph fitted by linear least squares.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/patch/fit_internal.h"

namespace trailpatch::fit_internal {
namespace {

// Step 3: the PCA frame R0 (z = n0 toward the viewpoint, x the largest spread), the scatter's
// eigen decomposition and rho; kDegenerate for coincident or collinear points.
FitStatus PcaFrame(Neighbourhood* nb, const FitOptions& options) {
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
  return FitStatus::kOk;
}

// z = 1/2 (a x^2 + 2 b xy + c y^2) + d x + e y + f in the PCA frame [m].
struct QuadricGraph {
  double a, b, c, d, e, f;
};

// Step 4's linear least squares for the quadric graph, coordinates scaled by 1/rho; false when
// the points do not pin a quadric (a pivot ratio below 1e-12).
bool FitQuadricGraph(const Neighbourhood& nb, QuadricGraph* g) {
  const double rho = nb.rho;
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
  for (size_t i = 0; i < nb.n; ++i) {
    const Eigen::Vector3d p = nb.R0.transpose() * nb.q[i] / rho;
    Eigen::Matrix<double, 6, 1> phi;
    phi << 0.5 * p.x() * p.x(), p.x() * p.y(), 0.5 * p.y() * p.y(), p.x(), p.y(), 1.0;
    AddOuterUpper<6>(&M, phi, 1.0);
    v.noalias() += p.z() * phi;
  }
  Symmetrize<6>(&M);
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(M);
  const Eigen::Matrix<double, 6, 1> piv = ldlt.vectorD().cwiseAbs();
  if (ldlt.info() != Eigen::Success || !(piv.minCoeff() > 1e-12 * piv.maxCoeff())) return false;
  const Eigen::Matrix<double, 6, 1> sol = ldlt.solve(v);
  if (!sol.allFinite()) return false;
  *g = {sol[0] / rho, sol[1] / rho, sol[2] / rho, sol[3], sol[4], sol[5] * rho};
  return true;
}

// Where the ray o + s u (PCA frame; o the viewpoint, u unit) meets the graph: of the (up to
// two) crossings the one nearest the data. The quadric is only known near the points, and a
// curved one can meet the ray again far from them (a bowl's rim between the sensor and the
// surface). Fallback: the ray's point closest to the centroid.
Eigen::Vector3d RayCrossing(const QuadricGraph& g, const Eigen::Vector3d& o,
                            const Eigen::Vector3d& u, double rho) {
  // z(x, y) along o + s u: A s^2 + B s + C = 0.
  auto quad = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    return 0.5 *
           (g.a * p.x() * q.x() + g.b * (p.x() * q.y() + p.y() * q.x()) + g.c * p.y() * q.y());
  };
  const double A = quad(u, u);
  const double B = 2.0 * quad(o, u) + g.d * u.x() + g.e * u.y() - u.z();
  const double C = quad(o, o) + g.d * o.x() + g.e * o.y() + g.f - o.z();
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
  return o + s_hit * u;
}

}  // namespace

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

FitStatus Prepare(Neighbourhood* nb, const FitOptions& options, State* guess,
                  const Eigen::Vector3d* ray) {
  if (DepthJump(*nb, options) != FitStatus::kOk) return FitStatus::kDepthJump;
  if (PcaFrame(nb, options) != FitStatus::kOk) return FitStatus::kDegenerate;
  QuadricGraph g;
  if (!FitQuadricGraph(*nb, &g)) return FitStatus::kDegenerate;
  // Where the paraboloid osculates the graph, in the PCA frame (the centroid's column: x = y = 0).
  Eigen::Vector3d at(0.0, 0.0, g.f);
  double d = g.d, e = g.e;
  if (ray) {
    at = RayCrossing(g, nb->R0.transpose() * nb->viewpoint_c, nb->R0.transpose() * *ray, nb->rho);
    // Tangent plane of the graph at (x, y): its slopes there.
    d += g.a * at.x() + g.b * at.y();
    e += g.b * at.x() + g.c * at.y();
  }
  Osculate(nb->R0, d, e, g.a, g.b, g.c, guess);
  // Without a ray (0, 0, f) of the PCA frame: on the centroid line.
  guess->c = ray ? Eigen::Vector3d(nb->R0 * at) : Eigen::Vector3d(g.f * nb->R0.col(2));
  if (!guess->k.allFinite() || !guess->R.allFinite()) return FitStatus::kDegenerate;
  return FitStatus::kOk;
}

}  // namespace trailpatch::fit_internal
