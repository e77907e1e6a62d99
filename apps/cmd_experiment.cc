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

std::string SelfPath() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("trailpatch experiment --slurm: cannot read /proc/self/exe: " + ec.message());
  return p.string();
}

int IntOption(const ArgParser& args, const char* name, int fallback) {
  return args.Has(name) ? static_cast<int>(args.GetInt(name)) : fallback;
}

int RunSlurm(const ArgParser& args, const std::string& config, const std::string& out,
             const ExperimentOptions& eo) {
  for (const char* refused : {"stage", "shard", "status", "pieces"})
    if (args.Has(refused))
      throw Error(std::string("trailpatch experiment: --slurm writes the jobs that run every stage; "
                              "it cannot be given with --") + refused);
  if (!args.Has("shards")) throw Error("trailpatch experiment: --slurm needs --shards N (N >= 1)");
  const bool submit = args.Has("submit"), dry_run = args.Has("dry-run");
  if (submit && !dry_run && FindSbatch().empty())
    throw Error(SbatchNotFoundMessage());
  SlurmOptions so;
  so.binary = SelfPath();
  so.config = std::filesystem::absolute(config).lexically_normal().string();
  so.out = std::filesystem::absolute(out).lexically_normal().string();
  while (so.out.size() > 1 && so.out.back() == '/') so.out.pop_back();
  so.shards = IntOption(args, "shards", 0);
  so.array_throttle = IntOption(args, "array-throttle", 0);
  if (args.Has("array-throttle") && so.array_throttle < 1)
    throw Error("trailpatch experiment --slurm: --array-throttle must be at least 1, got " +
                args.Get("array-throttle"));
  so.partition = args.Get("partition");
  so.time = args.Get("time");
  so.cpus_per_task = IntOption(args, "cpus-per-task", 0);
  if (args.Has("cpus-per-task") && so.cpus_per_task < 1)
    throw Error("trailpatch experiment --slurm: --cpus-per-task must be at least 1, got " +
                args.Get("cpus-per-task"));
  so.threads = args.Has("threads") ? eo.threads : -1;
  so.profile = eo.profile;
  so.sbatch_args = args.GetAll("sbatch-arg");
  so.Check();
  if (!dry_run) {  // Counting pieces reads the config and makes DIR/data: not in a dry run.
    so.human_pieces = ExperimentPieces(so.config, so.out, eo, ExperimentStage::kHuman);
    so.auto_pieces = ExperimentPieces(so.config, so.out, eo, ExperimentStage::kAuto);
  }
  const SlurmPlan plan = MakeSlurmPlan(so);
  for (const std::string& n : plan.notes) std::printf("%s\n", n.c_str());
  if (dry_run) {
    for (const SlurmScript& s : plan.scripts)
      std::printf("==> %s <==\n%s\n", s.path.c_str(), s.text.c_str());
    std::printf("%s:\n", submit ? "would submit" : "would write the scripts above; to submit");
    for (const std::string& c : plan.commands) std::printf("  %s\n", c.c_str());
    return 0;
  }
  WriteSlurmScripts(plan);
  std::printf("slurm: wrote %zu scripts to %s/slurm (%d task%s per array; %zu human, %zu auto pieces)\n",
              plan.scripts.size(), so.out.c_str(), so.shards, so.shards == 1 ? "" : "s",
              so.human_pieces, so.auto_pieces);
  if (!submit) {
    std::printf("slurm: to submit, run (or sh %s/slurm/submit.sh):\n", so.out.c_str());
    for (const std::string& c : plan.commands) std::printf("  %s\n", c.c_str());
    return 0;
  }
  const std::vector<SlurmJob> jobs = SubmitSlurm(plan, RunCommand);
  for (const SlurmJob& j : jobs) std::printf("slurm: %-10s job %s\n", j.stage.c_str(), j.id.c_str());
  std::printf("slurm: report job %s; progress: trailpatch experiment %s --out %s --status\n",
              jobs.back().id.c_str(), so.config.c_str(), so.out.c_str());
  return 0;
}

}  // namespace

int RunExperimentCommand(int argc, char** argv) {
  ArgParser args("experiment", "CONFIG.json --out DIR [--stage S [--shard K/N]] [--status] "
                             "[--slurm --shards N [--submit|--dry-run]]");
  args.SetPositionals(1, 1, "CONFIG.json: recordings + annotations (see README)");
  args.AddRequired("out", "output directory");
  args.AddOption("threads", "threads (-1: the config's, 0: all cores)", "-1");
  args.AddOption("profile", "accurate or paper: the patch model (default: the config's "
                 "pipeline.profile, else accurate)");
  args.AddOption("stage", "run one stage: human, thresholds, auto or report (README \"Running on a cluster\")");
  args.AddOption("shard", "K/N: the Kth of N pieces of a sharded stage (human, auto)");
  args.AddFlag("status", "print which pieces and steps are done, missing, failed or stale");
  args.AddFlag("pieces", "print the number of pieces of each sharded stage");
  args.AddFlag("slurm", "write Slurm batch scripts to DIR/slurm: job arrays for human and auto, "
               "jobs for thresholds and report; print the sbatch commands");
  args.AddOption("shards", "with --slurm: N, the tasks of each job array");
  args.AddFlag("submit", "with --slurm: submit the scripts with sbatch, each afterok the one before");
  args.AddFlag("dry-run", "with --slurm: print the scripts and the sbatch commands; write nothing");
  args.AddOption("array-throttle", "with --slurm: M, at most M tasks of an array at once (%M)");
  args.AddOption("partition", "with --slurm: #SBATCH --partition");
  args.AddOption("time", "with --slurm: #SBATCH --time (e.g. 2:00:00)");
  args.AddOption("cpus-per-task", "with --slurm: #SBATCH --cpus-per-task C, and --threads C");
  args.AddRepeated("sbatch-arg", "with --slurm: one more #SBATCH line, e.g. --sbatch-arg=--mem=8G");
  if (!args.Parse(argc, argv)) return 0;
  ExperimentOptions o;
  o.profile = args.Has("profile") ? args.Get("profile") : "";
  o.threads = static_cast<int>(args.GetInt("threads"));
  o.version = TRAILPATCH_VERSION;
  const std::string config = args.positionals()[0], out = args.Get("out");
  if (args.Has("slurm")) return RunSlurm(args, config, out, o);
  for (const char* slurm_only : {"shards", "submit", "dry-run", "array-throttle", "partition", "time",
                                 "cpus-per-task", "sbatch-arg"})
    if (args.Has(slurm_only))
      throw Error(std::string("trailpatch experiment: --") + slurm_only + " needs --slurm");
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
