#include "trailpatch/study/table1.h"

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

Json BuildTable1(const MeasureSamples& man, const MeasureSamples& automatic,
                 const DropCounts& drops, uint64_t seed) {
  Json rows = {{"man", Json::object()}, {"auto", Json::object()}}, tests = Json::object();
  // The bootstraps dominate (2 x 2000 resamples per measure, O(n) each): measures in parallel,
  // each with its own seed (seed + 17 (i + 1)), so the result does not depend on the threads.
  std::array<Comparison, kMeasures.size()> comparisons;
  ParallelFor(kMeasures.size(), 0, [&](size_t i) {
    const Measure m = kMeasures[i];
    comparisons[i] = Compare(man[m], automatic[m], seed + 17 * (i + 1));
  });
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    const Measure m = kMeasures[i];
    rows["man"][MeasureKey(m)] = Summarize(man[m], std::string("man ") + MeasureKey(m)).ToJson();
    rows["auto"][MeasureKey(m)] =
        Summarize(automatic[m], std::string("auto ") + MeasureKey(m)).ToJson();
    tests[MeasureKey(m)] = comparisons[i].ToJson();
  }
  return Json{{"rows", rows},
              {"dropped_fraction", drops.dropped_fraction()},
              {"dropped", drops.ToJson()},
              {"tests", tests}};
}

std::string Table1Markdown(const Json& t) {
  std::ostringstream out;
  out << "| measure | min | max | med | avg | std | n | |\n|---|---:|---:|---:|---:|---:|---:|---|\n";
  for (Measure m : kMeasures) {
    for (const char* row : {"man", "auto"}) {
      const Json& s = t["rows"][row][MeasureKey(m)];
      out << "| " << (std::string(row) == "man" ? std::string(MeasureLabel(m)) + " (" + MeasureUnit(m) + ")" : "")
          << " | " << Fixed(s["min"]) << " | " << Fixed(s["max"]) << " | " << Fixed(s["med"]) << " | "
          << Fixed(s["avg"]) << " | " << Fixed(s["std"]) << " | " << s["n"].get<size_t>() << " | " << row
          << " |\n";
    }
  }
  out << "\nDropped by the validation checks: " << Fixed(100.0 * t["dropped_fraction"].get<double>(), 1)
      << "% of " << t["dropped"]["fitted"].get<size_t>() << " fitted patches (curvature "
      << t["dropped"]["by_reason"]["rejected_curvature"]["count"].get<size_t>() << ", residual "
      << t["dropped"]["by_reason"]["rejected_residual"]["count"].get<size_t>() << ", coverage "
      << t["dropped"]["by_reason"]["rejected_coverage"]["count"].get<size_t>() << ").\n\n";
  out << "| measure | KS D | KS p | Wasserstein | effect | median man [95% CI] | median auto [95% CI] | verdict |\n"
         "|---|---:|---:|---:|---:|---|---|---|\n";
  for (Measure m : kMeasures) {
    const Json& c = t["tests"][MeasureKey(m)];
    out << "| " << MeasureLabel(m) << " | " << Fixed(c["ks_statistic"], 3) << " | "
        << Fixed(c["ks_p_value"], 4) << " | " << Fixed(c["wasserstein"], 3) << " | "
        << Fixed(c["effect_size"], 2) << " | " << Fixed(t["rows"]["man"][MeasureKey(m)]["med"]) << " ["
        << Fixed(c["median_ci95_man"][0]) << ", " << Fixed(c["median_ci95_man"][1]) << "] | "
        << Fixed(t["rows"]["auto"][MeasureKey(m)]["med"]) << " [" << Fixed(c["median_ci95_auto"][0])
        << ", " << Fixed(c["median_ci95_auto"][1]) << "] | " << c["verdict"].get<std::string>() << " |\n";
  }
  return out.str();
}

std::string Table1Csv(const Json& t) {
  std::ostringstream out;
  out << "measure,row,n,min,max,med,avg,std\n";
  for (Measure m : kMeasures)
    for (const char* row : {"man", "auto"}) {
      const Json& s = t["rows"][row][MeasureKey(m)];
      out << MeasureKey(m) << "," << row << "," << s["n"].get<size_t>() << "," << Fixed(s["min"], 6)
          << "," << Fixed(s["max"], 6) << "," << Fixed(s["med"], 6) << "," << Fixed(s["avg"], 6)
          << "," << Fixed(s["std"], 6) << "\n";
    }
  return out.str();
}

Json BuildThresholdsJson(const MeasureSamples& man, const Json& source) {
  Summary s[4];
  Json stats = Json::object();
  for (Measure m : kMeasures) {
    s[static_cast<int>(m)] = Summarize(man[m], MeasureKey(m));
    Json j = s[static_cast<int>(m)].ToJson();
    j["histogram"] = MeasureHistogram(m, man[m]).ToJson();
    stats[MeasureKey(m)] = j;
  }
  const ThresholdValues t = ThresholdsFromSummaries(s[0], s[1], s[2], s[3]);
  return Json{{"don_max_deg", t.don_max_deg}, {"dong_max_deg", t.dong_max_deg},
              {"kmin_min", t.kmin_min},       {"kmax_max", t.kmax_max},
              {"source", source},             {"statistics", stats}};
}

}  // namespace trailpatch
