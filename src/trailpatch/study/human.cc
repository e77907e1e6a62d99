#include "trailpatch/study/human.h"

#include <filesystem>
#include <limits>
#include <map>

#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/parallel.h"

namespace trailpatch {

FootstepPatchOptions FootstepOptionsFrom(const PipelineOptions& p) {
  FootstepPatchOptions o;
  o.preprocess = p.preprocess;
  o.neighbourhood = p.neighbourhood;
  o.neighbourhood.seed = p.seed;
  o.patch_cloud = p.patch_cloud;
  o.patch_smoothing_px = p.patch_smoothing_px;
  o.fit = p.fit;
  o.validation = p.validation;
  o.saliency = p.saliency;
  return o;
}

Json RunHuman(const Recording& rec, const AnnotationFile& ann, const std::string& ann_path,
              const HumanRunOptions& options) {
  const FootstepPatchOptions fo = FootstepOptionsFrom(options.pipeline);
  std::string why;
  if (!fo.Check(&why)) throw Error("human patch options: " + why);
  // Frames in parallel, each decoded and preprocessed once for all its footsteps.
  std::map<long long, std::vector<size_t>> by_frame;
  for (size_t i = 0; i < ann.footsteps.size(); ++i) by_frame[ann.footsteps[i].frame].push_back(i);
  std::vector<long long> frames;
  for (const auto& [f, _] : by_frame) frames.push_back(f);
  std::vector<Json> patch_json(ann.footsteps.size());
  std::vector<std::string> failure(ann.footsteps.size());
  ParallelFor(frames.size(), options.threads, [&](size_t k) {
    const long long frame = frames[k];
    const std::vector<size_t>& steps = by_frame.at(frame);
    if (frame < 0 || static_cast<size_t>(frame) >= rec.size()) {
      for (size_t i : steps) failure[i] = "frame " + std::to_string(frame) + " is not in the recording";
      return;
    }
    const FrameReadResult fr = rec.TryRead(static_cast<size_t>(frame));
    if (!fr.ok) {
      for (size_t i : steps) failure[i] = "frame cannot be read: " + fr.error;
      return;
    }
    if (!fr.frame.has_gravity()) {
      for (size_t i : steps) failure[i] = "frame has no gravity: " + fr.frame.gravity_note;
      return;
    }
    // PrepareFrame's work into per-thread buffers reused frame after frame (as pipeline.cc's
    // ProcessFrame does): fresh multi-megabyte images cost more in page faults and zeroing than
    // the fits. Every field is rebuilt for each frame, so results do not depend on what ran before.
    thread_local PreparedFrame prepared;
    PrepareFrame(fr.frame, fo, &prepared);
    for (size_t i : steps) {
      const Footstep& s = ann.footsteps[i];
      const FootstepPatch fp = FitFootstepPatch(prepared, s.pixel, static_cast<uint64_t>(s.id), fo);
      const AutoPatchStatus status = AutoStatusFromFit(fp.fit.status);
      if (status == AutoPatchStatus::kFitFailed || !fp.has_patch_dong) {
        failure[i] = std::string(FitStatusName(fp.fit.status)) + (fp.note.empty() ? "" : ": " + fp.note);
        continue;
      }
      Json j = {{"footstep_id", s.id},
                {"frame", s.frame},
                {"pixel", {s.pixel.x(), s.pixel.y()}},
                {"subject", s.subject},
                {"trail", s.trail},
                {"pass", s.pass},
                {"foot", FootName(s.foot)},
                {"status", ToString(status)},
                {"fit_status", FitStatusName(fp.fit.status)},
                {"dong_deg", fp.patch_dong_deg},
                {"neighbourhood_points", fp.neighbourhood_points},
                {"iterations", fp.fit.iterations}};
      if (fp.has_don) j["don_deg"] = fp.don_deg;
      AddPatchFitFields(fp.fit, &j);
      patch_json[i] = std::move(j);
    }
  });
  Json patches = Json::array(), failed = Json::array();
  size_t by_status[5] = {0, 0, 0, 0, 0}, without_don = 0;
  for (size_t i = 0; i < ann.footsteps.size(); ++i) {
    const Footstep& s = ann.footsteps[i];
    if (!failure[i].empty()) {
      failed.push_back({{"footstep_id", s.id}, {"frame", s.frame}, {"reason", failure[i]}});
      continue;
    }
    const std::string st = patch_json[i]["status"];
    for (int k = 0; k < 5; ++k)
      if (st == ToString(static_cast<AutoPatchStatus>(k))) by_status[k]++;
    without_don += !patch_json[i].contains("don_deg");
    patches.push_back(std::move(patch_json[i]));
  }
  namespace fs = std::filesystem;
  return Json{{"tool", "trailpatch human"},
              {"version", options.version},
              {"input",
               {{"recording", fs::absolute(rec.path()).lexically_normal().string()},
                {"format", rec.format()},
                {"content_hash", RecordingContentHash(rec)},
                {"annotations", fs::absolute(ann_path).lexically_normal().string()},
                {"annotations_hash", FileContentHash(ann_path)}}},
              {"options", options.pipeline.ToJson()},
              {"summary",
               {{"footsteps", ann.footsteps.size()},
                {"fitted", patches.size()},
                {"valid", by_status[0]},
                {"rejected_curvature", by_status[1]},
                {"rejected_residual", by_status[2]},
                {"rejected_coverage", by_status[3]},
                {"without_don", without_don},
                {"failed", failed.size()}}},
              {"patches", patches},
              {"failed", failed}};
}

}  // namespace trailpatch
