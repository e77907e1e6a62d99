// The pipeline's results as `trailpatch auto` writes them: P.json (deterministic for a seed: input
// identity, resolved options, thresholds, summary, bad frames, frames) and P.timings.json (wall
// clock per frame and stage, medians, patches per second). The keys are README "auto".
#pragma once

#include <fstream>
#include <string>

#include "trailpatch/patch/fit.h"
#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

// The fitted patch's fields as `auto` and `human` write them: kmin, kmax, k, r, center, normal,
// d, surface, boundary, residual_rms_m, coverage (nothing when the fit produced no patch).
void AddPatchFitFields(const PatchFit& fit, Json* j);
// The patch as `auto` writes it (the documented per-patch keys).
Json AutoPatchToJson(const AutoPatch& p);
// One frame: everything but the timings (those go to TimingsToJson, so the rest stays
// byte-identical for a seed).
Json FrameResultToJson(const FrameResult& r);
// The frame's seed fates per step ("seeds" of FrameResultToJson; only for processed frames).
Json SeedCountsToJson(const FrameResult& r);
Json TimingsToJson(const StageTimings& t);

// P.json and P.timings.json's content.
Json AutoRunToJson(const AutoRun& run);
Json AutoRunTimingsToJson(const AutoRun& run);
// P.timings.json's path for P.json's: P.json -> P.timings.json (another name gets .timings.json).
std::string TimingsPathFor(const std::string& path);
// Writes both files (atomically); `timings_path` empty: TimingsPathFor(path).
void WriteAutoRun(const AutoRun& run, const std::string& path, const std::string& timings_path = "");

// The same two files written as the run streams (StreamAuto): each frame's JSON goes to
// PATH.frames.partial as it arrives and End assembles PATH from it (atomically, byte-identical
// to WriteAutoRun's), so memory does not grow with the frames. A run killed before End leaves
// the previous PATH untouched.
class AutoJsonWriter : public AutoRunSink {
 public:
  explicit AutoJsonWriter(std::string path, std::string timings_path = "");
  ~AutoJsonWriter() override;  // Removes the spool.
  void Begin(const AutoRun& run) override;
  void Frame(const FrameResult& frame) override;
  void Bad(const BadFrame&) override {}
  void End(const AutoRun& run) override;
  const std::string& timings_path() const { return timings_path_; }

 private:
  std::string path_, timings_path_, spool_path_;
  std::ofstream spool_;
  size_t frames_ = 0;
};

}  // namespace trailpatch
