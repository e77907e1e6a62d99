// The whole patch fit (fit.h, steps 1-10 in order) and its public entry points; each step's
// algorithm lives in the file fit_internal.h names.
#include "trailpatch/patch/fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/geometry/so3.h"
#include "trailpatch/patch/fit_internal.h"

namespace trailpatch {
namespace fit_internal {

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

namespace {

// kRay: the unit viewing ray from the viewpoint through the anchor (through the centroid without
// one; toward the centroid when the anchor is the viewpoint); false when centroid, anchor and
// viewpoint coincide.
bool ViewingRay(const Neighbourhood& nb, const FitOptions& options, const Eigen::Vector3d* anchor,
                Eigen::Vector3d* ray) {
  *ray = (anchor ? *anchor : nb.m) - options.viewpoint;
  if (!(ray->norm() > 0.0)) *ray = -nb.viewpoint_c;  // Anchor at the viewpoint.
  if (!(ray->norm() > 0.0)) return false;
  ray->normalize();
  return true;
}

// The point covariances for the weights and step 10: as given, or the noise model's (into
// `model_cov`); null when neither is needed.
const Eigen::Matrix3d* PointCovariances(const Neighbourhood& nb, const FitOptions& options,
                                        const Eigen::Matrix3d* given,
                                        SmallBuffer<Eigen::Matrix3d>* model_cov) {
  const bool need_cov = options.weighted || options.compute_covariance;
  if (!need_cov || given) return given;
  for (size_t i = 0; i < nb.n; ++i)
    (*model_cov)[i] = options.noise.Covariance(nb.q[i] + nb.m, options.viewpoint);
  return model_cov->data();
}

// Steps 6-7: the patch of the solution `s` (canonical frame, type, boundary, world centre).
void SetPatch(const Neighbourhood& nb, const FitOptions& options, State* s, Patch* patch) {
  const SurfaceType type = Canonicalize(nb.viewpoint_c, options.curvature_tolerance_per_m, s);
  patch->surface = type;
  patch->boundary = BoundaryForSurface(type);
  patch->k = s->k;
  patch->r = LogSO3(s->R);
  patch->c = s->c + nb.m;
  patch->d = FitBounds(*s, nb, patch->boundary, options.boundary_probability);
}

// Never a NaN in an output: a fit whose patch or residuals are not finite is reported as not
// converged with zeroed fields.
PatchFit FiniteOrFailed(const PatchFit& fit) {
  std::string why;
  const bool finite = fit.patch.Check(&why) && std::isfinite(fit.residual_rms_m) &&
                      std::isfinite(fit.algebraic_rms_m);
  if (finite) return fit;
  PatchFit failed;
  failed.num_points = fit.num_points;
  failed.iterations = fit.iterations;
  failed.solver_exit = fit.solver_exit;
  failed.status = FitStatus::kNotConverged;
  return failed;
}

// Steps 2-10 on points already centred on their centroid m (FitImpl below does step 1).
PatchFit FitCentred(const Eigen::Vector3d* q, size_t n, const Eigen::Vector3d& m,
                    const FitOptions& options, const Eigen::Matrix3d* point_covariances,
                    const Eigen::Vector3d* anchor, bool guess_only) {
  PatchFit fit;
  fit.num_points = static_cast<int>(std::min<size_t>(n, std::numeric_limits<int>::max()));
  Neighbourhood nb;
  nb.q = q;
  nb.n = n;
  nb.m = m;
  nb.viewpoint_c = options.viewpoint - m;
  const bool on_ray = options.center == CenterMode::kRay;
  Eigen::Vector3d ray;
  if (!ViewingRay(nb, options, anchor, &ray) && on_ray) {
    fit.status = FitStatus::kDegenerate;  // Centroid, anchor and viewpoint coincide.
    return fit;
  }
  State s;  // Step 4's guess, then step 5's solution.
  const FitStatus prep = Prepare(&nb, options, &s, on_ray ? &ray : nullptr);
  if (prep != FitStatus::kOk) {
    fit.status = prep;
    return fit;
  }
  const bool need_cov = options.weighted || options.compute_covariance;
  SmallBuffer<Eigen::Matrix3d> model_cov(need_cov && !point_covariances ? n : 0);
  const Eigen::Matrix3d* cov = PointCovariances(nb, options, point_covariances, &model_cov);
  SmallBuffer<double> weights(options.weighted ? n : 0);
  const bool use_kernel = on_ray && options.ray_kernel_m > 0.0 && !guess_only;
  SmallBuffer<double> kernel_weights(use_kernel ? n : 0);
  const RayKernel kernel{use_kernel ? kernel_weights.data() : nullptr, options.ray_kernel_m};
  if (use_kernel) kernel.CentreOn(nb, s.c);

  // Step 5: kRay's jet (the solution for surface_order 3, 4, else the start), then LM: the line
  // model (centroid line or ray), and the free vertex where the data ask for it.
  bool jet_solution = false;
  if (on_ray && !guess_only && (use_kernel || options.surface_order > 2))
    jet_solution = RayJetPass(nb, options, ray, kernel, &s);
  const Eigen::Vector3d line_direction = on_ray ? ray : Eigen::Vector3d(nb.R0.col(2));
  Step5Result step5;
  if (!guess_only && !jet_solution)
    step5 = SolveVertexModels(nb, cov, options, line_direction, weights.data(), kernel.weights, &s);
  fit.iterations = step5.iterations;
  fit.solver_exit = step5.exit;

  SetPatch(nb, options, &s, &fit.patch);  // Steps 6-7.
  fit.center_on_centroid_line = step5.on_line && !on_ray;
  FitResiduals(s, nb, options, &fit);  // Steps 8-9.
  if (options.compute_covariance && !guess_only) {
    // A circular or plane patch is by its type symmetric about its normal: that turn is a gauge
    // freedom (its Jacobian column, (kx - ky) x y, only carries the noise in kx - ky) and is
    // left out, showing as covariance_rank 5 (line) / 7 (free).
    const SurfaceType type = fit.patch.surface;
    const bool spin = type != SurfaceType::kCircular && type != SurfaceType::kPlane;
    FitCovariance(nb, cov, options, step5.on_line, jet_solution ? options.surface_order : 2, spin,
                  line_direction, kernel.weights, &s, &fit);
  }
  fit.status = step5.converged ? FitStatus::kOk : FitStatus::kNotConverged;
  return FiniteOrFailed(fit);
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
}  // namespace fit_internal

Eigen::Matrix3d PatchFit::NormalCovariance() const {
  const Eigen::Matrix3d R = patch.Rotation();
  const Eigen::Matrix3d Jn = -R * Hat(Eigen::Vector3d::UnitZ()) * RightJacobianSO3(patch.r);
  return Jn * covariance.block<3, 3>(2, 2) * Jn.transpose();
}

PatchFit FitPatch(const Eigen::Vector3d* points, size_t n, const FitOptions& options,
                  const Eigen::Matrix3d* point_covariances, const Eigen::Vector3d* anchor) {
  return fit_internal::FitImpl(points, n, options, point_covariances, anchor, false);
}

PatchFit FitPatch(const Eigen::Vector3f* points, size_t n, const FitOptions& options,
                  const Eigen::Vector3d* anchor) {
  return fit_internal::FitImpl(points, n, options, nullptr, anchor, false);
}

PatchFit InitialPatchGuess(const Eigen::Vector3d* points, size_t n, const FitOptions& options,
                           const Eigen::Vector3d* anchor) {
  return fit_internal::FitImpl(points, n, options, nullptr, anchor, true);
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
