#include "trailpatch/study/check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <set>
#include <utility>

#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

const char* const kMeasures[] = {"don_deg", "dong_deg", "kmin", "kmax"};
const char* const kStats[] = {"n", "min", "max", "med", "avg", "std"};
const char* const kRows[] = {"man", "auto"};
const char* const kThresholds[] = {"don_max_deg", "dong_max_deg", "kmin_min", "kmax_max"};

std::string FindFile(const std::string& dir, const std::string& name, const std::string& sub) {
  if (fs::is_regular_file(fs::path(dir) / name)) return (fs::path(dir) / name).string();
  if (!sub.empty() && fs::is_regular_file(fs::path(dir) / sub / name))
    return (fs::path(dir) / sub / name).string();
  ThrowError(dir, 0, name,
             "not found (expected " + name + (sub.empty() ? "" : " or " + sub + "/" + name) +
                 " in this directory)");
}

// The number at a dotted path ("dropped.dropped_fraction"); errors name the file and the path.
double Number(const Json& j, const std::string& file, const std::string& field) {
  JsonReader r(j, file);
  for (size_t start = 0;;) {
    const size_t dot = field.find('.', start);
    r = r[field.substr(start, dot == std::string::npos ? std::string::npos : dot - start)];
    if (dot == std::string::npos) return r.Number();
    start = dot + 1;
  }
}

// Total-variation distance of two histograms, each read as a piecewise-constant density over its
// own [lo, hi] (bins may differ: they follow the data's range), integrated on a common grid.
double HistogramDistance(const Json& a, const Json& b, const std::string& file,
                         const std::string& field) {
  struct H {
    double lo = 0, hi = 0, total = 0;
    std::vector<double> counts;
    double Density(double x) const {
      if (counts.empty() || total <= 0 || !(hi > lo) || x < lo || x >= hi) return 0.0;
      const size_t i = std::min(counts.size() - 1, size_t((x - lo) / (hi - lo) * counts.size()));
      return counts[i] / total / ((hi - lo) / counts.size());
    }
  };
  auto read = [&](const Json& j) {
    H h;
    if (!j.is_object() || !j.contains("counts") || !j["counts"].is_array() || !j.contains("lo") ||
        !j.contains("hi") || !j["lo"].is_number() || !j["hi"].is_number())
      ThrowError(file, 0, field, "expected a histogram {lo, hi, counts}");
    h.lo = j["lo"].get<double>();
    h.hi = j["hi"].get<double>();
    for (const Json& c : j["counts"]) {
      if (!c.is_number()) ThrowError(file, 0, field + ".counts", "expected numbers");
      h.counts.push_back(c.get<double>());
      h.total += h.counts.back();
    }
    return h;
  };
  const H ha = read(a), hb = read(b);
  if (ha.total <= 0 || hb.total <= 0) return ha.total == hb.total ? 0.0 : 1.0;
  const double lo = std::min(ha.lo, hb.lo), hi = std::max(ha.hi, hb.hi);
  if (!(hi > lo)) return 0.0;
  constexpr int kSteps = 4000;
  const double dx = (hi - lo) / kSteps;
  double d = 0;
  for (int i = 0; i < kSteps; ++i) {
    const double x = lo + (i + 0.5) * dx;
    d += std::abs(ha.Density(x) - hb.Density(x)) * dx;
  }
  return std::min(1.0, 0.5 * d);
}

}  // namespace

std::string FindTable1(const std::string& dir) { return FindFile(dir, "table1.json", "report"); }
std::string FindThresholds(const std::string& dir) { return FindFile(dir, "thresholds.json", ""); }

CheckOptions CheckOptions::Defaults() {
  CheckOptions o;
  o.tolerances["don_deg"] = {0.25, 0.05};     // [deg]
  o.tolerances["dong_deg"] = {0.25, 0.05};    // [deg]
  o.tolerances["kmin"] = {0.05, 0.05};        // [1/m]
  o.tolerances["kmax"] = {0.05, 0.05};        // [1/m]
  o.tolerances["don_deg.n"] = {0, 0.02};      // Counts: 2%.
  o.tolerances["dong_deg.n"] = {0, 0.02};
  o.tolerances["kmin.n"] = {0, 0.02};
  o.tolerances["kmax.n"] = {0, 0.02};
  o.tolerances["dropped"] = {0.005, 0.1};     // Fractions.
  o.tolerances["thresholds"] = {0.25, 0.05};  // Degrees or 1/m.
  o.tolerances["histogram"] = {0.05, 0};      // Total-variation distance.
  return o;
}

void CheckOptions::UpdateFromJsonFile(const std::string& path) {
  const Json j = ReadJsonFile(path);
  if (!j.is_object()) ThrowError(path, 0, "", "expected a JSON object of tolerances");
  std::set<std::string> measures = {"dropped", "thresholds", "histogram"};
  for (const char* m : kMeasures) measures.insert(m);
  // Measure-level keys first, each replacing the defaults' statistic-level keys of its measure
  // (so {"dong_deg": ...} covers dong_deg.n too); then the statistic-level keys of the file.
  std::vector<std::pair<std::string, Json>> items;
  for (const auto& [key, value] : j.items())
    if (key.find('.') == std::string::npos) items.emplace_back(key, value);
  for (const auto& [key, value] : j.items())
    if (key.find('.') != std::string::npos) items.emplace_back(key, value);
  for (const auto& [key, value] : items) {
    const size_t dot = key.find('.');
    if (dot == std::string::npos)
      for (auto it = tolerances.begin(); it != tolerances.end();)
        it = it->first.rfind(key + ".", 0) == 0 ? tolerances.erase(it) : std::next(it);
    const std::string measure = key.substr(0, dot);
    if (!measures.count(measure))
      ThrowError(path, 0, key,
                 "unknown measure (expected don_deg, dong_deg, kmin, kmax, dropped, thresholds or "
                 "histogram, optionally .statistic)");
    if (dot != std::string::npos && std::find(std::begin(kMeasures), std::end(kMeasures), measure) != std::end(kMeasures)) {
      const std::string stat = key.substr(dot + 1);
      if (std::find(std::begin(kStats), std::end(kStats), stat) == std::end(kStats))
        ThrowError(path, 0, key, "unknown statistic (expected n, min, max, med, avg or std)");
    }
    if (!value.is_object()) ThrowError(path, 0, key, "expected {\"abs\": A, \"rel\": R}");
    CheckTolerance t = For(measure, dot == std::string::npos ? "" : key.substr(dot + 1));
    for (const auto& [k, v] : value.items()) {
      if (k != "abs" && k != "rel") ThrowError(path, 0, key + "." + k, "unknown key (expected abs or rel)");
      if (!v.is_number() || !(v.get<double>() >= 0) || !std::isfinite(v.get<double>()))
        ThrowError(path, 0, key + "." + k, "expected a finite number >= 0");
      (k == "abs" ? t.abs : t.rel) = v.get<double>();
    }
    tolerances[key] = t;
  }
}

CheckTolerance CheckOptions::For(const std::string& measure, const std::string& statistic) const {
  auto it = tolerances.find(measure + "." + statistic);
  if (!statistic.empty() && it != tolerances.end()) return it->second;
  it = tolerances.find(measure);
  if (it != tolerances.end()) return it->second;
  return {};
}

CheckResult CheckAgainstBaseline(const std::string& baseline_dir, const std::string& current_dir,
                                 const CheckOptions& options) {
  const std::string bt = FindTable1(baseline_dir), ct = FindTable1(current_dir);
  const std::string bh = FindThresholds(baseline_dir), ch = FindThresholds(current_dir);
  const Json b1 = ReadJsonFile(bt), c1 = ReadJsonFile(ct);
  const Json b2 = ReadJsonFile(bh), c2 = ReadJsonFile(ch);
  CheckResult r;
  auto add = [&](const std::string& measure, const std::string& row, const std::string& stat,
                 const std::string& tol_measure, const std::string& tol_stat, double base,
                 double cur) {
    CheckRow x;
    x.measure = measure;
    x.row = row;
    x.statistic = stat;
    x.baseline = base;
    x.current = cur;
    x.delta = cur - base;
    const CheckTolerance t = options.For(tol_measure, tol_stat);
    x.tolerance = std::max(t.abs, t.rel * std::abs(base));
    x.within = std::abs(x.delta) <= x.tolerance;
    r.moved += !x.within;
    r.rows.push_back(x);
  };
  for (const char* m : kMeasures)
    for (const char* row : kRows)
      for (const char* s : kStats) {
        const std::string f = std::string("rows.") + row + "." + m + "." + s;
        add(m, row, s, m, s, Number(b1, bt, f), Number(c1, ct, f));
      }
  add("dropped", "auto", "dropped_fraction", "dropped", "", Number(b1, bt, "dropped.dropped_fraction"),
      Number(c1, ct, "dropped.dropped_fraction"));
  for (const char* reason : {"rejected_curvature", "rejected_residual", "rejected_coverage"}) {
    const std::string f = std::string("dropped.by_reason.") + reason + ".fraction";
    add("dropped", "auto", reason, "dropped", reason, Number(b1, bt, f), Number(c1, ct, f));
  }
  for (const char* t : kThresholds) add("thresholds", "man", t, "thresholds", t, Number(b2, bh, t), Number(c2, ch, t));
  for (const char* m : kMeasures) {
    const std::string f = std::string("statistics.") + m + ".histogram";
    const Json* hb = b2.contains("statistics") && b2["statistics"].contains(m) ? &b2["statistics"][m] : nullptr;
    const Json* hc = c2.contains("statistics") && c2["statistics"].contains(m) ? &c2["statistics"][m] : nullptr;
    if (!hb || !hb->contains("histogram")) ThrowError(bh, 0, f, "missing");
    if (!hc || !hc->contains("histogram")) ThrowError(ch, 0, f, "missing");
    add(m, "man", "histogram_tv", "histogram", m, 0.0,
        HistogramDistance((*hb)["histogram"], (*hc)["histogram"], ch, f));
  }
  return r;
}

std::string CheckTable(const CheckResult& result, bool moved_only) {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line, "%-11s %-5s %-19s %14s %14s %12s %10s  %s\n", "measure", "row",
                "statistic", "baseline", "current", "delta", "tolerance", "verdict");
  s += line;
  for (const CheckRow& x : result.rows) {
    if (moved_only && x.within) continue;
    std::snprintf(line, sizeof line, "%-11s %-5s %-19s %14.6g %14.6g %12.4g %10.4g  %s\n",
                  x.measure.c_str(), x.row.c_str(), x.statistic.c_str(), x.baseline, x.current,
                  x.delta, x.tolerance, x.within ? "ok" : "MOVED");
    s += line;
  }
  return s;
}

}  // namespace trailpatch
