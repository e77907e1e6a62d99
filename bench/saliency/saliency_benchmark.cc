// Speed of stages I-III and the step-11 neighbourhood (paper Sec. III-A: stage I ~20 ms, stages
// II-III ~35 ms on one 2.5 GHz core), each beside PCL's equivalent on the same input so the
// output is also a ratio. Targets (issue): stage I <= 3 ms, stages II-III <= 2 ms and >= 2x faster
// than PCL's IntegralImageNormalEstimation, neighbourhood <= 20 us per seed; one thread.
// Run: build/bench/saliency_benchmark --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
//
// The frame is built here (not by the synth module): a Kinect-like camera 1 m above a trail
// sloping up 6 deg, pitched 40 deg down (the fixation point is near the image centre), with 60
// half-buried spherical rocks, ray-cast exactly, plus depth noise 1.5e-3 z^2 m and 1% dropouts.
#include <benchmark/benchmark.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/filters/fast_bilateral.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/organized.h>

#include <cmath>
#include <vector>

#include "pcl_oracle.h"
#include "trailpatch/saliency/bilateral.h"
#include "trailpatch/saliency/downsample.h"
#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/saliency/normal_batch.h"
#include "trailpatch/saliency/normals.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/saliency/saliency.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

struct Scene {
  Intrinsics k;
  Eigen::Vector3d gravity;
  DepthImage depth;
  PreprocessedFrame pre;
  SaliencyResult saliency;
};

const Scene& TheScene() {
  static const Scene scene = [] {
    Scene s;
    const double pitch = 40.0 * M_PI / 180.0, slope = 6.0 * M_PI / 180.0;
    s.gravity = Eigen::Vector3d(0, std::cos(pitch), std::sin(pitch));
    const Eigen::Vector3d up = -s.gravity;
    const Eigen::Vector3d ahead(0, -std::sin(pitch), std::cos(pitch));  // Horizontal, forward.
    // The trail rises ahead: tilt the ground's up normal back by `slope` about the camera x axis.
    const Eigen::Vector3d n = (std::cos(slope) * up - std::sin(slope) * ahead).normalized();
    const double height = 1.0;  // [m] n . p + height = 0 on the ground
    Rng rng(20140531, 7);
    struct Rock {
      Eigen::Vector3d c;
      double r;
    };
    std::vector<Rock> rocks;
    for (int i = 0; i < 60; ++i) {
      const double fwd = rng.Uniform(0.4, 3.0), side = rng.Uniform(-1.5, 1.5);
      const double radius = rng.Uniform(0.04, 0.25);
      // A ground point ahead, then the centre sunk to leave a cap of 20-70% of the radius.
      Eigen::Vector3d g0 = fwd * ahead + side * Eigen::Vector3d::UnitX();
      g0 -= (n.dot(g0) + height) * n;
      rocks.push_back({g0 + n * radius * rng.Uniform(-0.8, 0.4), radius});
    }
    s.depth = DepthImage(s.k.width, s.k.height, kInvalidDepth);
    for (int v = 0; v < s.k.height; ++v)
      for (int u = 0; u < s.k.width; ++u) {
        const Eigen::Vector3d d((u - s.k.cx) / s.k.fx, (v - s.k.cy) / s.k.fy, 1.0);  // t = z
        double t = 1e9;
        if (n.dot(d) < 0) t = -height / n.dot(d);
        for (const Rock& r : rocks) {
          const double a = d.squaredNorm(), b = d.dot(r.c), c = r.c.squaredNorm() - r.r * r.r;
          const double disc = b * b - a * c;
          if (disc < 0) continue;
          const double t0 = (b - std::sqrt(disc)) / a;
          if (t0 > 0 && t0 < t) t = t0;
        }
        if (t > 5.0 || rng.Uniform() < 0.01) continue;
        s.depth(u, v) = static_cast<float>(t + rng.Normal(0.0, 1.5e-3 * t * t));
      }
    s.pre = Preprocess(s.depth, s.k);
    s.saliency = ComputeSaliency(s.pre.down_cloud, s.pre.down_intrinsics, s.gravity);
    return s;
  }();
  return scene;
}

using test::ToPcl;

// The window PCL gets: our N window side at the fixation point's depth (2 r f / Z, odd).
int PclWindowSide(const Scene& s, double scale) {
  const double z = s.saliency.fixation_point.z();
  return 2 * HalfWindowPx(z, scale, s.pre.down_intrinsics, NormalOptions{}).x() + 1;
}

// Steps 2-4: filter, downsample, back-project D; with Arg 1 also the full-resolution C (the
// pipeline does not build C: its neighbourhood search reads the filtered depth).
void BM_StageI(benchmark::State& state) {
  const Scene& s = TheScene();
  PreprocessedFrame out;
  const bool full_cloud = state.range(0) != 0;
  for (auto _ : state) {
    Preprocess(s.depth, s.k, PreprocessOptions{}, &out, full_cloud);
    benchmark::DoNotOptimize(out.down_cloud.points.data());
  }
}
BENCHMARK(BM_StageI)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_BilateralOnly(benchmark::State& state) {  // Step 3 alone (640x480 depth).
  const Scene& s = TheScene();
  DepthImage out;
  for (auto _ : state) {
    BilateralFilterDepth(s.depth, BilateralOptions{}, &out);
    benchmark::DoNotOptimize(out.data.data());
  }
}
BENCHMARK(BM_BilateralOnly)->Unit(benchmark::kMillisecond);

void BM_MedianDownsampleOnly(benchmark::State& state) {  // Step 4 alone.
  const Scene& s = TheScene();
  DepthImage out;
  for (auto _ : state) {
    MedianDownsample(s.pre.depth_m, DownsampleOptions{}, &out);
    benchmark::DoNotOptimize(out.data.data());
  }
}
BENCHMARK(BM_MedianDownsampleOnly)->Unit(benchmark::kMillisecond);

void BM_PclFastBilateral(benchmark::State& state) {  // PCL's step 3 on the same 640x480 frame.
  const Scene& s = TheScene();
  const auto in = ToPcl(BackProject(s.depth, s.k));
  pcl::FastBilateralFilter<pcl::PointXYZ> filter;  // Defaults: sigma_s 15 px, sigma_r 0.05 m.
  filter.setInputCloud(in);
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto _ : state) {
    filter.filter(out);
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_PclFastBilateral)->Unit(benchmark::kMillisecond);

// Steps 5-9: f, seeds, integral images, N, N_s, DoN, DoNG.
void BM_StagesII_III(benchmark::State& state) {
  const Scene& s = TheScene();
  IntegralMoments moments;
  SaliencyResult r;  // Reused frame after frame, as ProcessFrame does.
  size_t seeds = 0;
  for (auto _ : state) {
    moments.Build(s.pre.down_cloud);
    ComputeSaliency(s.pre.down_cloud, s.pre.down_intrinsics, moments, s.gravity,
                    SaliencyOptions{}, &r);
    seeds = r.seeds.size();
    benchmark::DoNotOptimize(r.kept.data());
  }
  state.counters["seeds"] = static_cast<double>(seeds);
  state.counters["kept"] = static_cast<double>(s.saliency.counts.kept);
}
BENCHMARK(BM_StagesII_III)->Unit(benchmark::kMillisecond);

// The batched smallest-eigenvector solve alone (kNormalBatch windows per call), per window.
void BM_NormalSolvePerWindow(benchmark::State& state) {
  internal::NormalBatch b;
  Rng rng(3, 4);
  for (int i = 0; i < internal::kNormalBatch; ++i) {
    const double cov[6] = {rng.Uniform(1e-3, 2e-3),  rng.Uniform(-1e-4, 1e-4),
                           rng.Uniform(-1e-4, 1e-4), rng.Uniform(1e-3, 2e-3),
                           rng.Uniform(-1e-4, 1e-4), rng.Uniform(1e-6, 1e-5)};
    internal::SetLane(&b, i, cov, Eigen::Vector3f(0.1f, 0.2f, 1.5f));
  }
  for (auto _ : state) {
    internal::SolveNormalBatch(&b);
    benchmark::DoNotOptimize(b.nx[0]);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * internal::kNormalBatch);
}
BENCHMARK(BM_NormalSolvePerWindow);

void BM_IntegralImagesOnly(benchmark::State& state) {  // The full-frame 320x240 integral images.
  const Scene& s = TheScene();
  IntegralMoments moments;
  for (auto _ : state) {
    moments.Build(s.pre.down_cloud);
    benchmark::DoNotOptimize(&moments);
  }
}
BENCHMARK(BM_IntegralImagesOnly)->Unit(benchmark::kMillisecond);

// PCL's IntegralImageNormalEstimation (COVARIANCE_MATRIX) on the same 320x240 cloud D, one
// normal map with the N window at the fixation depth (arg 1), or both maps N and N_s as step 7
// needs (arg 2).
void BM_PclIntegralImageNormals(benchmark::State& state) {
  const Scene& s = TheScene();
  const auto in = ToPcl(s.pre.down_cloud);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setDepthDependentSmoothing(false);
  ne.setMaxDepthChangeFactor(0.02f);  // PCL's default.
  ne.setInputCloud(in);
  pcl::PointCloud<pcl::Normal> out;
  const int maps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    for (int m = 0; m < maps; ++m) {
      ne.setNormalSmoothingSize(static_cast<float>(PclWindowSide(s, m == 0 ? 1.0 : 0.5)));
      ne.compute(out);
      benchmark::DoNotOptimize(out.points.data());
    }
  }
  state.counters["window_px"] = PclWindowSide(s, 1.0);
}
BENCHMARK(BM_PclIntegralImageNormals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// Step 11 per seed: one kept seed per iteration, cycling through up to 200 of them.
std::vector<Eigen::Vector3f> BenchSeeds(const Scene& s) {
  std::vector<Eigen::Vector3f> c;
  const auto& kept = s.saliency.kept;
  const size_t step = std::max<size_t>(1, kept.size() / 200);
  for (size_t i = 0; i < kept.size() && c.size() < 200; i += step)
    c.push_back(s.saliency.seeds[kept[i]].point);
  return c;
}

void BM_Neighbourhood(benchmark::State& state) {
  const Scene& s = TheScene();
  const std::vector<Eigen::Vector3f> centres = BenchSeeds(s);
  size_t i = 0, points = 0, n = 0;
  for (auto _ : state) {
    const Neighbourhood h =
        FindNeighbourhood(s.pre.cloud, s.k, centres[i], i, NeighbourhoodOptions{});
    points += h.points.size();
    ++n;
    i = (i + 1) % centres.size();
    benchmark::DoNotOptimize(h.points.data());
  }
  state.counters["points"] = static_cast<double>(points) / std::max<size_t>(n, 1);
}
BENCHMARK(BM_Neighbourhood)->Unit(benchmark::kMicrosecond);

// The paper's step 11: PCL's OrganizedNeighbor radius search (all points within r; it jumps
// across discontinuities and returns every point, not a random n_f), on the same seeds.
void BM_PclOrganizedRadiusSearch(benchmark::State& state) {
  const Scene& s = TheScene();
  const std::vector<Eigen::Vector3f> centres = BenchSeeds(s);
  pcl::search::OrganizedNeighbor<pcl::PointXYZ> search;
  search.setInputCloud(ToPcl(s.pre.cloud));
  pcl::Indices idx;
  std::vector<float> d2;
  size_t i = 0, points = 0, n = 0;
  for (auto _ : state) {
    const Eigen::Vector3f& c = centres[i];
    points += search.radiusSearch(pcl::PointXYZ(c.x(), c.y(), c.z()), 0.10, idx, d2);
    ++n;
    i = (i + 1) % centres.size();
    benchmark::DoNotOptimize(idx.data());
  }
  state.counters["points"] = static_cast<double>(points) / std::max<size_t>(n, 1);
}
BENCHMARK(BM_PclOrganizedRadiusSearch)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace trailpatch

BENCHMARK_MAIN();
