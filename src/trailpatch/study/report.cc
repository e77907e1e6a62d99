#include "trailpatch/study/report.h"

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "trailpatch/patch/patch.h"
#include "trailpatch/report/figures.h"
#include "trailpatch/report/scene.h"
#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/study/measures.h"
#include "trailpatch/study/table1.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"

namespace trailpatch {
namespace {

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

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

// The 3D picture: the chosen frame's cloud with its fitted patches coloured by status.
Json RenderScene(const ReportInput& a, const std::string& out_dir, const ReportOptions& o) {
  const JsonReader r(a.json, a.path);
  const JsonReader frames = r["frames"];
  long long best = -1;
  size_t best_index = 0;
  int best_valid = -1;
  for (size_t i = 0; i < frames.Size(); ++i) {
    const JsonReader f = frames.At(i);
    if (!f["processed"].Bool()) continue;
    const long long index = f["frame"].Integer();
    const int valid = f["seeds"]["valid"].json().get<int>();
    if ((o.scene_frame < 0 && valid > best_valid) || index == o.scene_frame) {
      best = index;
      best_index = i;
      best_valid = valid;
    }
  }
  if (best < 0) return Json{{"rendered", false}, {"why", "no processed frame to draw"}};
  RecordingOptions ro;
  ro.format = r["input"]["format"].String();
  const auto rec = OpenRecording(r["input"]["recording"].String(), ro);
  const Frame frame = rec->Read(static_cast<size_t>(best));
  PatchSceneSpec spec;
  spec.cloud = BackProject(frame.depth_m, frame.intrinsics);
  spec.rgb = frame.rgb;
  spec.up_in_cam = -frame.gravity_in_cam;
  spec.title = std::filesystem::path(rec->path()).filename().string() + "  frame " + std::to_string(best);
  spec.stride = 2;
  const JsonReader patches = frames.At(best_index)["patches"];
  std::map<std::string, int> counts;
  for (size_t i = 0; i < patches.Size(); ++i) {
    const JsonReader p = patches.At(i);
    const std::string status = p["status"].String();
    if (status == "fit_failed") continue;
    spec.patches.push_back({PatchFromFields(p), status});
    counts[status]++;
  }
  WritePatchScene(out_dir + "/scene.png", spec);
  return Json{{"rendered", true}, {"file", "scene.png"}, {"frame", best}, {"patches", counts}};
}

}  // namespace

const char* SceneModeName(SceneMode m) {
  switch (m) {
    case SceneMode::kAuto: return "auto";
    case SceneMode::kOn: return "on";
    case SceneMode::kOff: return "off";
  }
  return "";
}

bool ParseSceneMode(const std::string& name, SceneMode* mode) {
  for (SceneMode m : {SceneMode::kAuto, SceneMode::kOn, SceneMode::kOff}) {
    if (name != SceneModeName(m)) continue;
    *mode = m;
    return true;
  }
  return false;
}

bool ReportOptions::Check(std::string* why) const {
  if (scene_frame < -1) {
    if (why) *why = "scene_frame: expected -1 (the frame with most valid patches) or a frame index, got " +
                    std::to_string(scene_frame);
    return false;
  }
  return true;
}

Json WriteReport(const std::vector<ReportInput>& human, const std::vector<ReportInput>& automatic,
                 const std::string& out_dir, const ReportOptions& o) {
  if (human.empty() || automatic.empty()) throw Error("report: needs at least one human and one auto file");
  std::string why;
  if (!o.Check(&why)) throw Error("report options: " + why);
  MakeDirectories(out_dir);
  MeasureSamples man, aut;
  DropCounts drops;
  Json inputs = {{"human", Json::array()}, {"auto", Json::array()}};
  size_t frames = 0;
  for (const auto& h : human) {
    man.Append(HumanSamples(h.json, h.path));
    inputs["human"].push_back({{"file", h.path},
                               {"content_hash", FileContentHash(h.path)},
                               {"recording_hash", h.json["input"].value("content_hash", "")},
                               {"options", h.json.value("options", Json::object())}});
  }
  for (const auto& a : automatic) {
    DropCounts d;
    aut.Append(AutoSamples(a.json, a.path, &d));
    drops.Add(d);
    frames += ProcessedFrames(a.json);
    inputs["auto"].push_back({{"file", a.path},
                              {"content_hash", FileContentHash(a.path)},
                              {"recording_hash", a.json["input"].value("content_hash", "")},
                              {"options", a.json.value("options", Json::object())},
                              {"thresholds", a.json.value("thresholds", Json(nullptr))}});
  }
  Json table = BuildTable1(man, aut, drops, o.seed);
  table["frames"] = frames;
  WriteJsonFile(out_dir + "/table1.json", table);
  const std::string md = Table1Markdown(table);
  WriteFileAtomic(out_dir + "/table1.md", md);
  WriteFileAtomic(out_dir + "/table1.csv", Table1Csv(table));

  // Fig. 6: one PNG per measure and the 2x2 grid.
  std::vector<HistogramFigureSpec> specs;
  Json figures = Json::object();
  for (Measure m : kMeasures) {
    HistogramFigureSpec s;
    s.title = MeasureLabel(m);
    s.unit = MeasureUnit(m);
    s.man = man[m];
    s.automatic = aut[m];
    const std::string file = std::string("fig6_") + MeasureKey(m) + ".png";
    const HistogramFigureInfo info = WriteHistogramFigure(out_dir + "/" + file, s);
    figures[MeasureKey(m)] = {{"file", file},
                              {"lo", info.lo},
                              {"hi", info.hi},
                              {"bins", info.bins},
                              {"man_fraction", info.man_fraction},
                              {"auto_fraction", info.auto_fraction}};
    specs.push_back(std::move(s));
  }
  HistogramGridOptions grid;
  grid.title = "Human-selected (man) vs automatically fit (auto) patches";
  WriteHistogramGrid(out_dir + "/fig6.png", specs, grid);

  // kOn without a display fails in RenderPatchScene with the reason: asked for, never skipped.
  Json scene = {{"rendered", false}};
  std::string no_display;
  if (o.scene == SceneMode::kOff) {
    scene["why"] = "disabled (--scene off)";
  } else if (o.scene == SceneMode::kAuto && !SceneRenderingAvailable(&no_display)) {
    scene["why"] = no_display;
  } else {
    scene = RenderScene(automatic.front(), out_dir, o);
  }

  Json report = {{"tool", "trailpatch report"},
                 {"version", o.version},
                 {"seed", o.seed},
                 {"options",
                  {{"seed", o.seed},
                   {"scene", SceneModeName(o.scene)},
                   {"scene_frame", o.scene_frame},
                   {"verdict",
                    {{"ks_alpha", kVerdictAlpha},
                     {"close_effect_size", kVerdictCloseEffect},
                     {"bootstrap_resamples", kBootstrapResamples}}}}},
                 {"inputs", inputs},
                 {"table1", "table1.json"},
                 {"dropped", table["dropped"]},
                 {"tests", table["tests"]},
                 {"figures", figures},
                 {"scene", scene}};
  WriteJsonFile(out_dir + "/report.json", report);

  std::ostringstream html;
  html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>trailpatch report</title>\n"
          "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:"
          "collapse}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}img{max-width:100%}"
          "code{background:#eee}</style></head><body>\n"
       << "<h1>Human-selected vs automatic patches</h1>\n<p>" << man[Measure::kKmin].size()
       << " human patches; " << aut[Measure::kKmin].size() << " automatic patches on " << frames
       << " frames. trailpatch " << Html(o.version) << ", bootstrap seed " << o.seed << ".</p>\n";
  // Table I as HTML.
  html << "<h2>Table I</h2>\n<table><tr><th>measure</th><th>row</th><th>n</th><th>min</th><th>max</th>"
          "<th>med</th><th>avg</th><th>std</th></tr>\n";
  for (Measure m : kMeasures)
    for (const char* row : {"man", "auto"}) {
      const Json& s = table["rows"][row][MeasureKey(m)];
      char buf[256];
      std::snprintf(buf, sizeof(buf),
                    "<tr><td>%s (%s)</td><td>%s</td><td>%zu</td><td>%.2f</td><td>%.2f</td><td>%.2f</td>"
                    "<td>%.2f</td><td>%.2f</td></tr>\n",
                    MeasureLabel(m), MeasureUnit(m), row, s["n"].get<size_t>(), s["min"].get<double>(),
                    s["max"].get<double>(), s["med"].get<double>(), s["avg"].get<double>(),
                    s["std"].get<double>());
      html << buf;
    }
  html << "</table>\n";
  char dropped[256];
  std::snprintf(dropped, sizeof(dropped),
                "<p>Dropped by the validation checks: <b>%.2f%%</b> of %zu fitted patches "
                "(curvature %zu, residual %zu, coverage %zu; the paper: 1.4%%).</p>\n",
                100.0 * drops.dropped_fraction(), drops.fitted(), drops.rejected_curvature,
                drops.rejected_residual, drops.rejected_coverage);
  html << dropped;
  html << "<h2>Are they comparable?</h2>\n<table><tr><th>measure</th><th>KS D</th><th>KS p</th>"
          "<th>Wasserstein</th><th>effect</th><th>median man, 95% CI</th><th>median auto, 95% CI</th>"
          "<th>verdict</th></tr>\n";
  for (Measure m : kMeasures) {
    const Json& c = table["tests"][MeasureKey(m)];
    char buf[512];
    std::snprintf(buf, sizeof(buf),
                  "<tr><td>%s</td><td>%.3f</td><td>%.3g</td><td>%.3f</td><td>%.2f</td><td>[%.2f, %.2f]</td>"
                  "<td>[%.2f, %.2f]</td><td style=\"text-align:left\">%s</td></tr>\n",
                  MeasureLabel(m), c["ks_statistic"].get<double>(), c["ks_p_value"].get<double>(),
                  c["wasserstein"].get<double>(), c["effect_size"].get<double>(),
                  c["median_ci95_man"][0].get<double>(), c["median_ci95_man"][1].get<double>(),
                  c["median_ci95_auto"][0].get<double>(), c["median_ci95_auto"][1].get<double>(),
                  Html(c["verdict"].get<std::string>()).c_str());
    html << buf;
  }
  html << "</table>\n<p>Effect = Wasserstein distance / pooled standard deviation. The KS test "
          "rejects tiny differences with tens of thousands of patches; read the effect size too.</p>\n";
  html << "<h2>Fig. 6</h2>\n<img src=\"fig6.png\" alt=\"histograms\">\n";
  if (scene.value("rendered", false))
    html << "<h2>Frame " << scene["frame"].get<long long>()
         << " with its patches</h2>\n<p>valid red, rejected: curvature yellow, residual purple, "
            "coverage green.</p>\n<img src=\"scene.png\" alt=\"3D scene\">\n";
  else
    html << "<p>3D picture not rendered: " << Html(scene.value("why", std::string())) << "</p>\n";
  html << "<h2>Inputs</h2>\n<ul>\n";
  for (const char* kind : {"human", "auto"})
    for (const auto& in : inputs[kind])
      html << "<li>" << kind << ": <code>" << Html(in["file"].get<std::string>()) << "</code> "
           << in["content_hash"].get<std::string>().substr(0, 23) << "&hellip; (recording "
           << in["recording_hash"].get<std::string>().substr(0, 23) << "&hellip;)</li>\n";
  html << "</ul>\n<p>Files: <a href=\"table1.md\">table1.md</a>, <a href=\"table1.csv\">table1.csv</a>, "
          "<a href=\"table1.json\">table1.json</a>, <a href=\"report.json\">report.json</a> (resolved "
          "options of every input).</p>\n</body></html>\n";
  WriteFileAtomic(out_dir + "/index.html", html.str());
  return report;
}

}  // namespace trailpatch
