#include "trailpatch/measures/table1.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "trailpatch/util/parallel.h"

namespace trailpatch {
namespace {

std::string Fixed(double v, int decimals = 2) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0.00") s = "0.00";
  return s;
}

// A histogram range that suits the measure: angles from 0, curvatures symmetric-ish.
Histogram MeasureHistogram(Measure m, const std::vector<double>& v) {
  if (v.empty()) return MakeHistogram(v, 0, 1, 30);
  double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());
  if (m == Measure::kDon || m == Measure::kDong) lo = 0;
  if (!(hi > lo)) hi = lo + 1;
  return MakeHistogram(v, lo, hi, 30);
}

}  // namespace

Table1 BuildTable1(const MeasureSamples& man, const MeasureSamples& automatic,
                   const DropCounts& drops, uint64_t seed) {
  Table1 t;
  // The bootstraps dominate (2 x 2000 resamples per measure, O(n) each): measures in parallel,
  // each with its own seed (seed + 17 (i + 1)), so the result does not depend on the threads.
  ParallelFor(kMeasures.size(), 0, [&](size_t i) {
    const Measure m = kMeasures[i];
    t.tests[i] = Compare(man[m], automatic[m], seed + 17 * (i + 1));
  });
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    const Measure m = kMeasures[i];
    t.man[i] = Summarize(man[m], std::string("man ") + MeasureKey(m));
    t.automatic[i] = Summarize(automatic[m], std::string("auto ") + MeasureKey(m));
  }
  t.dropped = drops;
  return t;
}

std::string Table1Markdown(const Table1& t) {
  std::ostringstream out;
  out << "| measure | min | max | med | avg | std | n | |\n|---|---:|---:|---:|---:|---:|---:|---|\n";
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    const Measure m = kMeasures[i];
    for (const char* row : {"man", "auto"}) {
      const Summary& s = std::string(row) == "man" ? t.man[i] : t.automatic[i];
      out << "| " << (std::string(row) == "man" ? std::string(MeasureLabel(m)) + " (" + MeasureUnit(m) + ")" : "")
          << " | " << Fixed(s.min) << " | " << Fixed(s.max) << " | " << Fixed(s.median) << " | "
          << Fixed(s.mean) << " | " << Fixed(s.std) << " | " << s.n << " | " << row << " |\n";
    }
  }
  const DropCounts& d = t.dropped;
  out << "\nDropped by the validation checks: " << Fixed(100.0 * d.dropped_fraction(), 1) << "% of "
      << d.validated() << " fitted patches (curvature " << d.rejected_curvature << ", residual "
      << d.rejected_residual << ", coverage " << d.rejected_coverage << ").\n\n";
  out << "| measure | KS D | KS p | Wasserstein | effect | median man [95% CI] | median auto [95% CI] | verdict |\n"
         "|---|---:|---:|---:|---:|---|---|---|\n";
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    const Comparison& c = t.tests[i];
    out << "| " << MeasureLabel(kMeasures[i]) << " | " << Fixed(c.ks.statistic, 3) << " | "
        << Fixed(c.ks.p_value, 4) << " | " << Fixed(c.wasserstein, 3) << " | "
        << Fixed(c.effect_size, 2) << " | " << Fixed(t.man[i].median) << " ["
        << Fixed(c.median_ci_a.lo) << ", " << Fixed(c.median_ci_a.hi) << "] | "
        << Fixed(t.automatic[i].median) << " [" << Fixed(c.median_ci_b.lo) << ", "
        << Fixed(c.median_ci_b.hi) << "] | " << c.verdict << " |\n";
  }
  return out.str();
}

std::string Table1Csv(const Table1& t) {
  std::ostringstream out;
  out << "measure,row,n,min,max,med,avg,std\n";
  for (size_t i = 0; i < kMeasures.size(); ++i)
    for (const char* row : {"man", "auto"}) {
      const Summary& s = std::string(row) == "man" ? t.man[i] : t.automatic[i];
      out << MeasureKey(kMeasures[i]) << "," << row << "," << s.n << "," << Fixed(s.min, 6) << ","
          << Fixed(s.max, 6) << "," << Fixed(s.median, 6) << "," << Fixed(s.mean, 6) << ","
          << Fixed(s.std, 6) << "\n";
    }
  return out.str();
}

ThresholdsResult ComputeThresholds(const MeasureSamples& man, const ThresholdsSource& source) {
  ThresholdsResult t;
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    const Measure m = kMeasures[i];
    t.statistics[i] = Summarize(man[m], MeasureKey(m));
    t.histograms[i] = MeasureHistogram(m, man[m]);
  }
  t.values = ThresholdsFromSummaries(t.statistics[0], t.statistics[1], t.statistics[2], t.statistics[3]);
  t.source = source;
  return t;
}

}  // namespace trailpatch
