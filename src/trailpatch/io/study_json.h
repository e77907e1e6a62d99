// The study's statistics as files and back: table1.json, the thresholds file, and the measures
// the report and `thresholds` read from H.json (`trailpatch human`) and P.json (`trailpatch auto`).
// io sits above study/measures + table1 (target trailpatch_measures) and below the rest of study.
#pragma once

#include <string>

#include "trailpatch/stats/statistics.h"
#include "trailpatch/measures/measures.h"
#include "trailpatch/measures/table1.h"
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

// A `human` or `auto` output as the report reads it: the parsed file and its path.
struct ReportInput {
  Json json;
  std::string path;
};
ReportInput ReadReportInput(const std::string& path);  // ReadJsonFile's errors.

}  // namespace trailpatch
