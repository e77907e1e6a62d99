#include "trailpatch/study/report.h"

#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "trailpatch/io/study_json.h"
#include "trailpatch/patch/patch.h"
#include "trailpatch/report/figures.h"
#include "trailpatch/report/scene.h"
#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/measures/measures.h"
#include "trailpatch/measures/table1.h"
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

// The 3D picture: the chosen frame's cloud with its fitted patches coloured by status.
SceneResult RenderScene(const ReportInput& a, const std::string& out_dir, const ReportOptions& o) {
  const long long best = ChooseSceneFrame(a.frames, o.scene_frame);
  SceneResult scene;
  if (best < 0) {
    scene.why = "no processed frame to draw";
    return scene;
  }
  RecordingOptions ro;
  ro.format = a.format;
  const auto rec = OpenRecording(a.recording, ro);
  const Frame frame = rec->Read(static_cast<size_t>(best));
  PatchSceneSpec spec;
  spec.cloud = BackProject(frame.depth_m, frame.intrinsics);
  spec.rgb = frame.rgb;
  spec.up_in_cam = -frame.gravity_in_cam;
  spec.title = std::filesystem::path(rec->path()).filename().string() + "  frame " + std::to_string(best);
  spec.stride = 2;
  for (const InputPatch& p : a.frame_patches(best)) {
    spec.patches.push_back({p.patch, p.verdict});
    scene.patches[p.status]++;
  }
  WritePatchScene(out_dir + "/scene.png", spec);
  scene.rendered = true;
  scene.file = "scene.png";
  scene.frame = best;
  return scene;
}

Json SceneToJson(const SceneResult& s) {
  if (!s.rendered) return Json{{"rendered", false}, {"why", s.why}};
  return Json{{"rendered", true}, {"file", s.file}, {"frame", s.frame}, {"patches", s.patches}};
}

// The measures of every input pooled, and what report.json records of each input.
struct Inputs {
  MeasureSamples man, aut;
  DropCounts drops;
  size_t frames = 0;  // Auto frames processed.
  Json json = {{"human", Json::array()}, {"auto", Json::array()}};
};

Inputs ReadInputs(const std::vector<ReportInput>& human, const std::vector<ReportInput>& automatic) {
  Inputs in;
  for (const auto& h : human) {
    in.man.Append(h.samples);
    in.json["human"].push_back({{"file", h.path},
                                {"content_hash", FileContentHash(h.path)},
                                {"recording_hash", h.recording_hash},
                                {"options", h.options}});
  }
  for (const auto& a : automatic) {
    in.aut.Append(a.samples);
    in.drops.Add(a.drops);
    in.frames += a.processed_frames;
    in.json["auto"].push_back({{"file", a.path},
                               {"content_hash", FileContentHash(a.path)},
                               {"recording_hash", a.recording_hash},
                               {"options", a.options},
                               {"thresholds", a.thresholds}});
  }
  return in;
}

// Fig. 6: one PNG per measure and the 2x2 grid; returns report.json's "figures".
Json WriteFigures(const MeasureSamples& man, const MeasureSamples& aut, const std::string& out_dir) {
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
  return figures;
}

// kOn without a display fails in RenderPatchScene with the reason: asked for, never skipped.
SceneResult Scene(const ReportInput& automatic, const std::string& out_dir, const ReportOptions& o) {
  SceneResult scene;
  std::string no_display;
  if (o.scene == SceneMode::kOff) {
    scene.why = "disabled (--scene off)";
  } else if (o.scene == SceneMode::kAuto && !SceneRenderingAvailable(&no_display)) {
    scene.why = no_display;
  } else {
    scene = RenderScene(automatic, out_dir, o);
  }
  return scene;
}

Json ReportJson(const ReportOptions& o, const Inputs& in, const Json& table, const Json& figures,
                const SceneResult& scene) {
  return Json{{"tool", "trailpatch report"},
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
              {"inputs", in.json},
              {"table1", "table1.json"},
              {"dropped", table["dropped"]},
              {"tests", table["tests"]},
              {"figures", figures},
              {"scene", SceneToJson(scene)}};
}

// index.html's number formats: the stream manipulators are printf's %.Nf and %.Ng.
std::string F(double v, int decimals) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(decimals) << v;
  return o.str();
}
std::string G(double v, int digits) {
  std::ostringstream o;
  o << std::setprecision(digits) << v;
  return o.str();
}

// One <tr> of plain cells (`left` for the last one: text, not a number).
std::string Row(const std::vector<std::string>& cells, bool left_last = false) {
  std::string row = "<tr>";
  for (size_t i = 0; i < cells.size(); ++i)
    row += (left_last && i + 1 == cells.size() ? "<td style=\"text-align:left\">" : "<td>") +
           cells[i] + "</td>";
  return row + "</tr>\n";
}

std::string HtmlTable1(const Table1& table) {
  std::string html =
      "<h2>Table I</h2>\n<table><tr><th>measure</th><th>row</th><th>n</th><th>min</th><th>max</th>"
      "<th>med</th><th>avg</th><th>std</th></tr>\n";
  for (size_t i = 0; i < kMeasures.size(); ++i)
    for (const char* row : {"man", "auto"}) {
      const Summary& s = std::string(row) == "man" ? table.man[i] : table.automatic[i];
      html += Row({std::string(MeasureLabel(kMeasures[i])) + " (" + MeasureUnit(kMeasures[i]) + ")",
                   row, std::to_string(s.n), F(s.min, 2), F(s.max, 2), F(s.median, 2),
                   F(s.mean, 2), F(s.std, 2)});
    }
  return html + "</table>\n";
}

std::string HtmlTests(const Table1& table) {
  std::string html =
      "<h2>Are they comparable?</h2>\n<table><tr><th>measure</th><th>KS D</th><th>KS p</th>"
      "<th>Wasserstein</th><th>effect</th><th>median man, 95% CI</th><th>median auto, 95% CI</th>"
      "<th>verdict</th></tr>\n";
  for (size_t i = 0; i < kMeasures.size(); ++i) {
    const Comparison& c = table.tests[i];
    html += Row({MeasureLabel(kMeasures[i]), F(c.ks.statistic, 3), G(c.ks.p_value, 3),
                 F(c.wasserstein, 3), F(c.effect_size, 2),
                 "[" + F(c.median_ci_a.lo, 2) + ", " + F(c.median_ci_a.hi, 2) + "]",
                 "[" + F(c.median_ci_b.lo, 2) + ", " + F(c.median_ci_b.hi, 2) + "]", Html(c.verdict)},
                true);
  }
  return html + "</table>\n<p>Effect = Wasserstein distance / pooled standard deviation. The KS test "
                "rejects tiny differences with tens of thousands of patches; read the effect size too.</p>\n";
}

std::string HtmlInputs(const Json& inputs) {
  std::ostringstream html;
  html << "<h2>Inputs</h2>\n<ul>\n";
  for (const char* kind : {"human", "auto"})
    for (const auto& in : inputs[kind])
      html << "<li>" << kind << ": <code>" << Html(in["file"].get<std::string>()) << "</code> "
           << in["content_hash"].get<std::string>().substr(0, 23) << "&hellip; (recording "
           << in["recording_hash"].get<std::string>().substr(0, 23) << "&hellip;)</li>\n";
  html << "</ul>\n";
  return html.str();
}

// index.html: everything of report.json on one page.
std::string IndexHtml(const ReportOptions& o, const Inputs& in, const Table1& table,
                      const SceneResult& scene) {
  std::ostringstream html;
  html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>trailpatch report</title>\n"
          "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:"
          "collapse}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}img{max-width:100%}"
          "code{background:#eee}</style></head><body>\n"
       << "<h1>Human-selected vs automatic patches</h1>\n<p>" << in.man[Measure::kKmin].size()
       << " human patches; " << in.aut[Measure::kKmin].size() << " automatic patches on " << in.frames
       << " frames. trailpatch " << Html(o.version) << ", bootstrap seed " << o.seed << ".</p>\n";
  html << HtmlTable1(table);
  html << "<p>Dropped by the validation checks: <b>" << F(100.0 * in.drops.dropped_fraction(), 2)
       << "%</b> of " << in.drops.validated() << " fitted patches (curvature "
       << in.drops.rejected_curvature << ", residual " << in.drops.rejected_residual << ", coverage "
       << in.drops.rejected_coverage << "; the paper: 1.4%).</p>\n";
  html << HtmlTests(table);
  html << "<h2>Fig. 6</h2>\n<img src=\"fig6.png\" alt=\"histograms\">\n";
  if (scene.rendered)
    html << "<h2>Frame " << scene.frame
         << " with its patches</h2>\n<p>valid red, rejected: curvature yellow, residual purple, "
            "coverage green.</p>\n<img src=\"scene.png\" alt=\"3D scene\">\n";
  else
    html << "<p>3D picture not rendered: " << Html(scene.why) << "</p>\n";
  html << HtmlInputs(in.json);
  html << "<p>Files: <a href=\"table1.md\">table1.md</a>, <a href=\"table1.csv\">table1.csv</a>, "
          "<a href=\"table1.json\">table1.json</a>, <a href=\"report.json\">report.json</a> (resolved "
          "options of every input).</p>\n</body></html>\n";
  return html.str();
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

ReportResult WriteReport(const std::vector<ReportInput>& human,
                         const std::vector<ReportInput>& automatic, const std::string& out_dir,
                         const ReportOptions& o) {
  if (human.empty() || automatic.empty()) throw Error("report: needs at least one human and one auto file");
  ThrowIfInvalid(o, "report options");
  MakeDirectories(out_dir);
  const Inputs in = ReadInputs(human, automatic);
  Table1 table = BuildTable1(in.man, in.aut, in.drops, o.seed);
  table.frames = in.frames;
  const Json table_json = Table1ToJson(table);
  WriteJsonFile(out_dir + "/table1.json", table_json);
  WriteFileAtomic(out_dir + "/table1.md", Table1Markdown(table));
  WriteFileAtomic(out_dir + "/table1.csv", Table1Csv(table));
  const Json figures = WriteFigures(in.man, in.aut, out_dir);
  ReportResult result;
  result.scene = Scene(automatic.front(), out_dir, o);
  WriteJsonFile(out_dir + "/report.json", ReportJson(o, in, table_json, figures, result.scene));
  WriteFileAtomic(out_dir + "/index.html", IndexHtml(o, in, table, result.scene));
  result.human_patches = in.man[Measure::kKmin].size();
  result.auto_patches = in.aut[Measure::kKmin].size();
  result.frames = in.frames;
  result.dropped = in.drops;
  return result;
}

}  // namespace trailpatch
