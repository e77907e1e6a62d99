// `trailpatch sweep CONFIG --grid dong_max_deg=20:40:5,don_max_deg=10:20:5 --out DIR`: the
// experiment at every point of a grid of thresholds, sharing what does not depend on them (the
// human stage and the derived thresholds, run once in DIR/base), and one summary table a user
// picks thresholds from: per point the Table I auto rows, the dropped fraction and the distance of
// each auto measure to the man row (Wasserstein, effect size, KS p).
#pragma once

#include <string>
#include <vector>

#include "trailpatch/study/experiment.h"

namespace trailpatch {

// One axis of the grid: a threshold key and its values.
struct SweepAxis {
  std::string key;  // don_max_deg, dong_max_deg, kmin_min or kmax_max.
  std::vector<double> values;
};
// "key=lo:hi:step[,key=...]" (a single value: "key=v"); one-line errors name the part.
std::vector<SweepAxis> ParseSweepGrid(const std::string& spec);

struct SweepPoint {
  std::string name;                                     // "p000", "p001", ...
  std::vector<std::pair<std::string, double>> values;  // The grid's keys at this point.
  std::string dir;                                      // DIR/points/NAME.
};
// Every point of the grid, the last axis fastest.
std::vector<SweepPoint> SweepPoints(const std::vector<SweepAxis>& grid, const std::string& out_dir);

struct SweepResult {
  std::vector<SweepPoint> points;
  std::string table_md, table_csv, json;  // DIR/sweep.md, sweep.csv, sweep.json.
};

// Runs the base (human + thresholds), then every point (auto + report, sharing the base's human
// outputs), then the summary. `point` >= 0: that point only (a cluster array task); -1: all of
// them then the summary; -2: only the summary (every point must be done).
SweepResult RunSweep(const std::string& config_path, const std::vector<SweepAxis>& grid,
                     const std::string& out_dir, const ExperimentOptions& options, int point = -1);

}  // namespace trailpatch
