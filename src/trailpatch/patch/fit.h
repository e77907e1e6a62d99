// Patch fitting (ICRA 2014 Step 12; IROS 2011; the slides' "Patch Fitting with Uncertainty
// Propagation") and validation (Steps 13-15; ICRA 2013; the slides' "Patch Validation").
//
// Contract. FitPatch() takes n points in one frame (the sensor's frame in the pipeline: the
// viewpoint option is the sensor position in it, default the origin), returns a PatchFit by value
// and never throws for bad data: too few / non-finite / degenerate points, a neighbourhood across
// a depth jump, or no convergence come back as a FitStatus with every numeric output finite (0
// when unknown). It allocates one buffer per call for n > 64 points only, keeps no state and is
// safe to call from many threads at once. Options are checked by the caller (Check()); FitPatch
// assumes valid options. Dependencies: Eigen and geometry/so3.h.
//
// Algorithm (all in double; points are first centred on their centroid m to keep digits).
//  1. Input checks: n >= 6 (a paraboloid has 8 parameters but 6 points already pin a quadric
//     graph), all coordinates finite.
//  2. Depth jump: depths s_i = (p_i - viewpoint) . v along the mean viewing ray v. Sorted, a gap
//     s_(j+1) - s_(j) >= max(depth_jump_min_gap_m, depth_jump_gap_fraction * (s_max - s_min))
//     with at least depth_jump_min_side_points points on each side is a depth discontinuity:
//     a continuous surface (even at grazing incidence) has gaps of ~ln(n)/n of its depth range,
//     two separated layers one of nearly the whole range.
//  3. Plane (PCA): eigenvalues l0 <= l1 <= l2 of the 3x3 scatter / n. Coincident if
//     sqrt(l2) < min_extent_m, collinear if sqrt(l1) < min_aspect * sqrt(l2). Normal n0 = the l0
//     eigenvector turned toward the viewpoint; rho = sqrt(l1 + l2) is the RMS in-plane radius
//     that scales every tolerance below.
//  4. Initial guess: in the PCA frame, linear least squares for
//     z = 1/2 (a x^2 + 2 b xy + c y^2) + d x + e y + f (6x6 normal equations, coordinates scaled
//     by 1/rho; a pivot ratio below 1e-12 means the points do not pin a quadric: degenerate).
//     The guess is the osculating paraboloid of that graph over the centroid: normal
//     (-d, -e, 1)/W, W = sqrt(1 + d^2 + e^2); principal curvatures and directions from the
//     shape operator I^-1 II with I = [1+d^2, de; de, 1+e^2], II = [a, b; b, c] / W.
//  5. Levenberg-Marquardt on the algebraic residual of Eq. 1 (halved):
//       e_i = 1/2 (kx x_i^2 + ky y_i^2) - z_i,  (x_i, y_i, z_i) = R^T (p_i - c),
//     state (kx, ky, R, c) updated as k += dk, R <- R Exp(dw), c += R dc, analytic Jacobian
//       de/dk = (x^2/2, y^2/2),  de/dw = g x q,  de/dc = -g,  g = (kx x, ky y, -1), q = (x, y, z).
//     Weighted (IROS 2011) when `weighted`: residual e_i / sigma_i with
//       sigma_i^2 = g_i^T (R^T Sigma_i R) g_i   (first-order variance of e_i, Sigma_i the point
//     covariance), the weights fixed during a solve and recomputed once at its solution followed
//     by a second solve (two rounds of iterative reweighting).
//     Steps solve (A + lambda D) delta = -b, A = J^T W J, b = J^T W e, D = diag(A) of the scaled
//     problem (k * rho, w, c / rho; entries clamped to >= 1e-12 trace / N), lambda starts at
//     1e-4 and follows Nielsen's rule (x max(1/3, 1 - (2 rho_gain - 1)^3) on success, x nu,
//     nu *= 2 on failure). A solve has converged (reached a stationary point within tolerance)
//     when any of these holds:
//       step       the scaled step max(|dk| rho, |dw|, |dc| / rho) <= step_tolerance;
//       gradient   the squared Newton decrement b_s^T A_s^-1 b_s (the cost the undamped
//                  Gauss-Newton step could still remove) <= gradient_tolerance * cost, checked
//                  at every new linearisation;
//       cost       an accepted step lowered the cost by <= cost_tolerance * cost;
//       exact      the cost is <= 1e-28 n rho^2 w (exact data; w the mean weight);
//       stalled    the solve ran out of iterations, or every step was rejected up to
//                  lambda = 1e32, but the cost fell by <= 5 cost_tolerance * cost over the last
//                  5 iterations: it no longer decreases (quantised depth, float32 rounding), so
//                  the point reached is the minimum to within what the data resolve.
//     Otherwise (out of iterations while still descending, or a non-finite step): not
//     converged, and the fit's status is kNotConverged unless kAuto falls back (below).
//     Why these values (FitOptions): at 1e-8 the stop is ~1e-3 standard deviations from the
//     exact minimum, far below the noise, and tighter rules fail on real data only because the
//     cost of quantised / float32 points stops falling smoothly. Measured on the 3 real PCL floor
//     frames (test/patch/real_floor_test.cc, 1415 neighbourhoods each of the raw and the
//     bilateral-filtered cloud): kAuto and kCentroidLine converge on all of them (the old 1e-10
//     step / 1e-12 cost rules left 1 raw neighbourhood not converged); kFree does not converge on
//     23% (raw) / 40% (filtered) of them (33% / 56% with the previous step 1e-10 and cost
//     1e-12 and no gradient rule): on these nearly flat patches the free vertex is not
//     determined and LM is still sliding it, the cost falling ~1e-6 per iteration, when
//     max_free_iterations runs out. That is kAuto's reason to exist, not a tolerance problem.
//     Centre. A paraboloid fitted freely (8 parameters) is nearly degenerate: turning it about
//     its centre of curvature (tilt phi, vertex slid by phi / k) changes the surface only through
//     the 4th-order difference between a paraboloid and a sphere, so with sensor noise the
//     vertex wanders off the data (the scaled normal matrix has condition ~1e7 for k ~ 2 1/m over
//     a 10 cm patch). Hence SPL's "ccon": first solve with the vertex on the line through the
//     centroid along n0, c = m + t n0 (6 parameters: k, w, t; well conditioned). Then
//       kCentroidLine  keep that;
//       kFree          refine all 8 parameters from it (exact for any noise-free paraboloid);
//       kAuto          refine only where the data ask for it: a Gauss-Newton probe step of the
//                      free model must predict an F statistic ((RSS_line - RSS_free) / 2) /
//                      (RSS_free / (n - 8)) >= free_center_min_f without sliding the vertex more
//                      than max_center_offset_ratio * rho off the centroid's axis; the refined
//                      fit is kept if it converges, stays within that offset and its F passes
//                      too. Noise-free paraboloids (F -> inf) come out exact; noisy neighbourhoods
//                      keep the centroid-line solution. The refinement gives up early (keeping
//                      the line solution) once, at a new linearisation, even its undamped
//                      Gauss-Newton model predicts a cost above the one the F test needs,
//                      RSS_line / (1 + 2 free_center_min_f / (n - 8)) (unweighted fits; on
//                      smooth filtered floor data this halves the iterations spent).
//       kRay           the vertex on the viewing ray from the viewpoint through an anchor point
//                      (the seed, or the footstep's pixel; the centroid when none is given),
//                      c = viewpoint + t u: 6 parameters as the centroid line, never freed. The
//                      patch then describes the surface where that ray meets it, i.e. where the
//                      foot is, not the centroid of a neighbourhood that may be one-sided (a
//                      convex top seen obliquely). The initial guess is the osculating paraboloid
//                      of the step-4 quadric where the ray first meets it (the ray's point
//                      closest to the centroid when it misses). Covariance: as the centroid line,
//                      but the ray does not move with the points.
//                      With ray_kernel_m > 0 the points are weighed by a Gaussian kernel about
//                      that vertex guess, and the jet of the surface (a graph z = g(x, y) of
//                      degree surface_order in the PCA frame, a weighted linear least-squares
//                      fit; Cazals & Pouget 2005) is met by the ray (Newton): its osculating
//                      paraboloid there is the LM's start (surface_order 2; the kernel is then
//                      centred on it) or, for surface_order 3 and 4, the first of two jets: the
//                      second is fitted in the first one's tangent frame about its vertex (a graph
//                      in a tilted frame is no polynomial, so the first is off by O(tilt); the
//                      second is exact for noise-free paraboloids) and is the solution, without
//                      LM (iterations 0). Where a jet is not determined (too few or collinear
//                      points for its terms), the paraboloid's LM solve as for surface_order 2.
//     The free model does not move the vertex along an axis with |k| < tol (a cylinder's axis, a
//     plane: pure gauge freedoms) nor turn about z when |kx - ky| < tol (a circular patch).
//  6. Canonical frame: normal toward the viewpoint (else R <- R diag(1,-1,-1), k <- -k); type by
//     ClassifySurface(kx, ky, curvature_tolerance_per_m); 90 degree turns about z put the straight
//     axis of a cylindric patch on x and otherwise order kx <= ky; of R and R Rz(pi) the one with
//     the smaller rotation angle is kept. None of these changes the surface.
//  7. Bounds (Step 12, "fit probabilistically using moments to include 95%"): S = (1/n) sum u u^T,
//     u = the local xy of each point (moments about the centre c, where the boundary is
//     centred). With P = boundary_probability:
//       ellipse    d_i = sqrt(q2 S_ii), q2 = -2 ln(1 - P) (chi-square 2 dof; 5.991 for 95%)
//       circle     d = sqrt(q2 (S_xx + S_yy) / 2)
//       rectangle  d_i = z S_ii^1/2, z = Phi^-1((1 + P) / 2) per axis (1.960 for 95%)
//     The axes are the curvature axes (a paraboloid's frame cannot turn about z without changing
//     kx, ky), so the ellipse is exact when S is diagonal there; for strongly correlated points the
//     contained fraction falls to P(chi2_1 <= q2 / 2) (91.6% for 95%) at worst.
//  8. Euclidean residual (Step 14): RMS over all points of the exact point-to-paraboloid distance
//     (DistanceToParaboloid), not the algebraic value.
//  9. Coverage (Step 15; ICRA 2013): the bounds' box [-dx, dx] x [-dy, dy] is cut into
//     coverage_cells_per_axis^2 cells; cells whose centre is inside the boundary count; a cell is
//     good with >= coverage_min_points_per_cell points; coverage = good / counted cells.
// 10. Covariance of (kx, ky, r, c) (IROS 2011), optional: point covariances Sigma_i as given or
//     from the Kinect model, propagated to first order through the solution by the implicit
//     function theorem with the Gauss-Newton Hessian H = J^T W J (W = diag(1/sigma_i^2) for the
//     weighted fit, I otherwise, giving the sandwich form H^-1 J^T diag(sigma^2) J H^-1), and
//     for the centroid-line model also through the line itself (centroid m and PCA normal n0
//     move with the points; see covariance.cc). H^-1 is the pseudo-inverse of the scaled
//     matrix dropping eigenvalues below 1e-10 of the largest: directions the points do not
//     determine (turning a circular or plane patch about its normal) get 0 variance and
//     covariance_rank < 6 (line) / 8 (free) says so. A jet (surface_order 3, 4) is propagated
//     through the ray's line model with its higher-order terms as extra unknowns (their values
//     in the patch's frame by least squares); they are not counted in covariance_rank. This is
//     the first-order covariance of that model's solution, which the jet equals for noise-free
//     data and approximates to first order otherwise.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "trailpatch/patch/patch.h"
#include "trailpatch/patch/thresholds.h"

namespace trailpatch {

// Kinect v1 range noise (Nguyen, Izadi & Lovell 2012), the default point covariance:
//   axial   sigma_z = axial_base_m + axial_quadratic_per_m (z - axial_offset_m)^2 along the ray,
//   lateral sigma_l = lateral_px z / focal_px across it,
// with z the range from the viewpoint (within +-30 deg of the optical axis it is within 15% of
// the depth coordinate the model was measured with).
struct KinectNoiseModel {
  double axial_base_m = 0.0012;         // [m]
  double axial_quadratic_per_m = 0.0019;  // [1/m]
  double axial_offset_m = 0.4;          // [m]
  double lateral_px = 0.8;              // [px]
  double focal_px = 525.0;              // [px]

  bool Check(std::string* why = nullptr) const;
  // [m^2] covariance of a point p [m] seen from `viewpoint` [m]; isotropic lateral only at p ==
  // viewpoint.
  Eigen::Matrix3d Covariance(const Eigen::Vector3d& p, const Eigen::Vector3d& viewpoint) const;
};

enum class CenterMode { kAuto, kFree, kCentroidLine, kRay };
const char* CenterModeName(CenterMode mode);  // "auto", "free", "centroid_line", "ray"
bool ParseCenterMode(const std::string& name, CenterMode* mode);

struct FitOptions {
  // Step 6 type selection [1/m]. SPL's default; small enough to keep real rock curvature
  // (Table I: |k| of a few 1/m) out of the plane / cylindric labels.
  double curvature_tolerance_per_m = 0.1;
  // Step 7: probability the bounds contain (Step 12: 95%).
  double boundary_probability = 0.95;
  // [m] Sensor position in the points' frame: the normal is turned toward it and depth jumps are
  // measured along the ray from it.
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();

  // Step 5.
  CenterMode center = CenterMode::kAuto;
  double max_center_offset_ratio = 0.5;  // [1] kAuto: free vertex offset limit, in units of rho.
  // [1] kAuto: F statistic the free vertex must reach: the 0.999 quantile of F(2, 42) is 8.2 (50
  // points), so pure noise refines about once in 1000 neighbourhoods.
  double free_center_min_f = 10.0;
  // [m] kRay: the fit weighs point i by exp(-d_i^2 / (2 s^2)), d_i its distance from the vertex
  // guess on the ray (a kernel-weighted local fit, so the patch describes the surface at the
  // contact point rather than an average over its whole foot-sized disc); 0: unweighted.
  double ray_kernel_m = 0.0;
  // [2, 3, 4] kRay: order of the local surface polynomial (the jet) step 5 fits. 2: the
  // paraboloid, solved by LM as above (the paper's model). 3 and 4: a cubic / quartic jet
  // (step 5, kRay below), whose extra terms follow a curvature that changes across the
  // foot-sized disc (a stone's flank, a ridge's shoulder, the rim of a hollow). They have no
  // slope and no curvature at the vertex, so the patch is still a paraboloid, the surface's
  // second-order Taylor model there, without the bias such a change puts into a paraboloid fit;
  // the price is variance (more unknowns from the same points). The patch's residual (step 8),
  // bounds and coverage are the paraboloid's; its covariance (step 10) counts the extra terms as
  // nuisance unknowns.
  int surface_order = 2;
  // [1] surface_order 3, 4: the second jet's points are also weighed by Tukey's biweight
  // (1 - (e_i / (c s))^2)^2 (0 beyond c s) of their residual e_i from the first jet, s = 1.4826
  // median |e_i| (a robust sigma). Points the jet does not describe (another stone's flank, the far
  // side of a ledge or a crevice inside the 10 cm ball) then stop bending the patch; 0: off.
  // (surface_order 2 has no second jet: ignored there, so an accurate profile switched to the
  // paraboloid needs no other change.)
  double robust_c = 0.0;
  int max_iterations = 50;               // Per LM solve (centroid-line model).
  int max_free_iterations = 30;          // Free refinement solve.
  // Stopping rules (step 5 above says how each is measured). Kinect depth is quantised (1 mm
  // steps, disparity steps of several mm at 2 m) and float32 points carry ~1e-7 m of rounding, so
  // the algebraic cost stops falling smoothly near 1e-9 of itself: tighter values only turn
  // finished fits into kNotConverged. At these values the solution is within ~1e-3 standard
  // deviations of the exact minimum (a Mahalanobis distance of sqrt(1e-8 (n - 8)) for n points).
  double step_tolerance = 1e-9;          // [1] Scaled step: 1e-9 rho of vertex travel, 1e-9 rad.
  double cost_tolerance = 1e-8;          // [1] Relative cost decrease of an accepted step.
  double gradient_tolerance = 1e-8;      // [1] Newton decrement b^T A^-1 b relative to the cost.
  bool weighted = false;                 // IROS 2011 weighted fit (the paper's Step 12 does not).
  bool compute_covariance = false;       // Step 10.
  KinectNoiseModel noise;                // Point covariances when none are passed in.

  // Steps 1-3.
  double min_extent_m = 1e-5;             // [m] Coincident below this RMS spread.
  double min_aspect = 1e-2;               // [1] Collinear below this in-plane aspect ratio.
  double depth_jump_min_gap_m = 0.02;     // [m]
  double depth_jump_gap_fraction = 0.5;   // [1] Of the depth range.
  int depth_jump_min_side_points = 3;     // Points needed on each side of a gap.

  // Step 9. 3 x 3 cells (all 9 have their centre inside an ellipse) suit n_f = 50 points: measured
  // over 1000 well-sampled noisy neighbourhoods of every type, none falls below 20% good cells,
  // while 44 points in a 2 cm cluster plus 6 spread to 15 cm (moments inflate the bounds) fail
  // 200 of 200 times. 4 x 4 wrongly rejects 7% of the good ones, 5 x 5 91% (the slides' 50 cells
  // were for 100 points).
  int coverage_cells_per_axis = 3;
  int coverage_min_points_per_cell = 5;  // Slides: "good cell: 5 pts threshold".

  bool Check(std::string* why = nullptr) const;
};

// The fit of the pipeline's accurate profile (pipeline/options.h) and of the footstep patch:
// these defaults with the vertex on the anchor's ray (kRay).
FitOptions AccurateFitOptions();

enum class FitStatus {
  kOk,
  kTooFewPoints,
  kNonFiniteInput,
  kDegenerate,  // Coincident, collinear, or not pinning a quadric.
  kDepthJump,
  kNotConverged,
  kRejectedCurvature,  // Validation (Step 13).
  kRejectedResidual,   // Validation (Step 14).
  kRejectedCoverage,   // Validation (Step 15).
};
// "ok", "too_few_points", "non_finite_input", "degenerate", "depth_jump", "not_converged",
// "rejected_curvature", "rejected_residual", "rejected_coverage".
const char* FitStatusName(FitStatus status);

// Why the Levenberg-Marquardt solve whose solution the fit kept stopped (step 5 says how each
// rule is measured; with two weighted rounds, the second round's). The converged ones and
// kStalled are convergence; kMaxIterations and kNonFinite are not (status kNotConverged).
enum class SolverExit {
  kNone,               // No LM ran: a jet (surface_order 3, 4), InitialPatchGuess, or a failure
                       // before step 5.
  kConvergedStep,      // step
  kConvergedGradient,  // gradient
  kConvergedCost,      // cost
  kConvergedExact,     // exact
  kStalled,            // stalled
  kMaxIterations,      // Out of iterations (or every step rejected) while still descending.
  kNonFinite,          // A non-finite cost or step.
  // kAuto's free refinement gave up: its Gauss-Newton model no longer reaches the cost the F test
  // needs. That solution is never kept, so a PatchFit does not report it.
  kTargetOutOfReach,
};
// "none", "converged_step", "converged_gradient", "converged_cost", "converged_exact", "stalled",
// "max_iterations", "non_finite", "target_out_of_reach".
const char* SolverExitName(SolverExit exit);

struct PatchFit {
  FitStatus status = FitStatus::kTooFewPoints;
  Patch patch;           // Valid when status is kOk or a rejection; zeros when the fit failed.
  int num_points = 0;
  int iterations = 0;    // LM iterations over all solves.
  SolverExit solver_exit = SolverExit::kNone;  // Of the solve that was kept.
  // The vertex stayed on the centroid line (kCentroidLine, or kAuto without refinement); false
  // for kRay, whose vertex is on the anchor's ray.
  bool center_on_centroid_line = false;
  double algebraic_rms_m = 0.0;  // [m] RMS of e_i (unweighted).
  double residual_rms_m = 0.0;   // [m] Euclidean residual (Step 14).
  double coverage = 0.0;         // [1] Good / counted cells (Step 15).
  int coverage_good_cells = 0;
  int coverage_cells = 0;
  bool has_covariance = false;
  // Of (kx [1/m], ky [1/m], r [rad] x3, c [m] x3), world frame; zero unless has_covariance.
  Eigen::Matrix<double, 8, 8> covariance = Eigen::Matrix<double, 8, 8>::Zero();
  int covariance_rank = 0;

  bool ok() const { return status == FitStatus::kOk; }
  // Covariance [rad^2] of the normal n = R e_z (3x3, rank 2), from the rotation block.
  Eigen::Matrix3d NormalCovariance() const;
};

// Steps 1-10. `point_covariances` (world frame, [m^2], n of them) is optional: when null the
// Kinect model is used (only if weighted or compute_covariance). `anchor` (kRay only, else
// ignored): any point of the ray from the viewpoint the vertex must lie on, e.g. the seed point
// or a pixel's back-projection; null: the ray through the centroid. A non-finite anchor is
// kNonFiniteInput.
PatchFit FitPatch(const Eigen::Vector3d* points, size_t n, const FitOptions& options,
                  const Eigen::Matrix3d* point_covariances = nullptr,
                  const Eigen::Vector3d* anchor = nullptr);
PatchFit FitPatch(const Eigen::Vector3f* points, size_t n, const FitOptions& options,
                  const Eigen::Vector3d* anchor = nullptr);
inline PatchFit FitPatch(const std::vector<Eigen::Vector3d>& points, const FitOptions& options) {
  return FitPatch(points.data(), points.size(), options);
}
inline PatchFit FitPatch(const std::vector<Eigen::Vector3f>& points, const FitOptions& options) {
  return FitPatch(points.data(), points.size(), options);
}

// Steps 1-4 and 6-7 only: the initial guess LM starts from (tests, reference solvers).
PatchFit InitialPatchGuess(const Eigen::Vector3d* points, size_t n, const FitOptions& options,
                           const Eigen::Vector3d* anchor = nullptr);

// Step 8 and 9 on their own, for any patch and points (world frame).
double EuclideanResidualRms(const Patch& patch, const Eigen::Vector3d* points, size_t n);
struct Coverage {
  int good_cells = 0;
  int cells = 0;
  double fraction = 0.0;
};
Coverage ComputeCoverage(const Patch& patch, const Eigen::Vector3d* points, size_t n,
                         int cells_per_axis, int min_points_per_cell);

// Step 7 quantiles: -2 ln(1 - P) and Phi^-1((1 + P) / 2), 0 < P < 1.
double EllipseQuantile(double probability);
double RectangleQuantile(double probability);

// Steps 13-15 (the paper's values; ICRA 2013 / slides for coverage).
struct ValidationOptions {
  double min_curvature_per_m = Thresholds().kmin_min;  // [1/m] Step 13: reject kmin below.
  double max_curvature_per_m = Thresholds().kmax_max;  // [1/m] Step 13: reject kmax above.
  double max_residual_rms_m = 0.01;    // [m] Step 14: d_max.
  // Step 15 ("could also be applied ... but we did not integrate it here yet"): off reproduces the
  // paper's pipeline exactly.
  bool check_coverage = true;
  double min_coverage = 0.2;  // [1] Slides: "bad patch: less than 20% good cells".

  bool Check(std::string* why = nullptr) const;
};

// kOk or the first failed test in the paper's order (curvature, residual, coverage); a fit that
// already failed keeps its status.
FitStatus ValidatePatch(const PatchFit& fit, const ValidationOptions& options);
// FitPatch then ValidatePatch, the status replaced by the validation's.
PatchFit FitAndValidatePatch(const Eigen::Vector3d* points, size_t n, const FitOptions& fit_options,
                             const ValidationOptions& validation_options,
                             const Eigen::Matrix3d* point_covariances = nullptr,
                             const Eigen::Vector3d* anchor = nullptr);

}  // namespace trailpatch
