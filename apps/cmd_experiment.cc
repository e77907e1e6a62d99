// trailpatch experiment CONFIG.json --out DIR [--threads N] [--profile P]
//   [--stage human|thresholds|auto|report [--shard K/N]] [--status] [--pieces]
// Table I in one command, or in stages and shards for a cluster (study/shards.h).
#include <cstdio>
#include <string>

#include "commands.h"
#include "trailpatch/study/experiment.h"
#include "trailpatch/study/shards.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

int PrintStatus(const std::string& config, const std::string& out, const ExperimentOptions& o) {
  size_t done = 0, total = 0;
  for (const PieceStatus& p : ExperimentStatus(config, out, o)) {
    std::printf("%-10s %-14s %-7s%s%s\n", p.stage.c_str(), p.piece.c_str(), p.state.c_str(),
                p.detail.empty() ? "" : "  ", p.detail.c_str());
    done += p.state == "done";
    ++total;
  }
  std::printf("experiment: %zu of %zu pieces and steps done\n", done, total);
  return 0;
}

int RunOneMachine(const std::string& config, const std::string& out, const ExperimentOptions& o) {
  const ExperimentResult s = RunExperiment(config, out, o);
  std::printf("%s", ReadFileToString(out + "/report/table1.md").c_str());
  const ExperimentResult::WallTimes& w = s.wall_s;
  std::printf("experiment: %zu human patches, %zu frames, %zu auto patches in %.2f s "
              "(human %.2f, auto %.2f, report %.2f; data %.2f)\n",
              s.human_patches, s.auto_frames, s.auto_valid_patches, w.total, w.human, w.automatic,
              w.report, w.data);
  std::printf("experiment: report at %s\n", s.report.c_str());
  return 0;
}

}  // namespace

int RunExperimentCommand(int argc, char** argv) {
  ArgParser args("experiment", "CONFIG.json --out DIR [--stage S [--shard K/N]] [--status]");
  args.SetPositionals(1, 1, "CONFIG.json: recordings + annotations (see README)");
  args.AddRequired("out", "output directory");
  args.AddOption("threads", "threads (-1: the config's, 0: all cores)", "-1");
  args.AddOption("profile", "accurate or paper: the patch model (default: the config's "
                 "pipeline.profile, else accurate)");
  args.AddOption("stage", "run one stage: human, thresholds, auto or report (README \"Running on a cluster\")");
  args.AddOption("shard", "K/N: the Kth of N pieces of a sharded stage (human, auto)");
  args.AddFlag("status", "print which pieces and steps are done, missing, failed or stale");
  args.AddFlag("pieces", "print the number of pieces of each sharded stage");
  if (!args.Parse(argc, argv)) return 0;
  ExperimentOptions o;
  o.profile = args.Has("profile") ? args.Get("profile") : "";
  o.threads = static_cast<int>(args.GetInt("threads"));
  o.version = TRAILPATCH_VERSION;
  const std::string config = args.positionals()[0], out = args.Get("out");
  if (args.Has("status")) return PrintStatus(config, out, o);
  if (args.Has("pieces")) {
    for (ExperimentStage s : {ExperimentStage::kHuman, ExperimentStage::kAuto})
      std::printf("%s %zu\n", StageName(s), ExperimentPieces(config, out, o, s));
    return 0;
  }
  if (!args.Has("stage")) {
    if (args.Has("shard")) throw Error("trailpatch experiment: --shard needs --stage human or --stage auto");
    return RunOneMachine(config, out, o);
  }
  const ExperimentStage stage = ParseStage(args.Get("stage"));
  const Shard shard = args.Has("shard") ? ParseShard(args.Get("shard")) : Shard{};
  const StageRun r = RunExperimentStage(config, out, o, stage, shard);
  if (IsSharded(stage))
    std::printf("experiment: %s shard %d/%d: %zu pieces run, %zu already done\n", StageName(stage),
                shard.index, shard.count, r.pieces_run, r.pieces_skipped);
  else if (stage == ExperimentStage::kReport)
    std::printf("experiment: report at %s\n", r.result.report.c_str());
  else
    std::printf("experiment: thresholds at %s/thresholds.json\n", out.c_str());
  return 0;
}

}  // namespace trailpatch
