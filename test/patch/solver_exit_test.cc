// PatchFit::solver_exit (fit.h): the exit reason of the Levenberg-Marquardt solve the fit kept,
// "none" where no LM ran.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

bool IsConvergence(SolverExit exit) {
  return exit == SolverExit::kConvergedStep || exit == SolverExit::kConvergedGradient ||
         exit == SolverExit::kConvergedCost || exit == SolverExit::kConvergedExact ||
         exit == SolverExit::kStalled;
}

// A known paraboloid converges under every LM vertex model, and says by which rule: noise-free,
// and with Kinect noise except for kFree (whose vertex is not determined on noisy data, fit.h).
TEST(FitSolverExit, KnownParaboloidReportsAConvergedExit) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 90);
  for (CenterMode center : {CenterMode::kAuto, CenterMode::kFree, CenterMode::kCentroidLine,
                            CenterMode::kRay}) {
    FitOptions options;
    options.center = center;
    for (int trial = 0; trial < 20; ++trial) {
      const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
      auto points = SamplePatch(truth, 50, &rng);
      if (trial % 2 == 1 && center != CenterMode::kFree)
        points = test::AddKinectNoise(points, &rng);
      const PatchFit fit = FitPatch(points, options);
      SCOPED_TRACE("seed " + std::to_string(seed) + " center " + CenterModeName(center) +
                   " trial " + std::to_string(trial));
      ASSERT_EQ(fit.status, FitStatus::kOk);
      EXPECT_GT(fit.iterations, 0);
      EXPECT_TRUE(IsConvergence(fit.solver_exit)) << SolverExitName(fit.solver_exit);
      const std::string name = SolverExitName(fit.solver_exit);
      EXPECT_TRUE(name.rfind("converged_", 0) == 0 || name == "stalled") << name;
    }
  }
}

TEST(FitSolverExit, OneIterationReportsTheIterationLimit) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 91);
  FitOptions one;
  one.center = CenterMode::kCentroidLine;
  one.max_iterations = 1;  // The smallest FitOptions::Check allows.
  ASSERT_TRUE(one.Check());
  for (int trial = 0; trial < 20; ++trial) {
    const Patch truth = test::RandomPatch(SurfaceType::kHyperbolic, &rng);
    const PatchFit fit = FitPatch(test::AddKinectNoise(SamplePatch(truth, 50, &rng), &rng), one);
    SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
    EXPECT_EQ(fit.status, FitStatus::kNotConverged);
    EXPECT_EQ(fit.iterations, 1);
    EXPECT_EQ(fit.solver_exit, SolverExit::kMaxIterations);
    EXPECT_STREQ(SolverExitName(fit.solver_exit), "max_iterations");
  }
}

TEST(FitSolverExit, NoneWhereNoLmRan) {
  Rng rng(test::BaseSeed(), 92);
  const Patch truth = test::RandomPatch(SurfaceType::kElliptic, &rng);
  const auto points = SamplePatch(truth, 50, &rng);
  // The quartic jet is solved linearly.
  const PatchFit jet = FitPatch(points, AccurateFitOptions());
  ASSERT_TRUE(jet.ok());
  EXPECT_EQ(jet.iterations, 0);
  EXPECT_EQ(jet.solver_exit, SolverExit::kNone);
  const PatchFit guess = InitialPatchGuess(points.data(), points.size(), FitOptions());
  EXPECT_EQ(guess.solver_exit, SolverExit::kNone);
  const PatchFit few = FitPatch(std::vector<Eigen::Vector3d>(points.begin(), points.begin() + 3),
                                FitOptions());
  EXPECT_EQ(few.status, FitStatus::kTooFewPoints);
  EXPECT_EQ(few.solver_exit, SolverExit::kNone);
  EXPECT_STREQ(SolverExitName(SolverExit::kNone), "none");
  // Validation keeps the fit's exit.
  ValidationOptions strict;
  strict.max_curvature_per_m = -1000.0;
  strict.min_curvature_per_m = -2000.0;
  const PatchFit line = FitPatch(points, FitOptions());
  const PatchFit rejected =
      FitAndValidatePatch(points.data(), points.size(), FitOptions(), strict);
  EXPECT_EQ(rejected.status, FitStatus::kRejectedCurvature);
  EXPECT_EQ(rejected.solver_exit, line.solver_exit);
}

TEST(FitSolverExit, EveryExitHasItsOwnName) {
  const SolverExit all[] = {SolverExit::kNone,           SolverExit::kConvergedStep,
                            SolverExit::kConvergedGradient, SolverExit::kConvergedCost,
                            SolverExit::kConvergedExact, SolverExit::kStalled,
                            SolverExit::kMaxIterations,  SolverExit::kNonFinite,
                            SolverExit::kTargetOutOfReach};
  for (SolverExit a : all) {
    for (SolverExit b : all) {
      if (a != b) {
        EXPECT_STRNE(SolverExitName(a), SolverExitName(b));
      }
    }
  }
}

}  // namespace
}  // namespace trailpatch
