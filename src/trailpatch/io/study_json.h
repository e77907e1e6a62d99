// The study's statistics as files and back: table1.json, the thresholds file, and the measures
// the report and `thresholds` read from H.json (`trailpatch human`) and P.json (`trailpatch auto`).
// io sits above study/measures + table1 (target trailpatch_measures) and below the rest of study.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "trailpatch/stats/statistics.h"
#include "trailpatch/measures/measures.h"
#include "trailpatch/measures/table1.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

Json SummaryToJson(const Summary& s);      // {"n","min","max","med","avg","std"}
Json HistogramToJson(const Histogram& h);  // {"lo","hi","counts","below","above"}
// {"fitted", "valid", "dropped_fraction", "by_reason": {reason: {count, fraction}}, "fit_failed"}
Json DropCountsToJson(const DropCounts& d);
// {"ks_statistic", "ks_p_value", "wasserstein", "effect_size", "median_ci95_man",
//  "median_ci95_auto", "verdict"}
Json ComparisonToJson(const Comparison& c);

// table1.json: {"rows": {"man": {"don_deg": {"n","min","max","med","avg","std"}, ...},
//  "auto": {...}}, "dropped_fraction": f, "dropped": {...by reason...},
//  "tests": {"don_deg": {...}, ...}, "frames": n}
Json Table1ToJson(const Table1& table1);
// The thresholds file: {"don_max_deg","dong_max_deg","kmin_min","kmax_max","source",
// "statistics": {measure: {summary + "histogram"}}}.
Json ThresholdsToJson(const ThresholdsResult& thresholds);

// Reads the patches of a `trailpatch human` (H.json) or `trailpatch auto` (P.json) output.
// Throws Error naming the file and the field on a malformed file.
MeasureSamples HumanSamples(const Json& human, const std::string& file);
MeasureSamples AutoSamples(const Json& automatic, const std::string& file, DropCounts* drops);
// Frames of an auto output that were processed (for "same frames as above").
size_t ProcessedFrames(const Json& automatic);

// A fitted patch as the report's scene draws it, with its verdict ("valid", "rejected_...").
struct InputPatch {
  Patch patch;
  FitStatus verdict = FitStatus::kOk;
  std::string status;
};

// One processed auto frame as the report's scene chooser sees it.
struct SceneFrame {
  long long frame = 0;
  int valid = 0;  // Its valid patches.
};

// What the report reads of one `human` or `auto` output, whatever its format (H.json, P.json,
// P.sqlite) or whether it was read back or gathered while the run streamed (experiment): the
// measures, counts and identity, never the whole file.
struct ReportInput {
  std::string path;
  std::string recording, format, recording_hash;
  Json options = Json::object();
  Json thresholds;                 // auto: as recorded (null when none).
  MeasureSamples samples;          // human: the fitted patches; auto: the valid ones.
  DropCounts drops;                // auto.
  size_t processed_frames = 0;     // auto.
  std::vector<SceneFrame> frames;  // auto: the processed frames, in order.
  // auto: the fitted patches of one of `frames` (the scene's), read when asked.
  std::function<std::vector<InputPatch>(long long frame)> frame_patches;
};

// The scene's frame: `wanted` when it is among `frames` (>= 0), else the first with most valid
// patches; -1 when there is none.
long long ChooseSceneFrame(const std::vector<SceneFrame>& frames, long long wanted);

// H.json or P.json, which must be the output of `tool` ("trailpatch human" or "trailpatch
// auto"); the auto file's DOM is kept for frame_patches.
ReportInput ReportInputFromJsonFile(const std::string& path, const std::string& tool);

}  // namespace trailpatch
