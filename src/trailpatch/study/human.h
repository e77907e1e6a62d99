// Human-selected patches (paper Sec. IV-A: "we fit patches (algorithm steps 11 and 12) at these
// locations"): at every annotated footstep, the neighbourhood, the fit, the validation verdict,
// DoN at the pixel and DoNG of the patch normal. Footsteps that cannot be fitted are listed with
// the reason, not dropped.
#pragma once

#include <string>
#include <vector>

#include "trailpatch/annotation/annotation.h"
#include "trailpatch/annotation/footstep_patch.h"
#include "trailpatch/pipeline/options.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {


struct HumanRunOptions {
  PipelineOptions pipeline;
  int threads = 0;
  std::string version = "unknown";
};

// One annotated footstep whose fit produced a patch (valid or rejected by steps 13-15).
struct HumanPatch {
  Footstep footstep;
  FootstepPatch patch;  // Its fit (whose status is the patch's), patch DoNG and DoN (when has_don).
};

// A footstep that could not be fitted, and why (listed, never dropped).
struct HumanFailure {
  int footstep_id = 0;
  long long frame = 0;
  std::string reason;
};

struct HumanRunInput {
  std::string recording;     // Absolute, normalised path.
  std::string format;
  std::string content_hash;  // RecordingContentHash.
  std::string annotations;   // Absolute, normalised path.
  std::string annotations_hash;
};

// The fitted patches by verdict are its StatusCounts (patch/status.h; fit_failed stays 0).
struct HumanRunSummary : StatusCounts {
  size_t footsteps = 0;
  size_t fitted() const { return validated(); }  // Footsteps whose fit made a patch.
  size_t without_don = 0, failed = 0;
};

struct HumanRun {
  std::string version;  // Program version.
  HumanRunInput input;
  PipelineOptions options;
  HumanRunSummary summary;
  std::vector<HumanPatch> patches;     // Footstep id order.
  std::vector<HumanFailure> failed;    // Footstep id order.
};

HumanRun RunHuman(const Recording& recording, const AnnotationFile& annotations,
                  const std::string& annotations_path, const HumanRunOptions& options);

// H.json: {"tool": "trailpatch human", "version", "input": {recording, format, content_hash,
//   annotations, annotations_hash}, "options", "summary", "patches": [...], "failed": [...]}.
// Each patch has footstep_id, frame, pixel, subject, trail, pass, foot, status, fit_status,
// don_deg (when known), dong_deg, neighbourhood_points, iterations and the patch fields
// (io/pipeline_json.h AddPatchFitFields). The JSON is built in human.cc: io sits below study.
void WriteHumanRun(const HumanRun& run, const std::string& path);

}  // namespace trailpatch
