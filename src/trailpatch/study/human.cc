#include "trailpatch/study/human.h"

#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/parallel.h"

namespace trailpatch {

namespace {

// The footsteps on one frame: each fitted into patches[i], or why not into failure[i].
void FitFrameFootsteps(const Recording& rec, const AnnotationFile& ann, long long frame,
                       const std::vector<size_t>& steps, const FootstepPatchOptions& fo,
                       std::vector<std::optional<HumanPatch>>* patches,
                       std::vector<std::string>* failure) {
  if (frame < 0 || static_cast<size_t>(frame) >= rec.size()) {
    for (size_t i : steps) (*failure)[i] = "frame " + std::to_string(frame) + " is not in the recording";
    return;
  }
  const FrameReadResult fr = rec.TryRead(static_cast<size_t>(frame));
  if (!fr.ok) {
    for (size_t i : steps) (*failure)[i] = "frame cannot be read: " + fr.error;
    return;
  }
  if (!fr.frame.has_gravity()) {
    for (size_t i : steps) (*failure)[i] = "frame has no gravity: " + fr.frame.gravity_note;
    return;
  }
  // PrepareFrame's work into per-thread buffers reused frame after frame (as pipeline.cc's
  // ProcessFrame does): fresh multi-megabyte images cost more in page faults and zeroing than
  // the fits. Every field is rebuilt for each frame, so results do not depend on what ran before.
  thread_local PreparedFrame prepared;
  PrepareFrame(fr.frame, fo, &prepared);
  for (size_t i : steps) {
    const Footstep& s = ann.footsteps[i];
    FootstepPatch fp = FitFootstepPatch(prepared, s.pixel, static_cast<uint64_t>(s.id), fo);
    if (!FitHasPatch(fp.fit.status) || !fp.has_patch_dong) {
      (*failure)[i] = std::string(FitStatusName(fp.fit.status)) + (fp.note.empty() ? "" : ": " + fp.note);
      continue;
    }
    (*patches)[i] = HumanPatch{s, std::move(fp)};
  }
}

void Count(const HumanPatch& p, HumanRunSummary* s) {
  s->Add(p.patch.fit.status);  // A patch, never fit_failed (those are listed as failed).
  s->without_don += !p.patch.has_don;
}

Json HumanPatchToJson(const HumanPatch& p) {
  const Footstep& s = p.footstep;
  const FootstepPatch& fp = p.patch;
  Json j = {{"footstep_id", s.id},
            {"frame", s.frame},
            {"pixel", {s.pixel.x(), s.pixel.y()}},
            {"subject", s.subject},
            {"trail", s.trail},
            {"pass", s.pass},
            {"foot", FootName(s.foot)},
            {"status", VerdictName(fp.fit.status)},
            {"fit_status", FitStatusName(fp.fit.status)},
            {"dong_deg", fp.patch_dong_deg},
            {"neighbourhood_points", fp.neighbourhood_points},
            {"iterations", fp.fit.iterations}};
  if (fp.has_don) j["don_deg"] = fp.don_deg;
  AddPatchFitFields(fp.fit, &j);
  return j;
}

Json HumanRunToJson(const HumanRun& run) {
  Json patches = Json::array(), failed = Json::array();
  for (const HumanPatch& p : run.patches) patches.push_back(HumanPatchToJson(p));
  for (const HumanFailure& f : run.failed)
    failed.push_back({{"footstep_id", f.footstep_id}, {"frame", f.frame}, {"reason", f.reason}});
  const HumanRunSummary& s = run.summary;
  return Json{{"tool", "trailpatch human"},
              {"version", run.version},
              {"input",
               {{"recording", run.input.recording},
                {"format", run.input.format},
                {"content_hash", run.input.content_hash},
                {"annotations", run.input.annotations},
                {"annotations_hash", run.input.annotations_hash}}},
              {"options", run.options.ToJson()},
              {"summary",
               {{"footsteps", s.footsteps},
                {"fitted", s.fitted()},
                {"valid", s.valid},
                {"rejected_curvature", s.rejected_curvature},
                {"rejected_residual", s.rejected_residual},
                {"rejected_coverage", s.rejected_coverage},
                {"without_don", s.without_don},
                {"failed", s.failed}}},
              {"patches", patches},
              {"failed", failed}};
}

}  // namespace

HumanRun RunHuman(const Recording& rec, const AnnotationFile& ann, const std::string& ann_path,
                  const HumanRunOptions& options) {
  FootstepPatchOptions fo;
  fo.pipeline = options.pipeline;
  ThrowIfInvalid(fo, "human patch options");
  // Frames in parallel, each decoded and preprocessed once for all its footsteps.
  std::map<long long, std::vector<size_t>> by_frame;
  for (size_t i = 0; i < ann.footsteps.size(); ++i) by_frame[ann.footsteps[i].frame].push_back(i);
  std::vector<long long> frames;
  for (const auto& [f, _] : by_frame) frames.push_back(f);
  std::vector<std::optional<HumanPatch>> patches(ann.footsteps.size());
  std::vector<std::string> failure(ann.footsteps.size());
  ParallelFor(frames.size(), options.threads, [&](size_t k) {
    FitFrameFootsteps(rec, ann, frames[k], by_frame.at(frames[k]), fo, &patches, &failure);
  });
  namespace fs = std::filesystem;
  HumanRun run;
  run.version = options.version;
  run.input = {fs::absolute(rec.path()).lexically_normal().string(), rec.format(),
               RecordingContentHash(rec), fs::absolute(ann_path).lexically_normal().string(),
               FileContentHash(ann_path)};
  run.options = options.pipeline;
  run.summary.footsteps = ann.footsteps.size();
  for (size_t i = 0; i < ann.footsteps.size(); ++i) {
    const Footstep& s = ann.footsteps[i];
    if (!failure[i].empty()) {
      run.failed.push_back({s.id, s.frame, failure[i]});
      continue;
    }
    Count(*patches[i], &run.summary);
    run.patches.push_back(std::move(*patches[i]));
  }
  run.summary.failed = run.failed.size();
  return run;
}

void WriteHumanRun(const HumanRun& run, const std::string& path) {
  WriteJsonFile(path, HumanRunToJson(run));
}

}  // namespace trailpatch
