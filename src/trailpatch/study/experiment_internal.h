// The experiment's steps (experiment.cc), shared by the one-machine RunExperiment and the
// sharded stages (shards.h): the resolved config, the human runs, the thresholds, the report.
// Internal to study.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "trailpatch/pipeline/options.h"
#include "trailpatch/study/experiment.h"
#include "trailpatch/study/report.h"

namespace trailpatch::experiment_internal {

struct Entry {
  std::string name, recording, annotations;
};

// The config resolved: what every stage of the experiment runs with.
struct Config {
  std::string path;  // The config file.
  std::string dir;   // Its folder (its paths are relative to it).
  PipelineOptions pipeline;
  int threads = 0;
  ReportOptions report;
  std::string auto_format = "json";  // The auto outputs: "json" (P.json) or "sqlite" (P.sqlite).
  std::string thresholds_file;       // The config's "thresholds" (resolved), or empty.
  size_t piece_frames = 500;         // Frames per piece of a sharded stage ("piece_frames").
  std::vector<Entry> entries;
};

double Since(std::chrono::steady_clock::time_point t0);

// Reads and checks the config; makes DIR/human, DIR/auto and the synthetic recordings (reused when
// identical ones are there; concurrent shards wait for the one generating).
Config ReadConfig(const std::string& config_path, const std::string& out_dir,
                  const ExperimentOptions& eo);

// DIR/human/NAME.json of every recording, read back as the report's inputs.
std::vector<ReportInput> RunHumans(const Config& config, const std::string& out_dir,
                                   const std::string& version);
// DIR/thresholds.json from the human patches; returns the thresholds auto uses (the config's
// when it names a file). Sets result's human_patches and thresholds fields.
ThresholdsFile DeriveThresholds(const Config& config, const std::vector<ReportInput>& humans,
                                const std::string& out_dir, ExperimentResult* result);
// The thresholds auto uses, once DIR/thresholds.json exists.
ThresholdsFile UsedThresholds(const Config& config, const std::string& out_dir,
                              ExperimentResult* result);
// The report and experiment.json.
void FinishExperiment(const Config& config, const std::vector<ReportInput>& humans,
                      const std::vector<ReportInput>& autos, const std::string& out_dir,
                      const std::string& version, ExperimentResult* result);

}  // namespace trailpatch::experiment_internal
