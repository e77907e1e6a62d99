// Our hand-written LM (lm_solver.h) against a full ceres::Problem with automatic derivatives on the
// same algebraic residual from the same start: the two must find the same minimum. With tight
// stopping tolerances (those of the reference) they agree to 1e-6 1/m and 1e-7 rad, which checks
// the analytic Jacobians and the LM loop; with the default tolerances (fit.h, step 5) our fit
// stops within a small fraction of its own standard deviation of that minimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ceres_reference.h"
#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/patch/fit.h"

namespace trailpatch {
namespace {

// Curvature pairs compared as sorted sets (the frames may differ by a 90 degree turn).
void ExpectSameSurface(const PatchFit& ours, const test::CeresReferenceResult& ref, double k_tol,
                       double angle_tol, double c_tol) {
  const double kmin = std::min(ref.k.x(), ref.k.y()), kmax = std::max(ref.k.x(), ref.k.y());
  // The reference's normal may point either way: our frame faces the sensor, flipping k.
  const bool flipped = ours.patch.Normal().dot(ref.Normal()) < 0;
  const double s = flipped ? -1.0 : 1.0;
  EXPECT_NEAR(ours.patch.kmin(), std::min(s * kmin, s * kmax), k_tol);
  EXPECT_NEAR(ours.patch.kmax(), std::max(s * kmin, s * kmax), k_tol);
  EXPECT_LT(test::AngleBetween(ours.patch.Normal(), s * ref.Normal()), angle_tol);
  EXPECT_LT((ours.patch.c - ref.c).norm(), c_tol);
}

// The reference's own tolerances (ceres_reference.h: function and parameter 1e-14).
FitOptions Tight(CenterMode center) {
  FitOptions o;
  o.center = center;
  o.step_tolerance = 1e-14;
  o.cost_tolerance = 1e-14;
  o.gradient_tolerance = 1e-16;
  o.max_iterations = 200;
  o.max_free_iterations = 200;
  return o;
}

TEST(CeresReference, CentroidLineModelAgreesOnNoisyPatches) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 40);
  const FitOptions tight = Tight(CenterMode::kCentroidLine);
  FitOptions defaults;
  defaults.center = CenterMode::kCentroidLine;
  defaults.compute_covariance = true;
  for (int trial = 0; trial < 200; ++trial) {
    const Patch truth = test::RandomPatch(static_cast<SurfaceType>(trial % 5), &rng);
    const auto pts = test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng);
    const PatchFit ours = FitPatch(pts, tight);
    ASSERT_TRUE(ours.ok()) << "seed " << seed << " trial " << trial;
    const PatchFit guess = InitialPatchGuess(pts.data(), pts.size(), tight);
    const test::CeresReferenceResult ref = test::CeresReferenceFit(pts, guess.patch, true);
    ASSERT_TRUE(ref.converged) << trial;
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    ExpectSameSurface(ours, ref, 1e-6, 1e-7, 1e-8);
    const double ref_rms = std::sqrt(2.0 * ref.cost / pts.size());
    EXPECT_NEAR(ours.algebraic_rms_m, ref_rms, 1e-12);
    // Default tolerances: the same minimum to 1e-7 of the cost (ten times cost_tolerance: on a
    // problem with non-zero residuals Gauss-Newton converges linearly, so the gap left can exceed
    // the last step's decrease) and to 1% of the fit's standard deviations (the rules promise
    // ~1e-3).
    const PatchFit fit = FitPatch(pts, defaults);
    ASSERT_TRUE(fit.ok() && fit.has_covariance);
    EXPECT_LE(fit.algebraic_rms_m * fit.algebraic_rms_m, ref_rms * ref_rms * (1 + 1e-7))
        << "relative cost gap " << fit.algebraic_rms_m * fit.algebraic_rms_m / (ref_rms * ref_rms) - 1;
    const double sd_kmin = std::sqrt(fit.covariance(0, 0)), sd_kmax = std::sqrt(fit.covariance(1, 1));
    const double sd_normal = std::sqrt(fit.NormalCovariance().trace());
    ExpectSameSurface(fit, ref, 0.01 * std::min(sd_kmin, sd_kmax), 0.01 * sd_normal,
                      0.01 * std::sqrt(fit.covariance.block<3, 3>(5, 5).trace()));
  }
}

TEST(CeresReference, FreeModelAgreesOnNoiseFreePatches) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 41);
  // Noise-free data: a zero-residual problem, where both converge quadratically to the exact
  // surface, so the default tolerances already agree to 1e-6.
  FitOptions options;
  options.center = CenterMode::kFree;
  for (int trial = 0; trial < 100; ++trial) {
    // The vertex is determined for curved types; planes and cylinders slide (gauge freedom).
    const SurfaceType type = trial % 3 == 0 ? SurfaceType::kElliptic
                             : trial % 3 == 1 ? SurfaceType::kHyperbolic
                                              : SurfaceType::kCircular;
    const Patch truth = test::RandomPatch(type, &rng);
    const auto pts = SamplePatch(truth, 50, &rng);
    const PatchFit ours = FitPatch(pts, options);
    ASSERT_TRUE(ours.ok()) << trial;
    const PatchFit guess = InitialPatchGuess(pts.data(), pts.size(), options);
    const test::CeresReferenceResult ref = test::CeresReferenceFit(pts, guess.patch, false);
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    ExpectSameSurface(ours, ref, 1e-6 * std::max(1.0, std::abs(truth.kmax())), 1e-7, 1e-7);
  }
}

}  // namespace
}  // namespace trailpatch
