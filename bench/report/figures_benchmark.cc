// Time per report picture (issue 6): a Fig. 6 histogram (one measure, 867 man + 82052 auto values
// as in the paper), the 2x2 grid of the four measures, and the 3D scene of one 640x480 frame with
// n_s = 100 patches (paper Sec. III: the pipeline fits up to n_s = 100 per frame). The scene is
// timed beside PCL's own off-screen cloud picture (pcl::visualization::PCLVisualizer with the
// same cloud, camera and size, window grabbed to PNG with VTK's writer), so a ratio prints.
// The scene needs an X display (VTK 9.1 on Debian: GLX only):
//   xvfb-run -a -s "-screen 0 1280x1024x24" build/bench/bench_figures
//       --benchmark_repetitions=5 --benchmark_report_aggregates_only=true   (one line)
// Wall-clock times (UseRealTime): part of the rendering work happens in the X server.
#include <benchmark/benchmark.h>

#include "report/fig6_specs.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/visualization/pcl_visualizer.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include "trailpatch/report/figures.h"
#include "trailpatch/report/scene.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

std::string TmpPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("trailpatch_bench_" + name)).string();
}

std::vector<HistogramFigureSpec> Fig6Specs() {
  Rng rng(20140531, 6);
  return test::PaperShapedFig6Specs(&rng);
}

void BM_HistogramRender(benchmark::State& state) {
  const HistogramFigureSpec spec = Fig6Specs()[0];
  for (auto _ : state) benchmark::DoNotOptimize(RenderHistogramFigure(spec));
}
BENCHMARK(BM_HistogramRender)->Unit(benchmark::kMillisecond);

void BM_HistogramWritePng(benchmark::State& state) {
  const HistogramFigureSpec spec = Fig6Specs()[0];
  const std::string path = TmpPath("histogram.png");
  for (auto _ : state) WriteHistogramFigure(path, spec);
  std::filesystem::remove(path);
}
BENCHMARK(BM_HistogramWritePng)->Unit(benchmark::kMillisecond);

void BM_HistogramGridWritePng(benchmark::State& state) {
  const std::vector<HistogramFigureSpec> specs = Fig6Specs();
  const std::string path = TmpPath("grid.png");
  for (auto _ : state) WriteHistogramGrid(path, specs);
  std::filesystem::remove(path);
}
BENCHMARK(BM_HistogramGridWritePng)->Unit(benchmark::kMillisecond);

// A Kinect-like frame: the camera pitched down at rough ground (a plane with bumps), 100 patches
// on it with the statuses in the paper's proportions (about 1.4% rejected; more here so every
// colour shows).
PatchSceneSpec TrailScene() {
  PatchSceneSpec spec;
  const Intrinsics k;
  spec.cloud.width = k.width;
  spec.cloud.height = k.height;
  spec.cloud.points.resize(size_t(k.width) * k.height);
  auto ground = [](double x, double zf) {  // Height bumps [m] over the ground.
    return 0.04 * std::sin(7 * x) * std::cos(5 * zf) + 0.02 * std::sin(17 * x + 3 * zf);
  };
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double xr = (u - k.cx) / k.fx, yr = (v - k.cy) / k.fy;
      double t = 1.5 / (1.0 + 1.2 * yr);
      for (int it = 0; it < 3; ++it) t = (1.5 - ground(xr * t, t)) / (1.0 + 1.2 * yr);
      spec.cloud.at(u, v) = Eigen::Vector3f(float(xr * t), float(yr * t), float(t));
    }
  Rng rng(20140531, 100);
  const Eigen::Vector3d n = -Eigen::Vector3d(0, 1.2, 1).normalized();
  const Eigen::AngleAxisd aa(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n));
  const FitStatus statuses[] = {FitStatus::kOk, FitStatus::kRejectedCurvature, FitStatus::kRejectedResidual,
                                FitStatus::kRejectedCoverage};
  for (int i = 0; i < 100; ++i) {
    const int u = 40 + int(rng.Below(560)), v = 120 + int(rng.Below(340));
    ScenePatch sp;
    sp.patch.boundary = BoundaryType::kEllipse;
    sp.patch.surface = SurfaceType::kElliptic;
    sp.patch.k = Eigen::Vector2d(rng.Uniform(-5, 5), rng.Uniform(-5, 5));
    sp.patch.d = Eigen::Vector2d(rng.Uniform(0.05, 0.1), rng.Uniform(0.04, 0.08));
    sp.patch.c = spec.cloud.at(u, v).cast<double>();
    sp.patch.r = aa.angle() * aa.axis();
    sp.status = statuses[i < 88 ? 0 : 1 + (i % 3)];
    spec.patches.push_back(sp);
  }
  return spec;
}

bool HaveDisplay(benchmark::State& state) {
  std::string why;
  if (SceneRenderingAvailable(&why)) return true;
  state.SkipWithError(why.c_str());
  return false;
}

void BM_PatchSceneWritePng(benchmark::State& state) {
  if (!HaveDisplay(state)) return;
  PatchSceneSpec spec = TrailScene();
  spec.patch_grid = int(state.range(0));
  spec.patches.resize(size_t(state.range(1)));
  // Kept after the run ($TMPDIR/trailpatch_bench_scene_GRID_N.png) to look at.
  const std::string path = TmpPath("scene_" + std::to_string(state.range(0)) + "_" +
                                   std::to_string(state.range(1)) + ".png");
  for (auto _ : state) WritePatchScene(path, spec);
}
// Args: grid cells across a patch (default 16), number of patches. The first scene a process
// renders also pays for first-touch page faults (about 2-4x slower here); warm up past it.
BENCHMARK(BM_PatchSceneWritePng)
    ->Args({16, 100})
    ->Args({8, 100})
    ->Args({24, 100})
    ->Args({16, 10})
    ->MinWarmUpTime(1.0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_PatchSceneCloudOnlyWritePng(benchmark::State& state) {
  if (!HaveDisplay(state)) return;
  PatchSceneSpec spec = TrailScene();
  spec.patches.clear();
  const std::string path = TmpPath("scene_cloud.png");
  for (auto _ : state) WritePatchScene(path, spec);
  std::filesystem::remove(path);
}
BENCHMARK(BM_PatchSceneCloudOnlyWritePng)
    ->MinWarmUpTime(1.0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// PCL's equivalent of the cloud-only picture: a PCLVisualizer (no interactor) rendering the same
// grey points off-screen at the same size and camera, grabbed and written by VTK's PNG writer.
void BM_PclVisualizerCloudWritePng(benchmark::State& state) {
  if (!HaveDisplay(state)) return;
  const PatchSceneSpec spec = TrailScene();
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGB>);
  cloud->width = spec.cloud.width;
  cloud->height = spec.cloud.height;
  cloud->is_dense = false;
  cloud->points.resize(spec.cloud.points.size());
  for (size_t i = 0; i < spec.cloud.points.size(); ++i) {
    pcl::PointXYZRGB& p = cloud->points[i];
    p.x = spec.cloud.points[i].x();
    p.y = spec.cloud.points[i].y();
    p.z = spec.cloud.points[i].z();
    p.r = p.g = p.b = 128;
  }
  const std::string path = TmpPath("pcl_scene.png");
  for (auto _ : state) {
    int argc = 0;
    char** argv = nullptr;
    // A style is required even without an interactor (PCL dereferences it).
    vtkSmartPointer<pcl::visualization::PCLVisualizerInteractorStyle> style =
        vtkSmartPointer<pcl::visualization::PCLVisualizerInteractorStyle>::New();
    pcl::visualization::PCLVisualizer viewer(argc, argv, "bench", style, false);
    viewer.getRenderWindow()->SetOffScreenRendering(1);
    viewer.setSize(spec.width_px, spec.height_px);
    viewer.setBackgroundColor(1, 1, 1);
    viewer.addPointCloud<pcl::PointXYZRGB>(cloud, "cloud");
    viewer.setPointCloudRenderingProperties(pcl::visualization::PCL_VISUALIZER_POINT_SIZE, 2, "cloud");
    viewer.setCameraPosition(0, -0.5, -0.5, 0, 0.3, 1.5, 0, -1, 0);
    viewer.getRenderWindow()->Render();
    // What PCLVisualizer::saveScreenshot does, without the interactor it needs for that.
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(viewer.getRenderWindow());
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName(path.c_str());
    writer->SetInputConnection(grab->GetOutputPort());
    writer->Write();
  }
  std::filesystem::remove(path);
}
BENCHMARK(BM_PclVisualizerCloudWritePng)
    ->MinWarmUpTime(1.0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace trailpatch

BENCHMARK_MAIN();
