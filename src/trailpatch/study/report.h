// `trailpatch report`: Table I (md, csv, json), the dropped fraction by reason, Fig. 6 (PNG
// histograms), a 3D picture of a frame with its patches, the two-sample tests and index.html
// with all of it on one page. Records the inputs' content hashes, the resolved options and the
// program version. Deterministic for a seed (the PNGs too), so CI can compare runs.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "trailpatch/io/study_json.h"  // ReportInput: a parsed H.json / P.json.
#include "trailpatch/measures/measures.h"

namespace trailpatch {

enum class SceneMode { kAuto, kOn, kOff };  // kAuto: render when a display is available.
const char* SceneModeName(SceneMode m);  // "auto", "on", "off"
bool ParseSceneMode(const std::string& name, SceneMode* mode);  // False for any other name.

struct ReportOptions {
  uint64_t seed = 1;             // Bootstrap seed.
  std::string version = "unknown";
  SceneMode scene = SceneMode::kAuto;
  long long scene_frame = -1;    // Frame of the 3D picture; -1: the one with most valid patches.
  bool Check(std::string* why = nullptr) const;
};

// The 3D picture: drawn (file, frame, patches drawn by status) or why not.
struct SceneResult {
  bool rendered = false;
  std::string why;                    // When not rendered.
  std::string file;                   // "scene.png" when rendered.
  long long frame = -1;
  std::map<std::string, int> patches;  // Drawn patches by status name.
};

struct ReportResult {
  size_t human_patches = 0, auto_patches = 0;  // Measured patches (auto: valid ones).
  size_t frames = 0;                           // Auto frames processed.
  DropCounts dropped;
  SceneResult scene;
};

// Writes DIR/{table1.md, table1.csv, table1.json, report.json, fig6_*.png, fig6.png, scene.png,
// index.html}. Several human files may be pooled.
ReportResult WriteReport(const std::vector<ReportInput>& human, const std::vector<ReportInput>& automatic,
                 const std::string& out_dir, const ReportOptions& options);

}  // namespace trailpatch
