// `trailpatch check`: the statistics of a Table-I experiment against a committed baseline, so a
// change of a threshold, a filter or the fit that moves Table I is seen (and fails CI).
//
// A baseline (or current) directory holds table1.json and thresholds.json, either directly or as
// an experiment's output (DIR/report/table1.json, DIR/thresholds.json). Compared statistics:
//   table1    man/auto x {don_deg, dong_deg, kmin, kmax} x {n, min, max, med, avg, std}
//   dropped   dropped_fraction and by_reason.<reason>.fraction
//   thresholds don_max_deg, dong_max_deg, kmin_min, kmax_max
//   histogram per measure (thresholds.json statistics.<m>.histogram): the total-variation distance
//             between the two normalised histograms (0 = identical), compared with 0.
// A statistic is within when |current - baseline| <= max(abs, rel * |baseline|).
#pragma once

#include <map>
#include <string>
#include <vector>


namespace trailpatch {

struct CheckTolerance {
  double abs = 0;
  double rel = 0;
};

struct CheckOptions {
  // Keyed by measure ("don_deg", "dong_deg", "kmin", "kmax", "dropped", "thresholds",
  // "histogram") or by measure.statistic ("kmin.std", "dropped.rejected_curvature"); the most
  // specific key wins. Defaults() holds the documented defaults.
  std::map<std::string, CheckTolerance> tolerances;
  static CheckOptions Defaults();
  // {"don_deg": {"abs": 1, "rel": 0.1}, "kmin.std": {"abs": 0.2}, ...} over the defaults; unknown
  // keys (measures or statistics that are not compared) are errors naming the file and key. A
  // measure-level key replaces the defaults for every statistic of that measure (dong_deg.n too).
  void UpdateFromJsonFile(const std::string& path);
  CheckTolerance For(const std::string& measure, const std::string& statistic) const;
};

struct CheckRow {
  std::string measure, row, statistic;
  double baseline = 0, current = 0, delta = 0, tolerance = 0;
  bool within = true;
};

struct CheckResult {
  std::vector<CheckRow> rows;
  int moved = 0;  // Rows outside their tolerance.
  bool ok() const { return moved == 0; }
};

// Throws Error naming the file when an input is missing or lacks a statistic.
CheckResult CheckAgainstBaseline(const std::string& baseline_dir, const std::string& current_dir,
                                 const CheckOptions& options);

// The readable table (every row, or only the moved ones).
std::string CheckTable(const CheckResult& result, bool moved_only);

// Where table1.json / thresholds.json of a directory are (see above); throws when absent.
std::string FindTable1(const std::string& dir);
std::string FindThresholds(const std::string& dir);

}  // namespace trailpatch
