// Speed of `trailpatch synth` (target: >= 20 frames/s for the whole command on 2 cores).
//   BM_TerrainEvaluate     one analytic h + grad h evaluation (the refinement's unit of work)
//   BM_RenderFrame         ray cast one 640x480 frame (depth + incidence [+ RGB]), 1 thread
//   BM_PclRangeImagePlanar PCL's nearest equivalent: z-buffer projection of the terrain sampled
//                          as a 10 or 3 mm point cloud (the frame's footprint) into a 640x480 range
//                          image (pcl::RangeImagePlanar). Not exact (no surface between the
//                          samples: holes close up, aliasing far away), so only a speed ratio.
//   BM_KinectNoise         noise + dropouts on one rendered frame
//   BM_WriteFrame          mm quantisation + 16-bit depth PNG + RGB PNG (atomic writes)
//   BM_SynthRecording      the whole command (terrain, render, noise, PNGs, IMU, footsteps,
//                          truth) for 60 frames on 2 threads; counter frames_per_s. Run for the
//                          default kind (trail) and for rocks (the default before it), so one
//                          run compares them.
// BM_TerrainEvaluate and BM_RenderFrame run on rocks, steps and trail.
#include <benchmark/benchmark.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/range_image/range_image_planar.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

struct Scene {
  SynthOptions options;
  std::unique_ptr<Terrain> terrain;
  std::unique_ptr<CameraPath> path;
  std::unique_ptr<TerrainRenderer> renderer;
  std::vector<Eigen::Isometry3d> poses;

  explicit Scene(const std::string& kind, int frames = 60) {
    options.terrain.kind = kind;
    options.frames = frames;
    terrain = std::make_unique<Terrain>(GenerateTerrain(EffectiveTerrainOptions(options), options.seed));
    path = std::make_unique<CameraPath>(*terrain, options.path, options.seed);
    Box2d region;
    for (int i = 0; i < frames; ++i) {
      poses.push_back(path->WorldFromCam(i / options.frame_rate_hz));
      region.Extend(TerrainRenderer::FrustumFootprint(options.intrinsics, poses.back(), options.render.max_depth_m));
    }
    renderer = std::make_unique<TerrainRenderer>(*terrain, options.intrinsics, options.render, region, 1);
  }
};

Scene& RocksScene() {
  static Scene scene("rocks");
  return scene;
}

Scene& TrailScene() {
  static Scene scene("trail");
  return scene;
}

// Benchmark argument -> terrain kind.
const char* KindOf(int64_t k) { return k == 0 ? "rocks" : k == 1 ? "steps" : "trail"; }

void BM_TerrainEvaluate(benchmark::State& state) {
  Scene& s = state.range(0) == 2 ? TrailScene() : RocksScene();
  Rng rng(7);
  std::vector<Eigen::Vector2d> pts(4096);
  for (auto& p : pts) p = Eigen::Vector2d(rng.Uniform(0.5, 4.0), rng.Uniform(-2, 2));
  TerrainPoint tp;
  size_t i = 0;
  for (auto _ : state) {
    const auto& p = pts[i++ & 4095];
    s.terrain->Evaluate(p.x(), p.y(), &tp, false);
    benchmark::DoNotOptimize(tp);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(KindOf(state.range(0)));
}
BENCHMARK(BM_TerrainEvaluate)->Arg(0)->Arg(2);

void BM_RenderFrame(benchmark::State& state) {
  static Scene steps("steps");
  Scene& s = state.range(1) == 0 ? RocksScene() : state.range(1) == 1 ? steps : TrailScene();
  const bool rgb = state.range(0) != 0;
  RenderOptions ro = s.options.render;
  ro.rgb = rgb;
  Box2d region = s.renderer->region();
  const TerrainRenderer renderer(*s.terrain, s.options.intrinsics, ro, region, 1);
  RenderedFrame f;
  size_t i = 0, evals = 0, hits = 0, fallback = 0;
  for (auto _ : state) {
    renderer.Render(s.poses[(i++ * 7) % s.poses.size()], &f);
    evals += f.evaluations;
    hits += f.hits;
    fallback += f.fallback_rays;
  }
  state.counters["evals_per_hit"] = static_cast<double>(evals) / std::max<size_t>(hits, 1);
  state.counters["valid_fraction"] = static_cast<double>(hits) / std::max<size_t>(state.iterations() * f.depth_m.size(), 1);
  state.counters["fallback_per_frame"] = static_cast<double>(fallback) / std::max<size_t>(state.iterations(), 1);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(KindOf(state.range(1))) + (rgb ? " depth+rgb" : " depth only"));
}
// Args: (rgb, kind).
BENCHMARK(BM_RenderFrame)->Args({1, 0})->Args({0, 0})->Args({1, 1})->Args({1, 2})->Args({0, 2})->Unit(benchmark::kMillisecond);

void BM_PclRangeImagePlanar(benchmark::State& state) {
  Scene& s = RocksScene();
  const Eigen::Isometry3d& pose = s.poses[0];
  const Box2d fp = TerrainRenderer::FrustumFootprint(s.options.intrinsics, pose, s.options.render.max_depth_m);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const double spacing = state.range(0) * 1e-3;  // [m]
  for (double y = fp.y_min; y <= fp.y_max; y += spacing)
    for (double x = fp.x_min; x <= fp.x_max; x += spacing)
      cloud.push_back(pcl::PointXYZ(static_cast<float>(x), static_cast<float>(y),
                                    static_cast<float>(s.terrain->Height(x, y))));
  const Eigen::Affine3f sensor_pose(pose.matrix().cast<float>());
  const Intrinsics& k = s.options.intrinsics;
  pcl::RangeImagePlanar image;
  for (auto _ : state) {
    image.createFromPointCloudWithFixedSize(cloud, k.width, k.height, static_cast<float>(k.cx),
                                            static_cast<float>(k.cy), static_cast<float>(k.fx),
                                            static_cast<float>(k.fy), sensor_pose,
                                            pcl::RangeImage::CAMERA_FRAME);
    benchmark::DoNotOptimize(image.points.data());
  }
  size_t valid = 0;
  for (const auto& p : image.points) valid += std::isfinite(p.range);
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["valid_fraction"] = static_cast<double>(valid) / image.points.size();
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PclRangeImagePlanar)->Arg(10)->Arg(3)->Unit(benchmark::kMillisecond);  // Sample spacing [mm].

void BM_KinectNoise(benchmark::State& state) {
  Scene& s = RocksScene();
  RenderedFrame f;
  s.renderer->Render(s.poses[0], &f);
  size_t i = 0;
  for (auto _ : state) {
    Rng rng(1, i++);
    benchmark::DoNotOptimize(ApplyKinectNoise(f.depth_m, f.cos_incidence, s.options.noise, &rng));
  }
}
BENCHMARK(BM_KinectNoise)->Unit(benchmark::kMillisecond);

void BM_WriteFrame(benchmark::State& state) {
  Scene& s = RocksScene();
  RenderedFrame f;
  s.renderer->Render(s.poses[0], &f);
  const std::string dir = (std::filesystem::temp_directory_path() / "trailpatch_bench_synth_write").string();
  std::filesystem::remove_all(dir);
  CanonicalRecordingMeta meta;
  CanonicalWriter writer(dir, meta);
  size_t i = 0;
  for (auto _ : state) {
    const RawDepthImage raw = CanonicalWriter::Quantize(f.depth_m, 0.001);
    writer.WriteFrame(i++ % 8, 0.0, raw, &f.rgb);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteFrame)->Unit(benchmark::kMillisecond);

void BM_SynthRecording(benchmark::State& state) {
  SynthOptions o;
  o.frames = static_cast<int>(state.range(0));
  o.threads = static_cast<int>(state.range(1));
  o.terrain.kind = KindOf(state.range(2));
  const std::string dir = (std::filesystem::temp_directory_path() / "trailpatch_bench_synth_rec").string();
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    state.ResumeTiming();
    GenerateSyntheticTrail(dir, o);
  }
  std::filesystem::remove_all(dir);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * o.frames), benchmark::Counter::kIsRate);
  state.SetLabel(o.terrain.kind);
}
// Args: (frames, threads, kind): the default kind (trail) and rocks, the default before it.
BENCHMARK(BM_SynthRecording)->Args({60, 2, 2})->Args({60, 2, 0})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
}  // namespace trailpatch

BENCHMARK_MAIN();
