#include "trailpatch/study/experiment.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "trailpatch/annotation/annotation.h"
#include "trailpatch/annotation/frame_selection.h"
#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/report/scene.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/study/human.h"
#include "trailpatch/study/measures.h"
#include "trailpatch/study/report.h"
#include "trailpatch/study/table1.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

struct Entry {
  std::string name, recording, annotations;
};

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string Resolve(const std::string& config_dir, const std::string& p) {
  return fs::path(p).is_absolute() ? p : (fs::path(config_dir) / p).lexically_normal().string();
}

// Generates (or reuses) a synthetic recording; returns its directory.
std::string SynthEntry(const JsonReader& s, const std::string& dir, int threads, bool progress) {
  s.RejectUnknownKeys({"frames", "seed", "terrain", "subjects", "passes"});
  SynthOptions o;
  o.frames = static_cast<int>(s.Has("frames") ? s["frames"].Integer() : o.frames);
  if (s.Has("seed")) o.seed = static_cast<uint64_t>(s["seed"].Integer());
  if (s.Has("terrain")) o.terrain.kind = s["terrain"].String();
  if (s.Has("subjects")) o.footsteps.subjects = static_cast<int>(s["subjects"].Integer());
  if (s.Has("passes")) o.footsteps.passes = static_cast<int>(s["passes"].Integer());
  o.threads = threads;
  std::string why;
  if (!o.Check(&why)) s.Fail(why);
  const std::string meta = dir + "/recording.json";
  if (fs::exists(meta) && fs::exists(dir + "/annotations/footsteps.json")) {
    try {
      const Json existing = ReadJsonFile(meta);
      if (existing.contains("source") && existing["source"].contains("synth") &&
          existing["source"]["synth"] == o.ToJson())
        return dir;  // Identical parameters: the generator is deterministic.
    } catch (const Error&) {
      // Unreadable: regenerate below.
    }
  }
  if (progress) std::fprintf(stderr, "experiment: generating %s (%d frames)\n", dir.c_str(), o.frames);
  GenerateSyntheticTrail(dir, o);
  return dir;
}

}  // namespace

Json RunExperiment(const std::string& config_path, const std::string& out_dir,
                   const ExperimentOptions& eo) {
  const auto t_start = std::chrono::steady_clock::now();
  const Json cj = ReadJsonFile(config_path);
  const JsonReader c(cj, config_path);
  c.RejectUnknownKeys({"name", "recordings", "pipeline", "thresholds", "seed", "threads", "scene"});
  const std::string config_dir = fs::absolute(config_path).parent_path().string();
  if (!eo.profile.empty() && !PipelineOptions::IsProfile(eo.profile))
    ThrowError("", 0, "--profile", "expected accurate or paper, got '" + eo.profile + "'");
  PipelineOptions pipeline = PipelineOptions::ForProfile(eo.profile.empty() ? "accurate" : eo.profile);
  if (c.Has("pipeline")) {
    const JsonReader p = c["pipeline"];
    if (!eo.profile.empty() && p.json().is_object() && p.Has("profile") &&
        p["profile"].String() != eo.profile)
      p["profile"].Fail("names profile '" + p["profile"].String() + "' but --profile is '" +
                        eo.profile + "'");
    pipeline.UpdateFromJson(p);
  }
  const uint64_t seed = c.Has("seed") ? static_cast<uint64_t>(c["seed"].Integer()) : 1;
  int threads = eo.threads >= 0 ? eo.threads : static_cast<int>(c.Has("threads") ? c["threads"].Integer() : 0);
  ReportOptions ro;
  ro.seed = seed;
  ro.version = eo.version;
  if (c.Has("scene") && !ParseSceneMode(c["scene"].String(), &ro.scene))
    c["scene"].Fail("expected auto, on or off");
  // A scene asked for must be drawn: without a display, fail now, not after all the work.
  std::string no_display;
  if (ro.scene == SceneMode::kOn && !SceneRenderingAvailable(&no_display)) throw Error(no_display);

  MakeDirectories(out_dir + "/human");
  MakeDirectories(out_dir + "/auto");
  std::vector<Entry> entries;
  const JsonReader recs = c["recordings"];
  if (recs.Size() == 0) recs.Fail("expected at least one recording");
  for (size_t i = 0; i < recs.Size(); ++i) {
    const JsonReader r = recs.At(i);
    r.RejectUnknownKeys({"name", "recording", "annotations", "synth"});
    Entry e;
    e.name = r["name"].String();
    if (e.name.empty() || e.name.find('/') != std::string::npos) r["name"].Fail("expected a plain file name");
    for (const Entry& other : entries)
      if (other.name == e.name) r["name"].Fail("duplicate name '" + e.name + "'");
    if (r.Has("synth")) {
      if (r.Has("recording")) r["recording"].Fail("give either synth or recording, not both");
      e.recording = SynthEntry(r["synth"], out_dir + "/data/" + e.name, threads, eo.progress);
      e.annotations = r.Has("annotations") ? Resolve(config_dir, r["annotations"].String())
                                           : e.recording + "/annotations/footsteps.json";
    } else {
      e.recording = Resolve(config_dir, r["recording"].String());
      e.annotations = Resolve(config_dir, r["annotations"].String());
    }
    entries.push_back(e);
  }
  const double t_data = Since(t_start);

  // Human patches at every footstep.
  const auto t_human = std::chrono::steady_clock::now();
  std::vector<ReportInput> humans;
  MeasureSamples man;
  Json sources = Json::array();
  for (const Entry& e : entries) {
    const auto rec = OpenRecording(e.recording);
    const AnnotationFile ann = LoadAnnotationFile(e.annotations);
    HumanRunOptions ho;
    ho.pipeline = pipeline;
    ho.threads = threads;
    ho.version = eo.version;
    const std::string path = out_dir + "/human/" + e.name + ".json";
    ReportInput in{RunHuman(*rec, ann, e.annotations, ho), path};
    WriteJsonFile(path, in.json);
    man.Append(HumanSamples(in.json, path));
    sources.push_back({{"file", path}, {"content_hash", FileContentHash(path)}});
    humans.push_back(std::move(in));
  }
  const double human_s = Since(t_human);

  // Thresholds: derived from the human patches, or the config's proposal (issue 7).
  Json thresholds_json = BuildThresholdsJson(man, {{"human", sources}, {"config", config_path}});
  WriteJsonFile(out_dir + "/thresholds.json", thresholds_json);
  Thresholds thresholds = Thresholds::FromJsonFile(out_dir + "/thresholds.json");
  std::string thresholds_from = out_dir + "/thresholds.json";
  if (c.Has("thresholds")) {
    thresholds_from = Resolve(config_dir, c["thresholds"].String());
    thresholds = Thresholds::FromJsonFile(thresholds_from);
  }

  // Auto on the same frames.
  const auto t_auto = std::chrono::steady_clock::now();
  std::vector<ReportInput> autos;
  size_t frames = 0, valid = 0;
  for (const Entry& e : entries) {
    const auto rec = OpenRecording(e.recording);
    const AnnotationFile ann = LoadAnnotationFile(e.annotations);
    AutoRunOptions ao;
    ao.pipeline = pipeline;
    ao.thresholds = thresholds;
    ao.frames = FramesOfFootsteps(ann.footsteps);
    ao.threads = threads;
    ao.progress = eo.progress;
    ao.version = eo.version;
    const AutoRunResult r = RunAuto(*rec, ao);
    const std::string path = out_dir + "/auto/" + e.name + ".json";
    WriteJsonFile(path, r.output);
    WriteJsonFile(out_dir + "/auto/" + e.name + ".timings.json", r.timings);
    frames += r.frames_processed;
    valid += r.valid;
    autos.push_back({r.output, path});
  }
  const double auto_s = Since(t_auto);

  const auto t_report = std::chrono::steady_clock::now();
  const Json report = WriteReport(humans, autos, out_dir + "/report", ro);
  const double report_s = Since(t_report);

  Json recordings = Json::array();
  for (const Entry& e : entries)
    recordings.push_back({{"name", e.name}, {"recording", e.recording}, {"annotations", e.annotations}});
  Json summary = {{"tool", "trailpatch experiment"},
                  {"version", eo.version},
                  {"config", fs::absolute(config_path).lexically_normal().string()},
                  {"config_hash", FileContentHash(config_path)},
                  {"recordings", recordings},
                  {"thresholds_used", thresholds.ToJson()},
                  {"thresholds_from", thresholds_from},
                  {"human_patches", man[Measure::kKmin].size()},
                  {"auto_frames", frames},
                  {"auto_valid_patches", valid},
                  {"report", out_dir + "/report/index.html"}};
  WriteJsonFile(out_dir + "/experiment.json", summary);
  // Wall times are not part of experiment.json (it stays reproducible); they are returned.
  summary["wall_s"] = {{"data", t_data}, {"human", human_s}, {"auto", auto_s}, {"report", report_s},
                       {"total", Since(t_start)}};
  return summary;
}

}  // namespace trailpatch
