#include "trailpatch/study/report_input.h"

#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/table/auto_table.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

// What the report measures of an auto frame: its valid patches (DoN and DoNG at the seed, the
// patch's curvatures: P.json's don_deg, dong_deg, kmin, kmax) and every verdict.
void AddFrame(const FrameResult& r, ReportInput* in) {
  if (!r.processed) return;
  ++in->processed_frames;
  const StatusCounts c = r.Counts();
  in->frames.push_back({static_cast<long long>(r.frame), static_cast<int>(c.valid)});
  for (const AutoPatch& p : r.patches) {
    in->drops.Add(p.fit.status);
    if (p.fit.status != FitStatus::kOk) continue;
    in->samples[Measure::kDon].push_back(p.seed_don_deg);
    in->samples[Measure::kDong].push_back(p.seed_dong_deg);
    in->samples[Measure::kKmin].push_back(p.fit.patch.kmin());
    in->samples[Measure::kKmax].push_back(p.fit.patch.kmax());
  }
}

std::vector<InputPatch> ScenePatches(const FrameResult& r) {
  std::vector<InputPatch> out;
  for (const AutoPatch& p : r.patches) {
    if (!FitHasPatch(p.fit.status)) continue;
    out.push_back({p.fit.patch, p.fit.status, VerdictName(p.fit.status)});
  }
  return out;
}

void SetIdentity(const AutoRun& run, const std::string& path, ReportInput* in) {
  in->path = path;
  in->recording = run.input.recording;
  in->format = run.input.format;
  in->recording_hash = run.input.content_hash;
  in->options = run.options.ToJson();
  in->thresholds = run.thresholds ? run.thresholds->ToJson() : Json(nullptr);
}

ReportInput FromTable(const std::string& path) {
  ReportInput in;
  const AutoTable t = ReadAutoTable(path, [&](const FrameResult& r) { AddFrame(r, &in); });
  SetIdentity(t.run, path, &in);
  in.frame_patches = [path](long long frame) {
    const auto r = ReadAutoTableFrame(path, static_cast<size_t>(frame));
    return r ? ScenePatches(*r) : std::vector<InputPatch>();
  };
  return in;
}

}  // namespace

ReportInput ReadReportInput(const std::string& path, const std::string& tool) {
  if (!IsTableFile(path)) return ReportInputFromJsonFile(path, tool);
  if (tool != "trailpatch auto")
    ThrowError(path, "expected the output of " + tool + ", got a trailpatch auto table");
  return FromTable(path);
}

AutoReportCollector::AutoReportCollector(std::string path, long long scene_frame)
    : scene_frame_(scene_frame), kept_(std::make_shared<std::vector<InputPatch>>()) {
  in_.path = std::move(path);
}

void AutoReportCollector::Begin(const AutoRun& run) { SetIdentity(run, in_.path, &in_); }

void AutoReportCollector::Frame(const FrameResult& r) {
  AddFrame(r, &in_);
  if (!r.processed) return;
  // ChooseSceneFrame's rule, as the frames arrive.
  const int valid = in_.frames.back().valid;
  const long long frame = static_cast<long long>(r.frame);
  if ((scene_frame_ < 0 && valid > kept_valid_) || frame == scene_frame_) {
    kept_frame_ = frame;
    kept_valid_ = valid;
    *kept_ = ScenePatches(r);
  }
}

ReportInput AutoReportCollector::Take() {
  const long long kept = kept_frame_;
  auto patches = kept_;
  in_.frame_patches = [kept, patches](long long frame) {
    return frame == kept ? *patches : std::vector<InputPatch>();
  };
  return std::move(in_);
}

}  // namespace trailpatch
