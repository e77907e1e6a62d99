// trailpatch experiment CONFIG.json --out DIR [--threads N] [--profile P]
//   [--stage human|thresholds|auto|report [--shard K/N]] [--status] [--pieces]
//   [--slurm --shards N [--submit] [--dry-run] [--array-throttle M] [--partition P] [--time T]
//    [--cpus-per-task C] [--sbatch-arg ARG]...]
// Table I in one command, or in stages and shards for a cluster (study/shards.h), or as Slurm
// job arrays (study/slurm.h).
#include <cstdio>
#include <filesystem>
#include <string>

#include "commands.h"
#include "slurm_args.h"
#include "trailpatch/study/experiment.h"
#include "trailpatch/study/shards.h"
#include "trailpatch/study/slurm.h"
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

int RunSlurm(const ArgParser& args, const std::string& config, const std::string& out,
             const ExperimentOptions& eo) {
  for (const char* refused : {"stage", "shard", "status", "pieces"})
    if (args.Has(refused))
      throw Error(std::string("trailpatch experiment: --slurm writes the jobs that run every stage; "
                              "it cannot be given with --") + refused);
  if (!args.Has("shards")) throw Error("trailpatch experiment: --slurm needs --shards N (N >= 1)");
  SlurmOptions so = SlurmOptionsFrom(args, "experiment", config, out, eo);
  so.shards = static_cast<int>(args.GetInt("shards"));
  so.Check();
  if (!args.Has("dry-run")) {  // Counting pieces reads the config and makes DIR/data: not in a dry run.
    so.human_pieces = ExperimentPieces(so.config, so.out, eo, ExperimentStage::kHuman);
    so.auto_pieces = ExperimentPieces(so.config, so.out, eo, ExperimentStage::kAuto);
  }
  const std::string summary = std::to_string(so.shards) + " task" + (so.shards == 1 ? "" : "s") +
                              " per array; " + std::to_string(so.human_pieces) + " human, " +
                              std::to_string(so.auto_pieces) + " auto pieces";
  return WriteOrSubmit(args, so, summary,
                       "trailpatch experiment " + so.config + " --out " + so.out + " --status");
}

}  // namespace

int RunExperimentCommand(int argc, char** argv) {
  ArgParser args("experiment", "CONFIG.json --out DIR [--stage S [--shard K/N]] [--status] "
                             "[--slurm --shards N [--submit|--dry-run]]");
  args.SetPositionals(1, 1, "CONFIG.json: recordings + annotations (see README)");
  args.AddRequired("out", "output directory");
  AddExperimentOptions(&args);
  args.AddOption("stage", "run one stage: human, thresholds, auto or report (README \"Running on a cluster\")");
  args.AddOption("shard", "K/N: the Kth of N pieces of a sharded stage (human, auto)");
  args.AddFlag("status", "print which pieces and steps are done, missing, failed or stale");
  args.AddFlag("pieces", "print the number of pieces of each sharded stage");
  args.AddFlag("slurm", "write Slurm batch scripts to DIR/slurm: job arrays for human and auto, "
               "jobs for thresholds and report; print the sbatch commands");
  args.AddOption("shards", "with --slurm: N, the tasks of each job array");
  AddSlurmOptions(&args);
  if (!args.Parse(argc, argv)) return 0;
  const ExperimentOptions o = ExperimentOptionsFrom(args);
  const std::string config = args.positionals()[0], out = args.Get("out");
  if (args.Has("slurm")) return RunSlurm(args, config, out, o);
  if (args.Has("shards")) throw Error("trailpatch experiment: --shards needs --slurm");
  RefuseSlurmOptionsWithoutSlurm(args, "experiment");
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
