#include "trailpatch/io/study_json.h"

#include <algorithm>
#include <map>
#include <memory>

#include "trailpatch/patch/patch.h"
#include "trailpatch/util/error.h"

namespace trailpatch {

Json SummaryToJson(const Summary& s) {
  return Json{{"n", s.n}, {"min", s.min}, {"max", s.max}, {"med", s.median}, {"avg", s.mean}, {"std", s.std}};
}

Json HistogramToJson(const Histogram& h) {
  return Json{{"lo", h.lo}, {"hi", h.hi}, {"counts", h.counts}, {"below", h.below}, {"above", h.above}};
}

Json DropCountsToJson(const DropCounts& d) {
  const double n = static_cast<double>(std::max<size_t>(d.validated(), 1));
  auto reason = [n](size_t count) { return Json{{"count", count}, {"fraction", count / n}}; };
  return Json{{"fitted", d.validated()},
              {"valid", d.valid},
              {"dropped_fraction", d.dropped_fraction()},
              {"by_reason",
               {{"rejected_curvature", reason(d.rejected_curvature)},
                {"rejected_residual", reason(d.rejected_residual)},
                {"rejected_coverage", reason(d.rejected_coverage)}}},
              {"fit_failed", d.fit_failed}};
}

Json ComparisonToJson(const Comparison& c) {
  return Json{{"ks_statistic", c.ks.statistic},
              {"ks_p_value", c.ks.p_value},
              {"wasserstein", c.wasserstein},
              {"effect_size", c.effect_size},
              {"median_ci95_man", {c.median_ci_a.lo, c.median_ci_a.hi}},
              {"median_ci95_auto", {c.median_ci_b.lo, c.median_ci_b.hi}},
              {"verdict", c.verdict}};
}

Json Table1ToJson(const Table1& t) {
  Json rows = {{"man", Json::object()}, {"auto", Json::object()}}, tests = Json::object();
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    const char* key = MeasureKey(kMeasures[i]);
    rows["man"][key] = SummaryToJson(t.man[i]);
    rows["auto"][key] = SummaryToJson(t.automatic[i]);
    tests[key] = ComparisonToJson(t.tests[i]);
  }
  return Json{{"rows", rows},
              {"dropped_fraction", t.dropped.dropped_fraction()},
              {"dropped", DropCountsToJson(t.dropped)},
              {"tests", tests},
              {"frames", t.frames}};
}

Json ThresholdsToJson(const ThresholdsResult& t) {
  Json stats = Json::object();
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    Json j = SummaryToJson(t.statistics[i]);
    j["histogram"] = HistogramToJson(t.histograms[i]);
    stats[MeasureKey(kMeasures[i])] = j;
  }
  Json human = Json::array();
  for (const ThresholdsSource::File& f : t.source.human)
    human.push_back({{"file", f.file}, {"content_hash", f.content_hash}});
  Json source = {{"human", human}};
  if (!t.source.config.empty()) source["config"] = t.source.config;
  const Thresholds& v = t.values;
  return Json{{"don_max_deg", v.don_max_deg}, {"dong_max_deg", v.dong_max_deg},
              {"kmin_min", v.kmin_min},       {"kmax_max", v.kmax_max},
              {"source", source},             {"statistics", stats}};
}

namespace {

void CheckTool(const JsonReader& r, const std::string& expected) {
  if (r.String("tool", "") != expected)
    r["tool"].Fail("expected \"" + expected + "\" (is this the right file?)");
}

void AddPatch(const JsonReader& p, bool need_don, MeasureSamples* s) {
  (*s)[Measure::kKmin].push_back(p["kmin"].Number());
  (*s)[Measure::kKmax].push_back(p["kmax"].Number());
  (*s)[Measure::kDong].push_back(p["dong_deg"].Number());
  if (need_don || p.Has("don_deg")) (*s)[Measure::kDon].push_back(p["don_deg"].Number());
}

}  // namespace

MeasureSamples HumanSamples(const Json& human, const std::string& file) {
  const JsonReader r(human, file);
  CheckTool(r, "trailpatch human");
  MeasureSamples s;
  const JsonReader patches = r["patches"];
  for (size_t i = 0; i < patches.Size(); ++i) {
    const JsonReader p = patches.At(i);
    // A footstep without a DoN (no normal at its pixel) still has its curvature and DoNG.
    AddPatch(p, false, &s);
  }
  return s;
}

MeasureSamples AutoSamples(const Json& automatic, const std::string& file, DropCounts* drops) {
  const JsonReader r(automatic, file);
  CheckTool(r, "trailpatch auto");
  MeasureSamples s;
  DropCounts d;
  const JsonReader frames = r["frames"];
  for (size_t f = 0; f < frames.Size(); ++f) {
    const JsonReader fr = frames.At(f);
    if (!fr["processed"].Bool()) continue;
    const JsonReader patches = fr["patches"];
    for (size_t i = 0; i < patches.Size(); ++i) {
      const JsonReader p = patches.At(i);
      const std::string status = p["status"].String();
      if (status == "valid") {
        ++d.valid;
        AddPatch(p, true, &s);
      } else if (status == "rejected_curvature") {
        ++d.rejected_curvature;
      } else if (status == "rejected_residual") {
        ++d.rejected_residual;
      } else if (status == "rejected_coverage") {
        ++d.rejected_coverage;
      } else if (status == "fit_failed") {
        ++d.fit_failed;
      } else {
        p["status"].Fail("unknown status '" + status + "'");
      }
    }
  }
  if (drops) *drops = d;
  return s;
}

size_t ProcessedFrames(const Json& automatic) {
  size_t n = 0;
  for (const auto& f : automatic.at("frames")) n += f.value("processed", false);
  return n;
}

long long ChooseSceneFrame(const std::vector<SceneFrame>& frames, long long wanted) {
  long long best = -1;
  int best_valid = -1;
  for (const SceneFrame& f : frames) {
    if ((wanted < 0 && f.valid > best_valid) || f.frame == wanted) {
      best = f.frame;
      best_valid = f.valid;
    }
  }
  return best;
}

namespace {

Patch PatchFromFields(const JsonReader& p) {
  Patch patch;
  const auto k = p["k"].Numbers(2), r = p["r"].Numbers(3), c = p["center"].Numbers(3),
             d = p["d"].Numbers(2);
  patch.k = {k[0], k[1]};
  patch.r = {r[0], r[1], r[2]};
  patch.c = {c[0], c[1], c[2]};
  patch.d = {d[0], d[1]};
  if (!ParseSurfaceType(p["surface"].String(), &patch.surface)) p["surface"].Fail("unknown surface type");
  if (!ParseBoundaryType(p["boundary"].String(), &patch.boundary)) p["boundary"].Fail("unknown boundary type");
  return patch;
}

}  // namespace

ReportInput ReportInputFromJsonFile(const std::string& path, const std::string& tool) {
  auto json = std::make_shared<const Json>(ReadJsonFile(path));
  const Json& j = *json;
  ReportInput in;
  in.path = path;
  const JsonReader r(j, path);
  CheckTool(r, tool);
  const bool automatic = tool == "trailpatch auto";
  if (j.contains("input") && j["input"].is_object()) {
    in.recording = j["input"].value("recording", "");
    in.format = j["input"].value("format", "");
    in.recording_hash = j["input"].value("content_hash", "");
  }
  in.options = j.value("options", Json::object());
  if (!automatic) {
    in.samples = HumanSamples(j, path);
    return in;
  }
  in.thresholds = j.value("thresholds", Json(nullptr));
  in.samples = AutoSamples(j, path, &in.drops);
  in.processed_frames = ProcessedFrames(j);
  const JsonReader frames = r["frames"];
  std::map<long long, size_t> index;
  for (size_t i = 0; i < frames.Size(); ++i) {
    const JsonReader f = frames.At(i);
    if (!f["processed"].Bool()) continue;
    const long long frame = f["frame"].Integer();
    in.frames.push_back({frame, f["seeds"]["valid"].json().get<int>()});
    index[frame] = i;
  }
  in.frame_patches = [json, index, path](long long frame) {
    std::vector<InputPatch> out;
    const auto it = index.find(frame);
    if (it == index.end()) return out;
    const JsonReader patches = JsonReader(*json, path)["frames"].At(it->second)["patches"];
    for (size_t i = 0; i < patches.Size(); ++i) {
      const JsonReader p = patches.At(i);
      const std::string status = p["status"].String();
      if (status == "fit_failed") continue;
      FitStatus verdict = FitStatus::kTooFewPoints;  // Grey, should another verdict appear.
      ParseVerdict(status, &verdict);
      out.push_back({PatchFromFields(p), verdict, status});
    }
    return out;
  };
  return in;
}

}  // namespace trailpatch
