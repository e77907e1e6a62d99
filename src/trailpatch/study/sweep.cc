#include "trailpatch/study/sweep.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "trailpatch/measures/measures.h"
#include "trailpatch/study/experiment_internal.h"
#include "trailpatch/study/shards.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/file_lock.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

const char* const kKeys[] = {"don_max_deg", "dong_max_deg", "kmin_min", "kmax_max"};

double Number(const std::string& part, const std::string& text) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    ThrowError("", 0, "--grid", "'" + part + "': expected a number, got '" + text + "'");
  return v;
}

// The base: human patches and thresholds once, in DIR/base.
void RunBase(const std::string& config, const std::string& base, const ExperimentOptions& eo) {
  RunExperimentStage(config, base, eo, ExperimentStage::kHuman, {});
  RunExperimentStage(config, base, eo, ExperimentStage::kThresholds, {});
}

// The point's config: the original with its recordings resolved (the base's data) and the
// point's thresholds file.
std::string PointConfig(const std::string& config, const std::string& base, const SweepPoint& p,
                        const ExperimentOptions& eo) {
  const experiment_internal::Config c = experiment_internal::ReadConfig(config, base, eo);
  Json t = ReadJsonFile(base + "/thresholds.json");
  t.erase("statistics");
  Json grid = Json::object();
  for (const auto& [key, v] : p.values) {
    t[key] = v;
    grid[key] = v;
  }
  t["source"] = {{"derived", fs::absolute(base + "/thresholds.json").lexically_normal().string()},
                 {"sweep", grid}};
  MakeDirectories(p.dir);
  WriteJsonFile(p.dir + "/point_thresholds.json", t);
  Json j = ReadJsonFile(config);
  Json recordings = Json::array();
  for (const auto& e : c.entries)
    recordings.push_back({{"name", e.name}, {"recording", fs::absolute(e.recording).lexically_normal().string()},
                          {"annotations", fs::absolute(e.annotations).lexically_normal().string()}});
  j["recordings"] = recordings;
  j["thresholds"] = fs::absolute(p.dir + "/point_thresholds.json").lexically_normal().string();
  WriteJsonFile(p.dir + "/config.json", j);
  return p.dir + "/config.json";
}

// One point: the base's human outputs and thresholds, auto with the point's thresholds, the report.
void RunPoint(const std::string& config, const std::string& base, const SweepPoint& p,
              const ExperimentOptions& eo) {
  const std::string pc = PointConfig(config, base, p, eo);
  MakeDirectories(p.dir + "/human");
  for (const auto& f : fs::directory_iterator(base + "/human"))
    WriteFileAtomic(p.dir + "/human/" + f.path().filename().string(), ReadFileToString(f.path().string()));
  WriteFileAtomic(p.dir + "/thresholds.json", ReadFileToString(base + "/thresholds.json"));
  RunExperimentStage(pc, p.dir, eo, ExperimentStage::kAuto, {});
  RunExperimentStage(pc, p.dir, eo, ExperimentStage::kReport, {});
}

std::string Fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// sweep.json / .csv / .md from every point's table1.json.
SweepResult Summarise(const std::vector<SweepPoint>& points, const std::string& out) {
  SweepResult r;
  r.points = points;
  Json rows = Json::array();
  std::ostringstream csv, md;
  csv << "point";
  md << "| point |";
  for (const auto& [key, v] : points.front().values) {
    csv << "," << key;
    md << " " << key << " |";
  }
  csv << ",frames,dropped_fraction";
  md << " auto n | dropped % |";
  for (Measure m : kMeasures) {
    csv << "," << MeasureKey(m) << "_n," << MeasureKey(m) << "_med," << MeasureKey(m) << "_avg,"
        << MeasureKey(m) << "_std," << MeasureKey(m) << "_wasserstein," << MeasureKey(m) << "_effect_size,"
        << MeasureKey(m) << "_ks_p";
    md << " " << MeasureLabel(m) << " W (effect) |";
  }
  csv << "\n";
  md << "\n|---|";
  for (size_t i = 0; i < points.front().values.size() + 2 + kMeasures.size(); ++i) md << "---|";
  md << "\n";
  for (const SweepPoint& p : points) {
    const std::string file = p.dir + "/report/table1.json";
    if (!fs::exists(file)) ThrowError(file, "missing: point " + p.name + " has not run (sweep --point)");
    const Json t = ReadJsonFile(file);
    Json row = {{"point", p.name}, {"dir", p.dir}, {"frames", t["frames"]},
                {"dropped_fraction", t["dropped_fraction"]}, {"auto", t["rows"]["auto"]},
                {"distance_to_man", Json::object()}};
    csv << p.name;
    md << "| " << p.name << " |";
    for (const auto& [key, v] : p.values) {
      row["thresholds"][key] = v;
      csv << "," << v;
      md << " " << Fixed(v, 2) << " |";
    }
    csv << "," << t["frames"].get<size_t>() << "," << t["dropped_fraction"].get<double>();
    md << " " << t["rows"]["auto"]["kmin"]["n"].get<size_t>() << " | "
       << Fixed(100 * t["dropped_fraction"].get<double>(), 2) << " |";
    for (Measure m : kMeasures) {
      const Json& a = t["rows"]["auto"][MeasureKey(m)];
      const Json& d = t["tests"][MeasureKey(m)];
      row["distance_to_man"][MeasureKey(m)] = {{"wasserstein", d["wasserstein"]},
                                               {"effect_size", d["effect_size"]},
                                               {"ks_p_value", d["ks_p_value"]},
                                               {"verdict", d["verdict"]}};
      csv << "," << a["n"] << "," << a["med"] << "," << a["avg"] << "," << a["std"] << ","
          << d["wasserstein"] << "," << d["effect_size"] << "," << d["ks_p_value"];
      md << " " << Fixed(d["wasserstein"].get<double>(), 3) << " (" << Fixed(d["effect_size"].get<double>(), 2) << ") |";
    }
    csv << "\n";
    md << "\n";
    rows.push_back(row);
  }
  const Json man = ReadJsonFile(points.front().dir + "/report/table1.json")["rows"]["man"];
  r.json = DumpJson(Json{{"tool", "trailpatch sweep"}, {"man", man}, {"points", rows}});
  r.table_csv = csv.str();
  r.table_md = md.str();
  WriteFileAtomic(out + "/sweep.json", r.json);
  WriteFileAtomic(out + "/sweep.csv", r.table_csv);
  WriteFileAtomic(out + "/sweep.md", r.table_md);
  return r;
}

}  // namespace

std::vector<SweepAxis> ParseSweepGrid(const std::string& spec) {
  std::vector<SweepAxis> grid;
  for (const std::string& part : Split(spec, ',')) {
    const size_t eq = part.find('=');
    if (eq == std::string::npos) ThrowError("", 0, "--grid", "'" + part + "': expected key=lo:hi:step");
    SweepAxis a;
    a.key = part.substr(0, eq);
    bool known = false;
    for (const char* k : kKeys) known |= a.key == k;
    if (!known)
      ThrowError("", 0, "--grid", "'" + a.key + "': expected one of don_max_deg, dong_max_deg, kmin_min, kmax_max");
    for (const SweepAxis& o : grid)
      if (o.key == a.key) ThrowError("", 0, "--grid", "'" + a.key + "' given twice");
    const std::vector<std::string> r = Split(part.substr(eq + 1), ':');
    if (r.size() == 1) {
      a.values.push_back(Number(part, r[0]));
    } else if (r.size() == 3) {
      const double lo = Number(part, r[0]), hi = Number(part, r[1]), step = Number(part, r[2]);
      if (!(step > 0) || hi < lo) ThrowError("", 0, "--grid", "'" + part + "': expected lo <= hi and step > 0");
      const long long n = static_cast<long long>(std::floor((hi - lo) / step + 1e-9)) + 1;
      if (n > 1000) ThrowError("", 0, "--grid", "'" + part + "': more than 1000 values");
      for (long long i = 0; i < n; ++i) a.values.push_back(lo + static_cast<double>(i) * step);
    } else {
      ThrowError("", 0, "--grid", "'" + part + "': expected key=lo:hi:step or key=value");
    }
    grid.push_back(std::move(a));
  }
  if (grid.empty()) ThrowError("", 0, "--grid", "expected at least one key=lo:hi:step");
  return grid;
}

std::vector<SweepPoint> SweepPoints(const std::vector<SweepAxis>& grid, const std::string& out) {
  std::vector<SweepPoint> points(1);
  for (const SweepAxis& a : grid) {
    std::vector<SweepPoint> next;
    for (const SweepPoint& p : points)
      for (double v : a.values) {
        SweepPoint q = p;
        q.values.emplace_back(a.key, v);
        next.push_back(std::move(q));
      }
    points = std::move(next);
  }
  for (size_t i = 0; i < points.size(); ++i) {
    char n[16];
    std::snprintf(n, sizeof n, "p%03zu", i);
    points[i].name = n;
    points[i].dir = out + "/points/" + n;
  }
  return points;
}

SweepResult RunSweep(const std::string& config, const std::vector<SweepAxis>& grid,
                     const std::string& out, const ExperimentOptions& eo, int point) {
  const std::vector<SweepPoint> points = SweepPoints(grid, out);
  if (point >= static_cast<int>(points.size()))
    ThrowError("", 0, "--point", std::to_string(point) + " is outside 0.." + std::to_string(points.size() - 1));
  const std::string base = out + "/base";
  if (point != -2) {
    {
      // Every point needs the base: the first task to get here makes it, the others wait for the
      // lock and find its pieces done.
      MakeDirectories(out);
      const DirectoryLock lock(out + "/base.lock");
      RunBase(config, base, eo);
    }
    for (size_t i = 0; i < points.size(); ++i) {
      if (point >= 0 && static_cast<size_t>(point) != i) continue;
      if (eo.progress) std::fprintf(stderr, "sweep: point %s\n", points[i].name.c_str());
      RunPoint(config, base, points[i], eo);
    }
    if (point >= 0) return {points, "", "", ""};
  }
  return Summarise(points, out);
}

}  // namespace trailpatch
