// Annotator hot paths. The live preview (PrepareFrame once per frame shown, FitFootstepPatch per
// add / move) must feel instant (well under 100 ms); a save happens after every action.
// Run: build/bench/annotation_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "trailpatch/annotation/annotation.h"
#include "trailpatch/annotation/cvat.h"
#include "trailpatch/annotation/footstep_patch.h"
#include "trailpatch/annotation/validation.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

// 640x480 Kinect frame of ground 1 m below a camera pitched 45 deg down, with smooth bumps
// (a few cm) and 2 mm noise: a rough-terrain-like preview input.
Frame MakeFrame() {
  Frame f;
  f.intrinsics = Intrinsics();
  f.depth_m = DepthImage(640, 480);
  const Eigen::Vector3d g(0, std::sqrt(0.5), std::sqrt(0.5));
  Rng rng(7);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d d((u - 320.0) / 525.0, (v - 240.0) / 525.0, 1.0);
      double t = 1.0 / d.dot(g);
      const Eigen::Vector3d p = t * d;
      const double bump = 0.03 * std::sin(p.x() * 20) * std::cos(p.z() * 15);
      t *= 1.0 - bump / 1.0;
      f.depth_m(u, v) = static_cast<float>(t + rng.Normal(0, 0.002));
    }
  f.gravity_in_cam = g;
  f.gravity_source = GravitySource::kImuOrientation;
  return f;
}

AnnotationFile MakeFile(int n) {
  AnnotationFile a;
  a.recording = {"../rec", "sha256:" + std::string(64, 'a')};
  a.annotator = "bench";
  a.created = a.modified = "2014-05-31T12:00:00Z";
  Rng rng(3);
  for (int i = 1; i <= n; ++i) {
    Footstep f;
    f.id = i;
    f.frame = static_cast<long long>(rng.Below(832));  // The paper: 867 footsteps, 832 frames.
    f.timestamp_s = f.frame / 30.0;
    f.pixel = Eigen::Vector2d(rng.Uniform(0, 639), rng.Uniform(0, 479));
    f.subject = "s" + std::to_string(rng.Below(5));
    f.trail = "trail-" + std::to_string(rng.Below(3));
    f.pass = 1 + static_cast<int>(rng.Below(4));
    f.foot = rng.Below(2) ? Foot::kLeft : Foot::kRight;
    f.video = VideoRef{"videos/s1.mp4", static_cast<long long>(rng.Below(20000))};
    a.footsteps.push_back(f);
  }
  return a;
}

void BM_PreviewPrepareFrame(benchmark::State& state) {
  const Frame f = MakeFrame();
  FootstepPatchOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(PrepareFrame(f, o));
}
BENCHMARK(BM_PreviewPrepareFrame)->Unit(benchmark::kMillisecond);

// Its stage-I part alone (saliency/preprocess.h), to see where the time goes.
void BM_PreviewPreprocessOnly(benchmark::State& state) {
  const Frame f = MakeFrame();
  FootstepPatchOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(Preprocess(f.depth_m, f.intrinsics, o.pipeline.preprocess));
}
BENCHMARK(BM_PreviewPreprocessOnly)->Unit(benchmark::kMillisecond);

void BM_PreviewFitFootstep(benchmark::State& state) {
  const Frame f = MakeFrame();
  FootstepPatchOptions o;
  const PreparedFrame p = PrepareFrame(f, o);
  uint64_t stream = 0;
  for (auto _ : state) benchmark::DoNotOptimize(FitFootstepPatch(p, Eigen::Vector2d(320, 300), ++stream, o));
}
BENCHMARK(BM_PreviewFitFootstep)->Unit(benchmark::kMicrosecond);

void BM_ParseAnnotation(benchmark::State& state) {
  const std::string text = AnnotationToText(MakeFile(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(ParseAnnotation(text, "bench.json"));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}
BENCHMARK(BM_ParseAnnotation)->Arg(867)->Unit(benchmark::kMillisecond);

void BM_AnnotationToText(benchmark::State& state) {
  const AnnotationFile a = MakeFile(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(AnnotationToText(a));
}
BENCHMARK(BM_AnnotationToText)->Arg(867)->Unit(benchmark::kMillisecond);

// The autosave after every action: serialise, temp file, fsync, rename, backup (disk-bound).
void BM_SaveAnnotation(benchmark::State& state) {
  const AnnotationFile a = MakeFile(static_cast<int>(state.range(0)));
  const std::string dir = (std::filesystem::temp_directory_path() / ("trailpatch_bench_save_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  for (auto _ : state) SaveAnnotationFile(dir + "/a.json", a);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SaveAnnotation)->Arg(867)->Unit(benchmark::kMillisecond)->UseRealTime();

// A recording of 832 empty 640x480 frames (only its size and timestamps matter here).
const Recording& EmptyRecording() {
  static const std::unique_ptr<Recording> rec = [] {
    const std::string dir = (std::filesystem::temp_directory_path() / ("trailpatch_bench_rec_" + std::to_string(::getpid()))).string();
    std::filesystem::remove_all(dir);
    CanonicalRecordingMeta meta;
    CanonicalWriter w(dir, meta);
    const RawDepthImage empty(640, 480);
    for (int i = 0; i < 832; ++i) w.WriteFrame(static_cast<size_t>(i), i / 30.0, empty, nullptr);
    w.Finish({});
    return OpenRecording(dir);
  }();
  return *rec;
}

// The checks the annotator's footstep list runs after every change: every footstep against the
// recording and all others (duplicates are O(n^2)), no depth decoding.
void BM_ListChecks(benchmark::State& state) {
  const AnnotationFile a = MakeFile(static_cast<int>(state.range(0)));
  const Recording& rec = EmptyRecording();
  for (auto _ : state) {
    size_t messages = 0;
    for (const Footstep& f : a.footsteps) messages += ValidateFootstep(f, a.footsteps, rec, nullptr).size();
    benchmark::DoNotOptimize(messages);
  }
}
BENCHMARK(BM_ListChecks)->Arg(867)->Unit(benchmark::kMillisecond);

void BM_ParseCvat(benchmark::State& state) {
  std::string xml = "<?xml version=\"1.0\"?>\n<annotations><version>1.1</version>\n";
  Rng rng(5);
  for (int i = 0; i < state.range(0); ++i) {
    const int frame = static_cast<int>(rng.Below(832));
    xml += "<track id=\"" + std::to_string(i) + "\" label=\"" + (i % 2 ? "left" : "right") + "\" source=\"manual\">\n"
           "  <points frame=\"" + std::to_string(frame) + "\" outside=\"0\" occluded=\"0\" keyframe=\"1\" points=\"" +
           std::to_string(rng.Uniform(0, 640)) + "," + std::to_string(rng.Uniform(0, 480)) + "\" z_order=\"0\">\n"
           "    <attribute name=\"subject\">s1</attribute><attribute name=\"pass\">2</attribute>\n  </points>\n"
           "  <points frame=\"" + std::to_string(frame + 1) + "\" outside=\"1\" occluded=\"0\" keyframe=\"1\" points=\"1,1\" z_order=\"0\"/>\n"
           "</track>\n";
  }
  xml += "</annotations>\n";
  for (auto _ : state) benchmark::DoNotOptimize(ImportCvatXml(xml, "bench.xml", {}));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(xml.size()));
}
BENCHMARK(BM_ParseCvat)->Arg(867)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace trailpatch

BENCHMARK_MAIN();
