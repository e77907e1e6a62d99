// Patch fitting, the hot path of Stage IV (Steps 12-15: ~100 fits per frame): FitPatch on 50
// points of a rock-like patch with Kinect noise (convex elliptic, k = -4 and -2.5 1/m, 1.5 m from
// the sensor; patch_test_util.h RockNeighbourhood), which includes the initial guess, the LM
// solve(s), the bounds, the Euclidean residual and the coverage; next to the same algebraic fit
// done by a full ceres::Problem with automatic derivatives (DENSE_QR LM) from the same initial
// guess, on the centroid-line model our default settles on for noisy data, and on the free model.
// The reference times leave out the initial guess, the bounds, the residual and the coverage,
// which favours Ceres. Single-threaded. 64 neighbourhoods (different noise) are cycled so one
// lucky case does not set the time. fit100_ray/ours is the accurate profile's fit: the vertex on
// the seed's ray, the order-4 jet with a 2.5 cm kernel on 100 points (no LM solve);
// fit_ray_order/ours/order:K/n:N the same with surface order K on N points (2: the paraboloid's
// LM solve, the accurate profile before the jet).
//
//   build/bench/bench_patch_fit --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// After the table, "ratio" lines give the reference's median time over ours (> 1: we are faster).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "ceres_reference.h"
#include "patch_test_util.h"
#include "trailpatch/patch/fit.h"

namespace trailpatch {
namespace {

constexpr int kNeighbourhoods = 64;

struct Data {
  std::vector<std::vector<Eigen::Vector3d>> hoods;
  std::vector<Patch> guesses;  // InitialPatchGuess of each, the reference's start.
  std::vector<PatchFit> fits;  // Our results, for the residual / coverage benchmarks.
};

Data MakeData(int n) {
  Data d;
  for (int i = 0; i < kNeighbourhoods; ++i) {
    d.hoods.push_back(test::RockNeighbourhood(1000 + i, nullptr, n));
    const auto& h = d.hoods.back();
    d.guesses.push_back(InitialPatchGuess(h.data(), h.size(), FitOptions()).patch);
    d.fits.push_back(FitPatch(h, FitOptions()));
  }
  return d;
}

// n = 50: the paper's n_f; 100: the accurate profile's (AccurateNeighbourhoodOptions).
const Data& GetData(int n = 50) {
  static const Data d50 = MakeData(50), d100 = MakeData(100);
  return n == 100 ? d100 : d50;
}


void Report(benchmark::State& state, int ok, long iterations) {
  state.counters["ok_fraction"] = benchmark::Counter(ok, benchmark::Counter::kAvgIterations);
  state.counters["lm_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

// The seed-like anchor of a neighbourhood: its point nearest the centroid (the pipeline anchors
// the ray at the seed, the centre of the neighbourhood's ball).
Eigen::Vector3d Anchor(const std::vector<Eigen::Vector3d>& h) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& p : h) m += p;
  m /= static_cast<double>(h.size());
  size_t best = 0;
  for (size_t i = 1; i < h.size(); ++i)
    if ((h[i] - m).squaredNorm() < (h[best] - m).squaredNorm()) best = i;
  return h[best];
}

// Steps 12 + 14 + 15: FitPatch with the default options (FitOptions' centre kAuto, the paper
// profile's) or, with `ray`, the accurate profile's vertex on the ray through Anchor().
void FitWith(benchmark::State& state, const FitOptions& options, bool ray, int n = 50) {
  const Data& d = GetData(n);
  std::vector<Eigen::Vector3d> anchors;
  for (const auto& h : d.hoods) anchors.push_back(Anchor(h));
  size_t i = 0;
  int ok = 0;
  long its = 0;
  for (auto _ : state) {
    const std::vector<Eigen::Vector3d>& h = d.hoods[i];
    const PatchFit fit = FitPatch(h.data(), h.size(), options, nullptr, ray ? &anchors[i] : nullptr);
    benchmark::DoNotOptimize(fit.patch.k.data());
    ok += fit.ok();
    its += fit.iterations;
    i = (i + 1) % d.hoods.size();
  }
  Report(state, ok, its);
}

void FitDefault(benchmark::State& state) { FitWith(state, FitOptions(), false); }
// The accurate profile's fit on its 100 points (AccurateNeighbourhoodOptions).
void FitRay(benchmark::State& state) { FitWith(state, AccurateFitOptions(), true, 100); }
// The accurate profile's fit with another surface order (its kernel unchanged): the cost of the
// cubic (3) and quartic (4) nuisance terms, against the paraboloid alone (2).
void FitRayOrder(benchmark::State& state) {
  FitOptions o = AccurateFitOptions();
  o.surface_order = static_cast<int>(state.range(0));
  FitWith(state, o, true, static_cast<int>(state.range(1)));
}
// The same without the robust second jet (fit.robust_c 0): what its weights cost.
void FitRayPlain(benchmark::State& state) {
  FitOptions o = AccurateFitOptions();
  o.robust_c = 0.0;
  FitWith(state, o, true, 100);
}
void FitRayNoKernel(benchmark::State& state) {
  FitOptions o = AccurateFitOptions();
  o.ray_kernel_m = 0.0;
  FitWith(state, o, true);
}

// The same with the IROS 2011 weighted fit and the parameter covariance.
void FitWeightedCovariance(benchmark::State& state) {
  const Data& d = GetData();
  FitOptions options;
  options.weighted = true;
  options.compute_covariance = true;
  size_t i = 0;
  int ok = 0;
  long its = 0;
  for (auto _ : state) {
    const PatchFit fit = FitPatch(d.hoods[i], options);
    benchmark::DoNotOptimize(fit.covariance.data());
    ok += fit.ok();
    its += fit.iterations;
    i = (i + 1) % d.hoods.size();
  }
  Report(state, ok, its);
}

// Components on their own.
void EuclideanResidual(benchmark::State& state) {
  const Data& d = GetData();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EuclideanResidualRms(d.fits[i].patch, d.hoods[i].data(), d.hoods[i].size()));
    i = (i + 1) % d.hoods.size();
  }
}

void CoverageOnly(benchmark::State& state) {
  const Data& d = GetData();
  const FitOptions o;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeCoverage(d.fits[i].patch, d.hoods[i].data(), d.hoods[i].size(),
                                             o.coverage_cells_per_axis,
                                             o.coverage_min_points_per_cell));
    i = (i + 1) % d.hoods.size();
  }
}

void CeresLine(benchmark::State& state) {
  const Data& d = GetData();
  size_t i = 0;
  int ok = 0;
  long its = 0;
  for (auto _ : state) {
    const auto r = test::CeresReferenceFit(d.hoods[i], d.guesses[i], true);
    benchmark::DoNotOptimize(r.k.data());
    ok += r.converged;
    its += r.iterations;
    i = (i + 1) % d.hoods.size();
  }
  Report(state, ok, its);
}

void CeresFree(benchmark::State& state) {
  const Data& d = GetData();
  size_t i = 0;
  int ok = 0;
  long its = 0;
  for (auto _ : state) {
    const auto r = test::CeresReferenceFit(d.hoods[i], d.guesses[i], false);
    benchmark::DoNotOptimize(r.k.data());
    ok += r.converged;
    its += r.iterations;
    i = (i + 1) % d.hoods.size();
  }
  Report(state, ok, its);
}

BENCHMARK(FitDefault)->Name("fit50/ours")->Unit(benchmark::kMicrosecond);
BENCHMARK(FitRay)->Name("fit100_ray/ours")->Unit(benchmark::kMicrosecond);
BENCHMARK(FitRayPlain)->Name("fit100_ray_plain/ours")->Unit(benchmark::kMicrosecond);
BENCHMARK(FitRayOrder)
    ->Name("fit_ray_order/ours")
    ->ArgNames({"order", "n"})
    ->ArgsProduct({{2, 3, 4}, {50, 100}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(FitRayNoKernel)->Name("fit50_ray_no_kernel/ours")->Unit(benchmark::kMicrosecond);
BENCHMARK(FitWeightedCovariance)->Name("fit50_weighted_covariance/ours")->Unit(benchmark::kMicrosecond);
BENCHMARK(EuclideanResidual)->Name("euclidean_residual50/ours")->Unit(benchmark::kMicrosecond);
BENCHMARK(CoverageOnly)->Name("coverage50/ours")->Unit(benchmark::kMicrosecond);
BENCHMARK(CeresLine)->Name("fit50/ceres_line")->Unit(benchmark::kMicrosecond);
BENCHMARK(CeresFree)->Name("fit50/ceres_free")->Unit(benchmark::kMicrosecond);

// Console output plus "ratio" lines: reference median / our median.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      const bool single = r.run_type == Run::RT_Iteration && r.repetitions <= 1;
      if (median || single) times_us_[r.run_name.str()] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto ours = times_us_.find("fit50/ours");
    if (ours == times_us_.end()) return;
    std::printf("\nfit50/ours median %.2f us (target <= 25 us)\n", ours->second);
    const auto accurate = times_us_.find("fit100_ray/ours");
    if (accurate != times_us_.end())
      std::printf("fit100_ray/ours (accurate profile) median %.2f us (target <= 25 us)\n",
                  accurate->second);
    for (const char* ref : {"fit50/ceres_line", "fit50/ceres_free"}) {
      const auto it = times_us_.find(ref);
      if (it == times_us_.end()) continue;
      std::printf("ratio %-18s / fit50/ours = %6.1f  (%.2f us / %.2f us)\n", ref,
                  it->second / ours->second, it->second, ours->second);
    }
  }

 private:
  std::map<std::string, double> times_us_;
};

}  // namespace
}  // namespace trailpatch

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  trailpatch::GetData();
  trailpatch::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
