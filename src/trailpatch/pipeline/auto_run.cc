#include "trailpatch/pipeline/auto_run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "trailpatch/stats/statistics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/progress.h"

namespace trailpatch {

AutoRunResult RunAuto(const Recording& rec, const AutoRunOptions& o) {
  PipelineOptions options = o.pipeline;
  if (o.thresholds) o.thresholds->ApplyTo(&options);
  std::string why;
  if (!options.Check(&why)) throw Error("pipeline options: " + why);
  std::vector<size_t> frames = o.frames;
  if (frames.empty())
    for (size_t i = 0; i < rec.size(); ++i) frames.push_back(i);

  struct Slot {
    bool ok = false;
    std::string error;
    FrameResult result;
  };
  std::vector<Slot> slots(frames.size());
  const auto start = std::chrono::steady_clock::now();
  {
    Progress progress("auto", o.progress ? frames.size() : 0);
    ParallelFor(frames.size(), o.threads, [&](size_t k) {
      FrameReadResult fr = rec.TryRead(frames[k]);
      if (!fr.ok) {
        slots[k].error = fr.error;
      } else {
        slots[k].ok = true;
        slots[k].result = ProcessFrame(fr.frame, options);
      }
      if (o.progress) progress.Tick();
    });
  }
  AutoRunResult out;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  Json frames_json = Json::array(), bad = Json::array(), timing_frames = Json::array();
  // Stage times of the steady-state frames [0] and of each thread's first frame [1].
  std::vector<double> t1[2], t23[2], t4[2], tt[2];
  size_t by_status[5] = {0, 0, 0, 0, 0};
  for (size_t k = 0; k < slots.size(); ++k) {
    if (!slots[k].ok) {
      bad.push_back({{"frame", frames[k]}, {"error", slots[k].error}});
      ++out.bad_frames;
      continue;
    }
    const FrameResult& r = slots[k].result;
    frames_json.push_back(FrameResultToJson(r));
    if (!r.processed) {
      ++out.frames_skipped;
      continue;
    }
    ++out.frames_processed;
    for (const auto& p : r.patches) by_status[static_cast<int>(p.status)]++;
    out.fitted += r.patches.size();
    Json tj = TimingsToJson(r.timings);
    tj["frame"] = r.frame;
    timing_frames.push_back(tj);
    const int w = r.timings.warmup ? 1 : 0;
    t1[w].push_back(r.timings.stage1_ms);
    t23[w].push_back(r.timings.stage2_3_ms);
    t4[w].push_back(r.timings.stage4_ms);
    tt[w].push_back(r.timings.total_ms);
  }
  out.valid = by_status[static_cast<int>(AutoPatchStatus::kValid)];
  const size_t rejected = by_status[1] + by_status[2] + by_status[3];
  const size_t validated = out.valid + rejected;
  Json summary = {
      {"frames_requested", frames.size()},
      {"frames_processed", out.frames_processed},
      {"frames_without_gravity", out.frames_skipped},
      {"bad_frames", out.bad_frames},
      {"patches_fitted", out.fitted},
      {"valid", out.valid},
      {"rejected_curvature", by_status[1]},
      {"rejected_residual", by_status[2]},
      {"rejected_coverage", by_status[3]},
      {"fit_failed", by_status[4]},
      // The paper's "dropped" rate: patches removed by the validation checks over all fitted.
      {"dropped_fraction", validated ? static_cast<double>(rejected) / validated : 0.0}};
  namespace fs = std::filesystem;
  out.output = {{"tool", "trailpatch auto"},
                {"version", o.version},
                {"input",
                 {{"recording", fs::absolute(rec.path()).lexically_normal().string()},
                  {"format", rec.format()},
                  {"content_hash", RecordingContentHash(rec)},
                  {"frames_in_recording", rec.size()}}},
                {"options", options.ToJson()},
                {"thresholds", o.thresholds ? o.thresholds->ToJson() : Json(nullptr)},
                {"summary", summary},
                {"bad_frames", bad},
                {"frames", frames_json}};
  const double total_s = out.wall_s;
  auto medians = [&](int w) {
    return Json{{"stage1", Median(t1[w])},
                {"stage2_3", Median(t23[w])},
                {"stage4", Median(t4[w])},
                {"total", Median(tt[w])}};
  };
  // The medians are of the steady state: each thread's first frame is reported apart (on a VM
  // its page faults alone can cost tens of ms), unless there is nothing else.
  const int steady = tt[0].empty() ? 1 : 0;
  out.timings = {{"tool", "trailpatch auto"},
                 {"threads", ResolveThreads(o.threads)},
                 {"wall_s", total_s},
                 {"median_ms", medians(steady)},
                 {"median_frames", tt[steady].size()},
                 {"median_over", steady == 0 ? kMedianAfterWarmup : kMedianAllWarmup},
                 {"warmup_frames", tt[1].size()},
                 {"warmup_median_ms", tt[1].empty() ? Json(nullptr) : medians(1)},
                 {"valid_patches_per_s", total_s > 0 ? out.valid / total_s : 0.0},
                 {"frames", timing_frames}};
  return out;
}

}  // namespace trailpatch
