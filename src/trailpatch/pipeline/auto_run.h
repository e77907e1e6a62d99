// `trailpatch auto` as a library call: the pipeline over chosen frames of a recording, frames in
// parallel, results in frame order (byte-identical JSON for a seed whatever the thread count).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "trailpatch/pipeline/options.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

struct AutoRunOptions {
  PipelineOptions pipeline;
  std::optional<Thresholds> thresholds;  // Applied over `pipeline` when set.
  std::vector<size_t> frames;            // Indices to process (sorted); empty = all.
  int threads = 0;                       // 0 = all cores.
  bool progress = true;                  // A progress bar when stderr is a terminal.
  std::string version = "unknown";       // Program version recorded in the output.
};

// timings["median_over"]: the medians leave out each thread's first frame (its buffers were
// allocated during it), unless every frame was one.
inline constexpr const char* kMedianAfterWarmup = "frames after each thread's first";
inline constexpr const char* kMedianAllWarmup = "all frames (each was its thread's first)";

struct AutoRunResult {
  Json output;   // Deterministic: input identity, resolved options, frames, summary.
  Json timings;  // Wall-clock per frame and stage, medians, patches per second.
  size_t frames_processed = 0, frames_skipped = 0, bad_frames = 0;
  size_t fitted = 0, valid = 0;
  double wall_s = 0;
};

AutoRunResult RunAuto(const Recording& recording, const AutoRunOptions& options);

}  // namespace trailpatch
