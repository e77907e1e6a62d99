// `trailpatch experiment CONFIG.json --out DIR`: recordings with their annotation files ->
// human patches -> thresholds -> auto on the same frames -> report. Regenerating Table I is this
// one command. Paths in a config are relative to the config's own folder.
//
// CONFIG: {"name": "...",
//          "recordings": [{"name": "a", "recording": "path", "annotations": "path"},
//                         {"name": "b", "synth": {"frames": 300, "seed": 1, "terrain": "rocks",
//                                             "subjects": 1, "passes": 1}}],
//          "pipeline": {...PipelineOptions overrides...},    (optional)
//          "thresholds": "T.json",   (optional: used by auto instead of the derived thresholds)
//          "seed": 1, "threads": 0, "scene": "auto|on|off",   (optional)
//          "auto_format": "json|sqlite"}  (optional: auto/NAME.json or the table auto/NAME.sqlite)
// A "synth" entry generates the recording (with its simulated footsteps) into DIR/data/NAME,
// reusing it when an identical one is already there.
// Auto streams (bounded memory): its frames go to the file and to the report as they complete.
// DIR: data/, human/NAME.json, thresholds.json, auto/NAME.json|sqlite (+ .timings.json), report/
// (index.html, table1.*, fig6*.png, scene.png, report.json), experiment.json.
#pragma once

#include <string>

#include "trailpatch/pipeline/options.h"
#include "trailpatch/study/report.h"

namespace trailpatch {

struct ExperimentOptions {
  int threads = -1;  // -1: the config's (default all cores).
  // "accurate" or "paper" (pipeline/options.h); empty: the config's pipeline.profile, else
  // accurate. A config whose pipeline names another profile is an error.
  std::string profile;
  std::string version = "unknown";
  bool progress = true;
};

// What an experiment did: experiment.json's counts and paths, the report's result and the wall
// times (which experiment.json leaves out so that it stays reproducible).
struct ExperimentResult {
  size_t human_patches = 0;       // Human patches with a fitted patch, over every recording.
  size_t auto_frames = 0;         // Frames auto processed.
  size_t auto_valid_patches = 0;
  ThresholdsFile thresholds_used;
  std::string thresholds_from;    // The file they came from.
  std::string report;             // DIR/report/index.html.
  ReportResult report_result;
  struct WallTimes {
    double data = 0, human = 0, automatic = 0, report = 0, total = 0;  // [s]
  } wall_s;
};

// Writes DIR (above) and experiment.json.
ExperimentResult RunExperiment(const std::string& config_path, const std::string& out_dir,
                   const ExperimentOptions& options);

}  // namespace trailpatch
