// `trailpatch auto` as a library call: the pipeline over chosen frames of a recording, frames in
// parallel, results in frame order (byte-identical output for a seed whatever the thread count).
// RunAuto returns data (the way Ceres returns Solver::Summary); io/pipeline_json.h turns it into
// P.json and P.timings.json. StreamAuto hands each frame to a sink as soon as it and its
// predecessors are done, keeping a bounded window in memory: how long recordings are run
// (io/pipeline_json.h and table/auto_table.h write P.json and P.sqlite that way).
#pragma once

#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "trailpatch/pipeline/options.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {

struct AutoRunOptions {
  PipelineOptions pipeline;
  std::optional<ThresholdsFile> thresholds;  // Applied over `pipeline` when set.
  std::vector<size_t> frames;            // Indices to process (sorted); empty = all.
  int threads = 0;                       // 0 = all cores.
  bool progress = true;                  // A progress bar when stderr is a terminal.
  std::string version = "unknown";       // Program version recorded in the output.
};

// timings.median_over: the medians leave out each thread's first frame (its buffers were
// allocated during it), unless every frame was one.
inline constexpr const char* kMedianAfterWarmup = "frames after each thread's first";
inline constexpr const char* kMedianAllWarmup = "all frames (each was its thread's first)";

// What was run on: the recording's identity as P.json's "input" records it.
struct AutoRunInput {
  std::string recording;     // Absolute, normalised path.
  std::string format;
  std::string content_hash;  // RecordingContentHash.
  size_t frames_in_recording = 0;
};

// Counts over the whole run (P.json's "summary").
// The patches by verdict are its StatusCounts (patch/status.h).
struct AutoRunSummary : StatusCounts {
  size_t frames_requested = 0, frames_processed = 0;
  size_t frames_without_gravity = 0, bad_frames = 0;
  size_t patches_fitted() const { return total(); }
};

struct BadFrame {
  size_t frame = 0;
  std::string error;  // Why it could not be read.
};

// Wall clock, not part of the deterministic output (P.timings.json).
struct AutoRunTimings {
  int threads = 0;  // Resolved.
  double wall_s = 0;
  // Medians of the steady-state frames (each thread's first frame is reported apart: on a VM its
  // page faults alone can cost tens of ms), unless there is nothing else (median_over says which).
  StageTimings median_ms;
  size_t median_frames = 0;
  const char* median_over = kMedianAfterWarmup;
  size_t warmup_frames = 0;
  std::optional<StageTimings> warmup_median_ms;  // Of each thread's first frame; none when none.
  double valid_patches_per_s = 0;
  // Every processed frame's times, frame order (P.timings.json's "frames"): of this run only, so
  // a resumed run has the frames it processed.
  std::vector<std::pair<size_t, StageTimings>> frames;
};

struct AutoRun {
  std::string version;  // Program version.
  AutoRunInput input;
  PipelineOptions options;                // Resolved (thresholds applied).
  std::optional<ThresholdsFile> thresholds;   // As given.
  AutoRunSummary summary;
  std::vector<BadFrame> bad_frames;
  std::vector<FrameResult> frames;        // Frame order, bad frames left out; timings inside.
  AutoRunTimings timings;
};

AutoRun RunAuto(const Recording& recording, const AutoRunOptions& options);

// Receives a run as it happens: Begin with the identity and resolved options, then every
// requested frame in order (Frame, or Bad for one that could not be read), then End with the
// summary, bad_frames and timings. AutoRun::frames stays empty throughout.
class AutoRunSink {
 public:
  virtual ~AutoRunSink() = default;
  virtual void Begin(const AutoRun& run) = 0;
  virtual void Frame(const FrameResult& frame) = 0;
  virtual void Bad(const BadFrame& bad) = 0;
  virtual void End(const AutoRun& run) = 0;
};

// Hands a run to several sinks (a file writer and the report's collector, say), in order.
class AutoRunTee : public AutoRunSink {
 public:
  explicit AutoRunTee(std::vector<AutoRunSink*> sinks) : sinks_(std::move(sinks)) {}
  void Begin(const AutoRun& run) override { for (auto* s : sinks_) s->Begin(run); }
  void Frame(const FrameResult& frame) override { for (auto* s : sinks_) s->Frame(frame); }
  void Bad(const BadFrame& bad) override { for (auto* s : sinks_) s->Bad(bad); }
  void End(const AutoRun& run) override { for (auto* s : sinks_) s->End(run); }

 private:
  std::vector<AutoRunSink*> sinks_;
};

// What an earlier, interrupted run of the same job completed (`auto --resume`): its first
// `frames_done` requested frames, their counts and bad frames. Those frames are not run again.
struct AutoRunResume {
  size_t frames_done = 0;
  AutoRunSummary summary;  // Counts of those frames (frames_requested unused).
  std::vector<BadFrame> bad_frames;
};

// One run re-made from frames recorded elsewhere (the pieces of a sharded run, fed in frame
// order): the same sink calls and summary StreamAuto would have made, so the output is the same
// bytes. Frame timings, when given, go to the timings as they were measured.
class AutoRunReplay {
 public:
  AutoRunReplay(AutoRun header, size_t frames_requested, AutoRunSink* sink);  // Calls Begin.
  void Frame(const FrameResult& frame, const StageTimings* timings = nullptr);
  void Bad(const BadFrame& bad);
  AutoRun End(int threads, double wall_s);  // Calls End; the run as the sink saw it.

 private:
  AutoRun run_;
  AutoRunSink* sink_;
  std::vector<StageTimings> timings_;
};

// The header of a run (version, input, resolved options, thresholds) without running it: what
// Begin receives and what a resumed table must match.
AutoRun AutoRunHeader(const Recording& recording, const AutoRunOptions& options);

// The run in bounded memory: at most `window` frames (0: 4 per thread) done but not yet handed
// to the sink. Returns the run as End saw it (no frames).
AutoRun StreamAuto(const Recording& recording, const AutoRunOptions& options, AutoRunSink* sink,
                   const AutoRunResume* resume = nullptr, size_t window = 0);

}  // namespace trailpatch
