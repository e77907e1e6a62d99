// Speed of the automatic salient-patch pipeline (paper Sec. III) on a frame of the synthetic trail
// (640x480, Kinect noise, gravity from the simulated IMU), with the paper's options (n_s = 100,
// n_f = 50), one thread. Targets (issue 4): whole frame <= 8 ms median (paper 138 ms), stage I
// <= 3 ms, stages II-III <= 2 ms and >= 2x faster than PCL's IntegralImageNormalEstimation on the
// same 320x240 cloud in this run, stage IV <= 3 ms; validated patches per second (paper ~700/s);
// and a recording processed with 1 and 2 threads (RunAuto) for the scaling.
// Run: build/bin/bench_pipeline --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "pcl_oracle.h"
#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/saliency/saliency.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/synth/trail_generator.h"

namespace trailpatch {
namespace {

constexpr int kRecordingFrames = 60;
constexpr size_t kFrame = 30;  // Mid-walk: the camera is on the trail, rocks in view.

struct Data {
  std::unique_ptr<Recording> recording;
  Frame frame;
  PipelineOptions options;  // The default (accurate) profile.
  PipelineOptions paper = PipelineOptions::ForProfile("paper");
  PreprocessedFrame pre;
  SaliencyResult saliency;
};

const Data& TheData() {
  static const Data data = [] {
    Data d;
    const std::string dir =
        (std::filesystem::temp_directory_path() / "trailpatch_bench_pipeline").string();
    std::filesystem::remove_all(dir);
    SynthOptions so;
    so.terrain.kind = "rocks";  // The frames README "Speed" was measured on (the default is "trail").
    so.seed = 20140531;
    so.frames = kRecordingFrames;
    GenerateSyntheticTrail(dir, so);
    d.recording = OpenRecording(dir, RecordingOptions{});
    d.frame = d.recording->Read(kFrame);
    d.pre = Preprocess(d.frame.depth_m, d.frame.intrinsics, d.options.preprocess);
    d.saliency = ComputeSaliency(d.pre.down_cloud, d.pre.down_intrinsics, d.frame.gravity_in_cam,
                                 d.options.saliency);
    return d;
  }();
  return data;
}

// Arg 0: the default (accurate) profile; 1: the paper profile (the method before issue 13).
const PipelineOptions& Profile(const Data& d, int64_t which) {
  return which == 0 ? d.options : d.paper;
}

void BM_WholeFrame(benchmark::State& state) {
  const Data& d = TheData();
  const PipelineOptions& options = Profile(d, state.range(0));
  FrameResult r;
  for (auto _ : state) {
    r = ProcessFrame(d.frame, options);
    benchmark::DoNotOptimize(r.patches.data());
  }
  const int valid = static_cast<int>(r.Counts().valid);
  state.counters["seeds_roi"] = r.counts.roi_seeds;
  state.counters["seeds_kept"] = r.counts.kept;
  state.counters["fitted"] = static_cast<double>(r.patches.size());
  state.counters["valid"] = valid;
  state.counters["valid_patches_per_s"] =
      benchmark::Counter(static_cast<double>(valid) * state.iterations(),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WholeFrame)->ArgName("paper")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StageI(benchmark::State& state) {
  const Data& d = TheData();
  PreprocessedFrame pre;
  for (auto _ : state) {
    Preprocess(d.frame.depth_m, d.frame.intrinsics, d.options.preprocess, &pre,
               /*full_cloud=*/false);  // As ProcessFrame: C is read from the depth.
    benchmark::DoNotOptimize(pre.down_cloud.points.data());
  }
}
BENCHMARK(BM_StageI)->Unit(benchmark::kMillisecond)->UseRealTime();

// As ProcessFrame runs them: integral images and seeds rebuilt in buffers reused frame after frame.
void BM_StagesII_III(benchmark::State& state) {
  const Data& d = TheData();
  IntegralMoments moments;
  SaliencyResult s;
  for (auto _ : state) {
    moments.Build(d.pre.down_cloud);
    ComputeSaliency(d.pre.down_cloud, d.pre.down_intrinsics, moments, d.frame.gravity_in_cam,
                    d.options.saliency, &s);
    benchmark::DoNotOptimize(s.kept.data());
  }
}
BENCHMARK(BM_StagesII_III)->Unit(benchmark::kMillisecond)->UseRealTime();

// PCL's dense integral-image normals on the same 320x240 cloud, at the two smoothing sizes our
// stage III uses at the median seed depth (2 r f / Z and r f / Z): what stages II-III replace.
void BM_PclIntegralImageNormals(benchmark::State& state) {
  const Data& d = TheData();
  const auto cloud = test::ToPcl(d.pre.down_cloud);
  std::vector<float> z;
  for (const Seed& s : d.saliency.seeds) z.push_back(s.point.z());
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const double zm = z.empty() ? 1.5 : z[z.size() / 2];
  const double r = d.options.saliency.normals.radius_m;
  const double f = d.pre.down_intrinsics.fx;
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setDepthDependentSmoothing(false);
  ne.setInputCloud(cloud);
  pcl::PointCloud<pcl::Normal> out;
  for (auto _ : state) {
    for (double scale : {2.0, 1.0}) {
      ne.setNormalSmoothingSize(static_cast<float>(scale * r * f / zm));
      ne.compute(out);
      benchmark::DoNotOptimize(out.points.data());
    }
  }
  state.counters["window_px"] = 2.0 * r * f / zm;
}
BENCHMARK(BM_PclIntegralImageNormals)->Unit(benchmark::kMillisecond)->UseRealTime();

// Stage IV alone (steps 10-15): ProcessFrame's own timer around them, as manual time, so the
// median is of stage IV itself rather than a difference of two medians.
void BM_StageIV(benchmark::State& state) {
  const Data& d = TheData();
  const PipelineOptions& options = Profile(d, state.range(0));
  for (auto _ : state) {
    FrameResult r = ProcessFrame(d.frame, options);
    benchmark::DoNotOptimize(r.patches.data());
    state.SetIterationTime(r.timings.stage4_ms * 1e-3);
  }
}
BENCHMARK(BM_StageIV)->ArgName("paper")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseManualTime();

// A recording (kRecordingFrames frames) through RunAuto with 1 and 2 threads.
void BM_RecordingThreads(benchmark::State& state) {
  const Data& d = TheData();
  AutoRunOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.progress = false;
  size_t valid = 0;
  for (auto _ : state) {
    AutoRun r = RunAuto(*d.recording, o);
    valid = r.summary.valid;
    benchmark::DoNotOptimize(r.frames);
  }
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(kRecordingFrames) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["valid_patches_per_s"] = benchmark::Counter(
      static_cast<double>(valid) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RecordingThreads)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace trailpatch

BENCHMARK_MAIN();
