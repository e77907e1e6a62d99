// Table I (paper Sec. IV-B): per measure, rows man and auto with min, max, med, avg, std and n;
// the dropped fraction by reason; and the two-sample tests of whether they are comparable. And
// the thresholds derived from the human rows. io/study_json.h writes both as JSON.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "trailpatch/stats/statistics.h"
#include "trailpatch/measures/measures.h"

namespace trailpatch {

struct Table1 {
  std::array<Summary, kMeasures.size()> man, automatic;  // Indexed by Measure.
  DropCounts dropped;
  std::array<Comparison, kMeasures.size()> tests;        // Indexed by Measure.
  size_t frames = 0;  // Auto frames processed (the report sets it).
};

Table1 BuildTable1(const MeasureSamples& man, const MeasureSamples& automatic,
                   const DropCounts& drops, uint64_t seed);
std::string Table1Markdown(const Table1& table1);  // The paper's layout, two decimals.
std::string Table1Csv(const Table1& table1);       // measure,row,n,min,max,med,avg,std

// Where the human patches came from (the thresholds file's "source").
struct ThresholdsSource {
  struct File {
    std::string file, content_hash;
  };
  std::vector<File> human;
  std::string config;  // The experiment's config; empty for `trailpatch thresholds`.
};

// What `trailpatch thresholds` computes (read back by pipeline/options.h
// ThresholdsFile::Read): the 3-sigma values and each measure's summary and histogram.
struct ThresholdsResult {
  Thresholds values;
  std::array<Summary, kMeasures.size()> statistics;   // Indexed by Measure.
  std::array<Histogram, kMeasures.size()> histograms;
  ThresholdsSource source;
};
ThresholdsResult ComputeThresholds(const MeasureSamples& man, const ThresholdsSource& source);

}  // namespace trailpatch
