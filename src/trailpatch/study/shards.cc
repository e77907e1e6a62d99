#include "trailpatch/study/shards.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "trailpatch/annotation/annotation.h"
#include "trailpatch/annotation/frame_selection.h"
#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/study/experiment_internal.h"
#include "trailpatch/study/human.h"
#include "trailpatch/study/report_input.h"
#include "trailpatch/table/auto_table.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

using namespace experiment_internal;

namespace {

namespace fs = std::filesystem;

// One piece of a sharded stage: some footstep frames of one recording.
struct Piece {
  size_t entry = 0;
  size_t number = 0;  // Within its recording.
  size_t global = 0;  // Within the stage: shard global % N runs it.
  std::vector<long long> frames;
};

std::string PieceName(const Config& c, const Piece& p) {
  char n[16];
  std::snprintf(n, sizeof n, "%04zu", p.number);
  return c.entries[p.entry].name + "." + n;
}

std::string PieceDir(const std::string& out, ExperimentStage s) {
  return out + "/pieces/" + StageName(s);
}
std::string PieceFile(const std::string& out, ExperimentStage s, const Config& c, const Piece& p) {
  return PieceDir(out, s) + "/" + PieceName(c, p) + (s == ExperimentStage::kHuman ? ".json" : ".sqlite");
}
std::string DoneFile(const std::string& piece) { return piece + ".done"; }
std::string FailedFile(const std::string& piece) { return piece + ".failed"; }

// Pieces of `stage`: each recording's footstep frames (human: every footstep's, auto: those
// `auto --frames-of` takes), in runs of piece_frames.
std::vector<Piece> Pieces(const Config& c, ExperimentStage stage) {
  std::vector<Piece> pieces;
  for (size_t e = 0; e < c.entries.size(); ++e) {
    const AnnotationFile ann = LoadAnnotationFile(c.entries[e].annotations);
    std::vector<long long> frames;
    if (stage == ExperimentStage::kHuman) {
      for (const Footstep& s : ann.footsteps) frames.push_back(s.frame);
      std::sort(frames.begin(), frames.end());
      frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    } else {
      for (size_t f : FramesOfFootsteps(ann.footsteps)) frames.push_back(static_cast<long long>(f));
    }
    for (size_t i = 0, n = 0; i < frames.size(); i += c.piece_frames, ++n) {
      Piece p;
      p.entry = e;
      p.number = n;
      p.global = pieces.size();
      p.frames.assign(frames.begin() + static_cast<std::ptrdiff_t>(i),
                      frames.begin() + static_cast<std::ptrdiff_t>(std::min(frames.size(), i + c.piece_frames)));
      pieces.push_back(std::move(p));
    }
  }
  return pieces;
}

// Everything a piece is made from, hashed: a piece with the same hash is the same piece.
std::string InputsHash(const Config& c, ExperimentStage stage, const Piece& p,
                       const std::string& version, const ThresholdsFile* thresholds) {
  const Entry& e = c.entries[p.entry];
  Sha256 h;
  auto add = [&](const std::string& s) {
    h.Update(s);
    h.Update("\n", 1);
  };
  // The files' hashes once per process (a stage hashes every piece; a recording's hash reads its
  // frame and IMU lists).
  // Keyed by path, size and modification time, so an edited file is hashed again.
  static std::map<std::string, std::string> cache;
  auto once = [&](const std::string& path, const std::function<std::string()>& hash) {
    std::error_code ec;
    const std::string key = path + "|" + std::to_string(fs::file_size(path, ec)) + "|" +
                            std::to_string(fs::last_write_time(path, ec).time_since_epoch().count());
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, hash()).first;
    return it->second;
  };
  add(StageName(stage));
  add(version);
  add(once(c.path, [&] { return FileContentHash(c.path); }));
  add(e.recording);
  add(once(e.recording, [&] { return RecordingContentHash(*OpenRecording(e.recording)); }));
  add(once(e.annotations, [&] { return FileContentHash(e.annotations); }));
  add(DumpJson(c.pipeline.ToJson()));
  if (thresholds) add(DumpJson(thresholds->ToJson()));
  for (long long f : p.frames) add(std::to_string(f));
  return "sha256:" + h.HexDigest();
}

std::string DoneHash(const std::string& piece) {
  if (!fs::exists(DoneFile(piece)) || !fs::exists(piece)) return "";
  try {
    return ReadJsonFile(DoneFile(piece)).value("inputs_hash", "");
  } catch (const Error&) {
    return "";
  }
}

// Runs `make` for the piece unless it is done with the same inputs; records done or failed.
bool RunPiece(const std::string& piece, const std::string& hash, const std::function<void()>& make) {
  if (DoneHash(piece) == hash) return false;
  std::error_code ec;
  fs::remove(DoneFile(piece), ec);
  fs::remove(FailedFile(piece), ec);
  try {
    make();
  } catch (const std::exception& x) {
    WriteFileAtomic(FailedFile(piece), std::string(x.what()) + "\n");
    throw;
  }
  WriteJsonFile(DoneFile(piece), Json{{"inputs_hash", hash}});
  return true;
}

void RunHumanPiece(const Config& c, const Piece& p, const std::string& path, const std::string& version) {
  const Entry& e = c.entries[p.entry];
  const auto rec = OpenRecording(e.recording);
  AnnotationFile ann = LoadAnnotationFile(e.annotations);
  std::vector<Footstep> mine;
  for (const Footstep& s : ann.footsteps)
    if (std::binary_search(p.frames.begin(), p.frames.end(), s.frame)) mine.push_back(s);
  ann.footsteps = std::move(mine);
  HumanRunOptions ho;
  ho.pipeline = c.pipeline;
  ho.threads = c.threads;
  ho.version = version;
  WriteHumanRun(RunHuman(*rec, ann, e.annotations, ho), path);
}

AutoRunOptions AutoOptions(const Config& c, const ThresholdsFile& t, const ExperimentOptions& eo) {
  AutoRunOptions ao;
  ao.pipeline = c.pipeline;
  ao.thresholds = t;
  ao.threads = c.threads;
  ao.progress = eo.progress;
  ao.version = eo.version;
  return ao;
}

void RunAutoPiece(const Config& c, const Piece& p, const ThresholdsFile& t, const std::string& path,
                  const ExperimentOptions& eo) {
  const auto rec = OpenRecording(c.entries[p.entry].recording);
  AutoRunOptions ao = AutoOptions(c, t, eo);
  for (long long f : p.frames) ao.frames.push_back(static_cast<size_t>(f));
  AutoTableWriter writer(path + ".partial", ao.frames, false);
  const AutoRun r = StreamAuto(*rec, ao, &writer);
  WriteJsonFile(TimingsPathFor(path), AutoRunTimingsToJson(r));
  fs::rename(path + ".partial", path);
}

// The pieces of `stage` of one recording, checked: all done from `hash_of`'s inputs, else a
// one-line error naming the ones that are not.
std::vector<std::string> CheckedPieces(const Config& c, ExperimentStage stage, size_t entry,
                                       const std::vector<Piece>& pieces, const std::string& out,
                                       const std::function<std::string(const Piece&)>& hash_of) {
  std::vector<std::string> files, bad;
  for (const Piece& p : pieces) {
    if (p.entry != entry) continue;
    const std::string f = PieceFile(out, stage, c, p);
    const std::string done = DoneHash(f);
    if (done.empty()) bad.push_back(PieceName(c, p) + (fs::exists(FailedFile(f)) ? " (failed)" : " (missing)"));
    else if (done != hash_of(p)) bad.push_back(PieceName(c, p) + " (made from other inputs: the config, data or thresholds changed)");
    files.push_back(f);
  }
  if (!bad.empty()) {
    std::string list;
    for (const std::string& b : bad) list += (list.empty() ? "" : ", ") + b;
    ThrowError(PieceDir(out, stage), std::string("cannot join the ") + StageName(stage) + " pieces: " + list +
                                         "; run --stage " + StageName(stage) + " for them first");
  }
  return files;
}

// H.json of a recording from its pieces: every footstep in the annotation file's order, the
// summary counted as RunHuman counts it.
Json JoinHuman(const Entry& e, const std::vector<std::string>& files) {
  const AnnotationFile ann = LoadAnnotationFile(e.annotations);
  std::map<long long, std::vector<size_t>> by_frame;
  for (size_t i = 0; i < ann.footsteps.size(); ++i) by_frame[ann.footsteps[i].frame].push_back(i);
  std::vector<std::pair<size_t, Json>> patches, failed;
  Json first;
  for (const std::string& f : files) {
    Json j = ReadJsonFile(f);
    if (first.is_null()) first = j;
    if (j["input"] != first["input"] || j["options"] != first["options"] || j["version"] != first["version"])
      ThrowError(f, "made with other inputs than " + files.front());
    // The piece's footsteps in annotation order: each is its next patch or its next failure.
    std::vector<size_t> mine;
    std::set<long long> frames;
    for (const Json& x : j["patches"]) frames.insert(x["frame"].get<long long>());
    for (const Json& x : j["failed"]) frames.insert(x["frame"].get<long long>());
    for (long long fr : frames)
      for (size_t i : by_frame[fr]) mine.push_back(i);
    std::sort(mine.begin(), mine.end());
    size_t np = 0, nf = 0;
    for (size_t i : mine) {
      const int id = ann.footsteps[i].id;
      if (np < j["patches"].size() && j["patches"][np]["footstep_id"].get<int>() == id)
        patches.emplace_back(i, std::move(j["patches"][np++]));
      else if (nf < j["failed"].size() && j["failed"][nf]["footstep_id"].get<int>() == id)
        failed.emplace_back(i, std::move(j["failed"][nf++]));
      else
        ThrowError(f, "footstep " + std::to_string(id) + " is in neither patches nor failed");
    }
  }
  auto sorted = [](std::vector<std::pair<size_t, Json>>* v) {
    std::sort(v->begin(), v->end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    Json out = Json::array();
    for (auto& [i, x] : *v) out.push_back(std::move(x));
    return out;
  };
  Json out = first;
  out["patches"] = sorted(&patches);
  out["failed"] = sorted(&failed);
  size_t counts[4] = {0, 0, 0, 0}, without_don = 0;
  for (const Json& x : out["patches"]) {
    const std::string s = x["status"].get<std::string>();
    counts[s == "valid" ? 0 : s == "rejected_curvature" ? 1 : s == "rejected_residual" ? 2 : 3]++;
    without_don += !x.contains("don_deg");
  }
  out["summary"] = {{"footsteps", ann.footsteps.size()},
                    {"fitted", out["patches"].size()},
                    {"valid", counts[0]},
                    {"rejected_curvature", counts[1]},
                    {"rejected_residual", counts[2]},
                    {"rejected_coverage", counts[3]},
                    {"without_don", without_don},
                    {"failed", out["failed"].size()}};
  return out;
}

// Per-frame timings of an auto piece (P.timings.json's "frames"), by frame.
std::map<size_t, StageTimings> PieceTimings(const std::string& piece) {
  std::map<size_t, StageTimings> t;
  const std::string path = TimingsPathFor(piece);
  if (!fs::exists(path)) return t;
  for (const Json& f : ReadJsonFile(path)["frames"]) {
    StageTimings s;
    s.stage1_ms = f.value("stage1", 0.0);
    s.stage2_3_ms = f.value("stage2_3", 0.0);
    s.stage4_ms = f.value("stage4", 0.0);
    s.total_ms = f.value("total", 0.0);
    s.warmup = f.value("warmup", false);
    t[f.value("frame", size_t{0})] = s;
  }
  return t;
}

// DIR/auto/NAME.json|sqlite from the recording's pieces, streamed (frames in order, bad frames
// in place) to the file and to the report's collector: the one-machine run's bytes.
ReportInput JoinAuto(const Config& c, const Entry& e, const std::vector<std::string>& files,
                     const std::string& out, ExperimentResult* result) {
  const std::string path = out + "/auto/" + e.name + "." + c.auto_format;
  size_t requested = 0;
  std::vector<AutoTable> heads;
  // Headers and frame lists only (small queries): the frames themselves are read once, below.
  for (const std::string& f : files) {
    heads.push_back(ReadAutoTableHeader(f));
    requested += heads.back().run.summary.frames_requested;
  }
  std::unique_ptr<AutoRunSink> writer;
  std::vector<size_t> frames;
  if (c.auto_format == "sqlite") {
    for (size_t k = 0; k < files.size(); ++k) {
      for (const auto& [frame, patches] : ReadAutoTablePatchCounts(files[k])) frames.push_back(frame);
      for (const BadFrame& b : heads[k].run.bad_frames) frames.push_back(b.frame);
    }
    std::sort(frames.begin(), frames.end());
    writer = std::make_unique<AutoTableWriter>(path, frames, false);
  } else {
    writer = std::make_unique<AutoJsonWriter>(path);
  }
  AutoReportCollector collector(path, c.report.scene_frame);
  AutoRunTee tee({writer.get(), &collector});
  const auto t0 = std::chrono::steady_clock::now();
  AutoRunReplay replay(heads.front().run, requested, &tee);
  for (size_t k = 0; k < files.size(); ++k) {
    const AutoRun& h = heads[k].run;
    if (h.version != heads[0].run.version || h.options.ToJson() != heads[0].run.options.ToJson() ||
        h.input.content_hash != heads[0].run.input.content_hash)
      ThrowError(files[k], "made with other inputs than " + files[0]);
    const auto timings = PieceTimings(files[k]);
    size_t bad = 0;
    ReadAutoTable(files[k], [&](const FrameResult& r) {
      while (bad < h.bad_frames.size() && h.bad_frames[bad].frame < r.frame) replay.Bad(h.bad_frames[bad++]);
      const auto t = timings.find(r.frame);
      replay.Frame(r, t == timings.end() ? nullptr : &t->second);
    }, false);
    while (bad < h.bad_frames.size()) replay.Bad(h.bad_frames[bad++]);
  }
  const AutoRun r = replay.End(c.threads, Since(t0));
  if (c.auto_format == "sqlite") WriteJsonFile(TimingsPathFor(path), AutoRunTimingsToJson(r));
  result->auto_frames += r.summary.frames_processed;
  result->auto_valid_patches += r.summary.valid;
  return collector.Take();
}

ThresholdsFile NeedThresholds(const Config& c, const std::string& out, ExperimentResult* result) {
  if (!fs::exists(out + "/thresholds.json"))
    ThrowError(out + "/thresholds.json", "missing: run --stage thresholds first");
  return UsedThresholds(c, out, result);
}

StageRun RunSharded(const Config& c, const std::string& out, const ExperimentOptions& eo,
                    ExperimentStage stage, Shard shard) {
  StageRun run;
  MakeDirectories(PieceDir(out, stage));
  std::optional<ThresholdsFile> t;
  if (stage == ExperimentStage::kAuto) t = NeedThresholds(c, out, &run.result);
  for (const Piece& p : Pieces(c, stage)) {
    if (static_cast<int>(p.global % static_cast<size_t>(shard.count)) != shard.index) continue;
    const std::string file = PieceFile(out, stage, c, p);
    const std::string hash = InputsHash(c, stage, p, eo.version, t ? &*t : nullptr);
    const bool ran = RunPiece(file, hash, [&] {
      if (eo.progress) std::fprintf(stderr, "experiment: %s piece %s\n", StageName(stage), PieceName(c, p).c_str());
      if (stage == ExperimentStage::kHuman) RunHumanPiece(c, p, file, eo.version);
      else RunAutoPiece(c, p, *t, file, eo);
    });
    ++(ran ? run.pieces_run : run.pieces_skipped);
  }
  return run;
}

StageRun RunThresholdsStep(const Config& c, const std::string& out, const ExperimentOptions& eo) {
  StageRun run;
  const std::vector<Piece> pieces = Pieces(c, ExperimentStage::kHuman);
  std::vector<ReportInput> humans;
  for (size_t e = 0; e < c.entries.size(); ++e) {
    const auto files = CheckedPieces(c, ExperimentStage::kHuman, e, pieces, out, [&](const Piece& p) {
      return InputsHash(c, ExperimentStage::kHuman, p, eo.version, nullptr);
    });
    const std::string path = out + "/human/" + c.entries[e].name + ".json";
    WriteJsonFile(path, JoinHuman(c.entries[e], files));
    humans.push_back(ReadReportInput(path, "trailpatch human"));
  }
  DeriveThresholds(c, humans, out, &run.result);
  return run;
}

StageRun RunReportStep(const Config& c, const std::string& out, const ExperimentOptions& eo) {
  StageRun run;
  ExperimentResult& result = run.result;
  const ThresholdsFile t = NeedThresholds(c, out, &result);
  const std::vector<Piece> pieces = Pieces(c, ExperimentStage::kAuto);
  std::vector<ReportInput> humans, autos;
  for (size_t e = 0; e < c.entries.size(); ++e) {
    humans.push_back(ReadReportInput(out + "/human/" + c.entries[e].name + ".json", "trailpatch human"));
    result.human_patches += humans.back().samples[Measure::kKmin].size();
    const auto files = CheckedPieces(c, ExperimentStage::kAuto, e, pieces, out, [&](const Piece& p) {
      return InputsHash(c, ExperimentStage::kAuto, p, eo.version, &t);
    });
    autos.push_back(JoinAuto(c, c.entries[e], files, out, &result));
  }
  FinishExperiment(c, humans, autos, out, eo.version, &result);
  return run;
}

}  // namespace

const char* StageName(ExperimentStage s) {
  switch (s) {
    case ExperimentStage::kHuman: return "human";
    case ExperimentStage::kThresholds: return "thresholds";
    case ExperimentStage::kAuto: return "auto";
    case ExperimentStage::kReport: return "report";
  }
  return "";
}

ExperimentStage ParseStage(const std::string& name) {
  for (ExperimentStage s : {ExperimentStage::kHuman, ExperimentStage::kThresholds, ExperimentStage::kAuto,
                            ExperimentStage::kReport})
    if (name == StageName(s)) return s;
  ThrowError("", 0, "--stage", "expected human, thresholds, auto or report, got '" + name + "'");
}

bool IsSharded(ExperimentStage s) { return s == ExperimentStage::kHuman || s == ExperimentStage::kAuto; }

Shard ParseShard(const std::string& spec) {
  const size_t slash = spec.find('/');
  auto number = [&](const std::string& s, long long* v) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *v = std::stoll(s);
    return true;
  };
  long long k = 0, n = 0;
  if (slash == std::string::npos || !number(spec.substr(0, slash), &k) || !number(spec.substr(slash + 1), &n) || n < 1)
    ThrowError("", 0, "--shard", "expected K/N with N >= 1 (e.g. 0/4), got '" + spec + "'");
  if (k >= n) ThrowError("", 0, "--shard", "shard " + std::to_string(k) + " is outside 0.." + std::to_string(n - 1));
  return {static_cast<int>(k), static_cast<int>(n)};
}

StageRun RunExperimentStage(const std::string& config_path, const std::string& out_dir,
                            const ExperimentOptions& eo, ExperimentStage stage, Shard shard) {
  if (!IsSharded(stage) && shard.count != 1)
    ThrowError("", 0, "--shard", std::string("the ") + StageName(stage) + " stage is one step: no --shard");
  const Config c = ReadConfig(config_path, out_dir, eo);
  switch (stage) {
    case ExperimentStage::kHuman:
    case ExperimentStage::kAuto: return RunSharded(c, out_dir, eo, stage, shard);
    case ExperimentStage::kThresholds: return RunThresholdsStep(c, out_dir, eo);
    case ExperimentStage::kReport: return RunReportStep(c, out_dir, eo);
  }
  return {};
}

size_t ExperimentPieces(const std::string& config_path, const std::string& out_dir,
                        const ExperimentOptions& eo, ExperimentStage stage) {
  return IsSharded(stage) ? Pieces(ReadConfig(config_path, out_dir, eo), stage).size() : 1;
}

std::vector<PieceStatus> ExperimentStatus(const std::string& config_path, const std::string& out_dir,
                                          const ExperimentOptions& eo) {
  const Config c = ReadConfig(config_path, out_dir, eo);
  std::vector<PieceStatus> out;
  std::optional<ThresholdsFile> t;
  if (fs::exists(out_dir + "/thresholds.json")) {
    ExperimentResult r;
    t = UsedThresholds(c, out_dir, &r);
  }
  for (ExperimentStage stage : {ExperimentStage::kHuman, ExperimentStage::kThresholds,
                                ExperimentStage::kAuto, ExperimentStage::kReport}) {
    if (!IsSharded(stage)) {
      const std::string f = out_dir + (stage == ExperimentStage::kThresholds ? "/thresholds.json" : "/experiment.json");
      out.push_back({StageName(stage), "-", fs::exists(f) ? "done" : "missing", f});
      continue;
    }
    for (const Piece& p : Pieces(c, stage)) {
      const std::string f = PieceFile(out_dir, stage, c, p);
      PieceStatus s{StageName(stage), PieceName(c, p), "missing", ""};
      const std::string done = DoneHash(f);
      if (!done.empty()) {
        const bool need_t = stage == ExperimentStage::kAuto;
        s.state = (need_t && !t) || done != InputsHash(c, stage, p, eo.version, need_t ? &*t : nullptr) ? "stale" : "done";
      } else if (fs::exists(FailedFile(f))) {
        s.state = "failed";
        s.detail = ReadFileToString(FailedFile(f));
        while (!s.detail.empty() && s.detail.back() == '\n') s.detail.pop_back();
      }
      out.push_back(s);
    }
  }
  return out;
}

}  // namespace trailpatch
