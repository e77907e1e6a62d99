// Step 10 of the patch fit (fit.h): the first-order covariance of (kx, ky, r, c) (IROS 2011),
// propagated from the point covariances through the solution of the vertex model that was kept.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "trailpatch/geometry/so3.h"
#include "trailpatch/patch/fit_internal.h"
#include "trailpatch/patch/vertex_models.h"

namespace trailpatch::fit_internal {
namespace {

// Eigenvalues of H below this fraction of the largest are dropped from its pseudo-inverse: the
// directions the points do not determine get 0 variance (fit.h, step 10).
constexpr double kPseudoInverseCutoff = 1e-10;

// Pseudo-inverse of a symmetric PSD matrix, eigenvalues below 1e-10 of the largest dropped.
// (Dynamic size: one instantiation of the iterative eigensolver serves both models.)
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& A, int* rank) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double top = std::max(ev.maxCoeff(), 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(ev.size());
  *rank = 0;
  for (int i = 0; i < ev.size(); ++i) {
    if (top > 0.0 && ev[i] > kPseudoInverseCutoff * top) {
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
    w[i] = (weighted ? 1.0 / std::max(gw.dot(cov[i] * gw), kMinResidualVariance) : 1.0) *
           (kernel ? kernel[i] : 1.0);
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

}  // namespace

void FitCovariance(const Neighbourhood& nb, const Eigen::Matrix3d* cov, const FitOptions& options,
                   bool on_line, int jet_order, bool spin, const Eigen::Vector3d& line_direction,
                   const double* kernel, State* s, PatchFit* fit) {
  const Eigen::Vector3d r = fit->patch.r;
  if (!on_line) {
    FreeModel all;  // Every other direction, gauge ones included (they show as rank < 8).
    all.rho = nb.rho;
    all.spin = spin;
    Covariance(all, false, *s, nb, cov, options.weighted, r, nullptr, fit);
    return;
  }
  // The centroid line moves with the points; the ray of a pixel does not. A jet's covariance:
  // the same first-order propagation through the line model with the higher-order terms as
  // nuisance unknowns (SeedHigherTerms: their values in the patch's frame).
  if (jet_order >= 4) SeedHigherTerms<9>(nb, kernel, s);
  if (jet_order == 3) SeedHigherTerms<4>(nb, kernel, s);
  const bool moves_with_points = options.center != CenterMode::kRay;
  WithLineModel(jet_order, line_direction, [&](auto line) {
    line.spin = spin;
    Covariance(line, moves_with_points, *s, nb, cov, options.weighted, r, kernel, fit);
  });
}

}  // namespace trailpatch::fit_internal
