#include "trailpatch/pipeline/auto_run.h"

#include <chrono>
#include <filesystem>

#include "trailpatch/stats/statistics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/ordered_parallel.h"
#include "trailpatch/util/progress.h"

namespace trailpatch {
namespace {

// A frame as its worker left it: read and processed, or why it could not be read.
struct Slot {
  bool ok = false;
  std::string error;
  FrameResult result;
};

// Stage times of the steady-state frames (index 0) and of each thread's first frame (1).
struct StageSamples {
  std::vector<double> stage1[2], stage2_3[2], stage4[2], total[2];
  void Add(const StageTimings& t) {
    const int w = t.warmup ? 1 : 0;
    stage1[w].push_back(t.stage1_ms);
    stage2_3[w].push_back(t.stage2_3_ms);
    stage4[w].push_back(t.stage4_ms);
    total[w].push_back(t.total_ms);
  }
  StageTimings Medians(int w) const {
    StageTimings m;
    m.stage1_ms = Median(stage1[w]);
    m.stage2_3_ms = Median(stage2_3[w]);
    m.stage4_ms = Median(stage4[w]);
    m.total_ms = Median(total[w]);
    return m;
  }
};

AutoRunTimings Timings(const StageSamples& s, int threads, double wall_s, size_t valid) {
  AutoRunTimings t;
  t.threads = ResolveThreads(threads);
  t.wall_s = wall_s;
  const int steady = s.total[0].empty() ? 1 : 0;
  t.median_ms = s.Medians(steady);
  t.median_frames = s.total[steady].size();
  t.median_over = steady == 0 ? kMedianAfterWarmup : kMedianAllWarmup;
  t.warmup_frames = s.total[1].size();
  if (!s.total[1].empty()) t.warmup_median_ms = s.Medians(1);
  t.valid_patches_per_s = wall_s > 0 ? valid / wall_s : 0.0;
  return t;
}

// Every frame's patch verdicts added up; frames without gravity and bad frames counted.
void Count(const FrameResult& r, AutoRunSummary* s) {
  ++s->frames_processed;
  for (const auto& p : r.patches) s->Add(p.fit.status);
}

}  // namespace

AutoRun AutoRunHeader(const Recording& rec, const AutoRunOptions& o) {
  AutoRun out;
  out.version = o.version;
  out.options = o.pipeline;
  out.thresholds = o.thresholds;
  if (o.thresholds) ApplyThresholds(o.thresholds->values, &out.options);
  ThrowIfInvalid(out.options, "pipeline options");
  out.input = {std::filesystem::absolute(rec.path()).lexically_normal().string(), rec.format(),
               RecordingContentHash(rec), rec.size()};
  return out;
}

AutoRun StreamAuto(const Recording& rec, const AutoRunOptions& o, AutoRunSink* sink,
                   const AutoRunResume* resume, size_t window) {
  AutoRun out = AutoRunHeader(rec, o);
  std::vector<size_t> frames = o.frames;
  if (frames.empty())
    for (size_t i = 0; i < rec.size(); ++i) frames.push_back(i);
  AutoRunSummary& s = out.summary;
  s.frames_requested = frames.size();
  size_t first = 0;
  if (resume) {
    if (resume->frames_done > frames.size())
      throw Error("auto: the run to resume has more frames than are requested");
    first = resume->frames_done;
    s = resume->summary;  // The done frames' counts; the rest add to them.
    s.frames_requested = frames.size();
    out.bad_frames = resume->bad_frames;
  }
  sink->Begin(out);

  StageSamples samples;
  const auto start = std::chrono::steady_clock::now();
  {
    Progress progress("auto", o.progress ? frames.size() - first : 0);
    OrderedParallelFor<Slot>(
        frames.size() - first, o.threads, window,
        [&](size_t k) {
          Slot slot;
          FrameReadResult fr = rec.TryRead(frames[first + k]);
          if (!fr.ok) {
            slot.error = fr.error;
          } else {
            slot.ok = true;
            slot.result = ProcessFrame(fr.frame, out.options);
          }
          if (o.progress) progress.Tick();
          return slot;
        },
        [&](size_t k, Slot&& slot) {
          if (!slot.ok) {
            out.bad_frames.push_back({frames[first + k], slot.error});
            sink->Bad(out.bad_frames.back());
            return;
          }
          if (slot.result.processed) {
            Count(slot.result, &s);
            samples.Add(slot.result.timings);
            out.timings.frames.emplace_back(slot.result.frame, slot.result.timings);
          } else {
            ++s.frames_without_gravity;
          }
          sink->Frame(slot.result);
        });
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.bad_frames = out.bad_frames.size();
  auto per_frame = std::move(out.timings.frames);
  out.timings = Timings(samples, o.threads, wall_s, s.valid - (resume ? resume->summary.valid : 0));
  out.timings.frames = std::move(per_frame);
  sink->End(out);
  return out;
}

AutoRunReplay::AutoRunReplay(AutoRun header, size_t frames_requested, AutoRunSink* sink)
    : run_(std::move(header)), sink_(sink) {
  run_.summary = AutoRunSummary();
  run_.summary.frames_requested = frames_requested;
  run_.bad_frames.clear();
  run_.frames.clear();
  sink_->Begin(run_);
}

void AutoRunReplay::Frame(const FrameResult& r, const StageTimings* timings) {
  if (r.processed) {
    Count(r, &run_.summary);
    if (timings) {
      timings_.push_back(*timings);
      run_.timings.frames.emplace_back(r.frame, *timings);
    }
  } else {
    ++run_.summary.frames_without_gravity;
  }
  sink_->Frame(r);
}

void AutoRunReplay::Bad(const BadFrame& b) {
  run_.bad_frames.push_back(b);
  sink_->Bad(b);
}

AutoRun AutoRunReplay::End(int threads, double wall_s) {
  run_.summary.bad_frames = run_.bad_frames.size();
  StageSamples samples;
  for (const StageTimings& t : timings_) samples.Add(t);
  auto per_frame = std::move(run_.timings.frames);
  run_.timings = Timings(samples, threads, wall_s, run_.summary.valid);
  run_.timings.frames = std::move(per_frame);
  sink_->End(run_);
  return run_;
}

namespace {

// Keeps every frame: RunAuto's in-memory result.
class CollectSink : public AutoRunSink {
 public:
  void Begin(const AutoRun&) override {}
  void Frame(const FrameResult& f) override { frames.push_back(f); }
  void Bad(const BadFrame&) override {}
  void End(const AutoRun&) override {}
  std::vector<FrameResult> frames;
};

}  // namespace

AutoRun RunAuto(const Recording& rec, const AutoRunOptions& o) {
  CollectSink sink;
  AutoRun out = StreamAuto(rec, o, &sink);
  out.frames = std::move(sink.frames);
  return out;
}

}  // namespace trailpatch
