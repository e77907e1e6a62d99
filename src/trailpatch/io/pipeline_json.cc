#include "trailpatch/io/pipeline_json.h"

#include <cstdio>
#include <cstring>

#include "trailpatch/patch/patch.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json Vec(const Eigen::Vector2d& v) { return Json::array({v.x(), v.y()}); }

// The four stage medians as P.timings.json writes them (no warmup flag).
Json MediansToJson(const StageTimings& t) {
  return Json{{"stage1", t.stage1_ms}, {"stage2_3", t.stage2_3_ms}, {"stage4", t.stage4_ms},
              {"total", t.total_ms}};
}

Json SummaryToJson(const AutoRunSummary& s) {
  return Json{{"frames_requested", s.frames_requested},
              {"frames_processed", s.frames_processed},
              {"frames_without_gravity", s.frames_without_gravity},
              {"bad_frames", s.bad_frames},
              {"patches_fitted", s.patches_fitted()},
              {"valid", s.valid},
              {"rejected_curvature", s.rejected_curvature},
              {"rejected_residual", s.rejected_residual},
              {"rejected_coverage", s.rejected_coverage},
              {"fit_failed", s.fit_failed},
              {"dropped_fraction", s.dropped_fraction()}};
}

}  // namespace

void AddPatchFitFields(const PatchFit& fit, Json* j) {
  if (!FitHasPatch(fit.status)) return;
  const Patch& patch = fit.patch;
  (*j)["kmin"] = patch.kmin();
  (*j)["kmax"] = patch.kmax();
  (*j)["k"] = Vec(patch.k);
  (*j)["r"] = Vec(patch.r);
  (*j)["center"] = Vec(patch.c);
  (*j)["normal"] = Vec(patch.Normal());
  (*j)["d"] = Vec(patch.d);
  (*j)["surface"] = SurfaceTypeName(patch.surface);
  (*j)["boundary"] = BoundaryTypeName(patch.boundary);
  (*j)["residual_rms_m"] = fit.residual_rms_m;
  (*j)["coverage"] = fit.coverage;
}

Json AutoPatchToJson(const AutoPatch& p) {
  Json j = {{"frame", p.frame},
            {"pixel", {p.pixel.x(), p.pixel.y()}},
            {"status", VerdictName(p.fit.status)},
            {"fit_status", FitStatusName(p.fit.status)},
            {"don_deg", p.seed_don_deg},
            {"dong_deg", p.seed_dong_deg},
            {"neighbourhood_points", p.neighbourhood_points},
            {"iterations", p.fit.iterations}};
  if (FitHasPatch(p.fit.status)) j["patch_dong_deg"] = p.patch_dong_deg;
  AddPatchFitFields(p.fit, &j);
  return j;
}

Json TimingsToJson(const StageTimings& t) {
  Json j = MediansToJson(t);
  j["warmup"] = t.warmup;
  return j;
}

Json SeedCountsToJson(const FrameResult& r) {
  const StatusCounts c = r.Counts();
  return Json{{"valid_points_D", r.counts.valid_points},
              {"in_roi", r.counts.roi_seeds},
              {"removed_no_normal", r.counts.no_normal},
              {"removed_don", r.counts.removed_don},
              {"removed_dong", r.counts.removed_dong},
              {"salient", r.counts.kept},
              {"removed_subsample", r.subsampled_out},
              {"removed_no_neighbourhood", r.no_neighbourhood},
              {"fitted", r.patches.size()},
              {"valid", c.valid},
              {"rejected_curvature", c.rejected_curvature},
              {"rejected_residual", c.rejected_residual},
              {"rejected_coverage", c.rejected_coverage},
              {"fit_failed", c.fit_failed}};
}

Json FrameResultToJson(const FrameResult& r) {
  Json j = {{"frame", r.frame},
            {"timestamp_s", r.timestamp_s},
            {"processed", r.processed},
            {"gravity_source", ToString(r.gravity_source)}};
  if (!r.processed) {
    j["skip_reason"] = r.skip_reason;
    return j;
  }
  j["gravity"] = Vec(r.gravity_in_cam);
  j["fixation_point"] = Vec(r.fixation_point);
  j["seeds"] = SeedCountsToJson(r);
  Json patches = Json::array();
  for (const auto& p : r.patches) patches.push_back(AutoPatchToJson(p));
  j["patches"] = std::move(patches);
  return j;
}

Json AutoRunToJson(const AutoRun& run) {
  Json bad = Json::array(), frames = Json::array();
  for (const BadFrame& b : run.bad_frames) bad.push_back({{"frame", b.frame}, {"error", b.error}});
  for (const FrameResult& r : run.frames) frames.push_back(FrameResultToJson(r));
  return Json{{"tool", "trailpatch auto"},
              {"version", run.version},
              {"input",
               {{"recording", run.input.recording},
                {"format", run.input.format},
                {"content_hash", run.input.content_hash},
                {"frames_in_recording", run.input.frames_in_recording}}},
              {"options", run.options.ToJson()},
              {"thresholds", run.thresholds ? run.thresholds->ToJson() : Json(nullptr)},
              {"summary", SummaryToJson(run.summary)},
              {"bad_frames", bad},
              {"frames", frames}};
}

Json AutoRunTimingsToJson(const AutoRun& run) {
  const AutoRunTimings& t = run.timings;
  Json frames = Json::array();
  for (const auto& [frame, timings] : t.frames) {
    Json tj = TimingsToJson(timings);
    tj["frame"] = frame;
    frames.push_back(tj);
  }
  return Json{{"tool", "trailpatch auto"},
              {"threads", t.threads},
              {"wall_s", t.wall_s},
              {"median_ms", MediansToJson(t.median_ms)},
              {"median_frames", t.median_frames},
              {"median_over", t.median_over},
              {"warmup_frames", t.warmup_frames},
              {"warmup_median_ms", t.warmup_median_ms ? MediansToJson(*t.warmup_median_ms) : Json(nullptr)},
              {"valid_patches_per_s", t.valid_patches_per_s},
              {"frames", frames}};
}

std::string TimingsPathFor(const std::string& path) {
  return (EndsWith(path, ".json") ? path.substr(0, path.size() - 5) : path) + ".timings.json";
}

void WriteAutoRun(const AutoRun& run, const std::string& path, const std::string& timings_path) {
  WriteJsonFile(path, AutoRunToJson(run));
  WriteJsonFile(timings_path.empty() ? TimingsPathFor(path) : timings_path, AutoRunTimingsToJson(run));
}

namespace {

// A value dumped at nesting depth `indent / 2`: its inner lines shifted right (JSON strings hold
// no raw newline, so every newline is the dump's own).
std::string Indented(const std::string& dump, const std::string& indent) {
  std::string out = indent;
  out.reserve(dump.size() + dump.size() / 8);
  for (char c : dump) {
    out += c;
    if (c == '\n') out += indent;
  }
  return out;
}

constexpr const char* kEmptyFrames = "\n  \"frames\": []";

}  // namespace

AutoJsonWriter::AutoJsonWriter(std::string path, std::string timings_path)
    : path_(std::move(path)),
      timings_path_(timings_path.empty() ? TimingsPathFor(path_) : std::move(timings_path)),
      spool_path_(path_ + ".frames.partial") {}

AutoJsonWriter::~AutoJsonWriter() {
  if (spool_.is_open()) spool_.close();
  std::remove(spool_path_.c_str());
}

void AutoJsonWriter::Begin(const AutoRun&) {
  spool_.open(spool_path_, std::ios::binary | std::ios::trunc);
  if (!spool_) throw Error(spool_path_ + ": cannot write the frames being streamed");
  frames_ = 0;
}

void AutoJsonWriter::Frame(const FrameResult& frame) {
  if (frames_++ > 0) spool_ << ",\n";
  spool_ << Indented(FrameResultToJson(frame).dump(2), "    ");
  if (!spool_) throw Error(spool_path_ + ": write failed (disk full?)");
}

void AutoJsonWriter::End(const AutoRun& run) {
  spool_.close();
  if (!spool_) throw Error(spool_path_ + ": write failed (disk full?)");
  const std::string top = DumpJson(AutoRunToJson(run));  // run.frames is empty: "frames": [].
  const size_t at = top.find(kEmptyFrames);
  if (at == std::string::npos) throw Error(path_ + ": internal error: no frames key to fill");
  WriteFileAtomicWith(path_, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(top.data(), static_cast<std::streamsize>(at));
    out << "\n  \"frames\": ";
    if (frames_ == 0) {
      out << "[]";
    } else {
      out << "[\n";
      std::ifstream in(spool_path_, std::ios::binary);
      out << in.rdbuf();
      out << "\n  ]";
    }
    const size_t rest = at + std::strlen(kEmptyFrames);
    out.write(top.data() + rest, static_cast<std::streamsize>(top.size() - rest));
    return static_cast<bool>(out);
  });
  std::remove(spool_path_.c_str());
  WriteJsonFile(timings_path_, AutoRunTimingsToJson(run));
}

}  // namespace trailpatch
