// The options `experiment` and `sweep` share (--threads, --profile, --slurm's), and writing or
// submitting their Slurm plan (study/slurm.h).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "trailpatch/study/experiment.h"
#include "trailpatch/study/slurm.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/error.h"

namespace trailpatch {

// --threads and --profile, which `experiment` and `sweep` both take, and their ExperimentOptions.
inline void AddExperimentOptions(ArgParser* a) {
  a->AddOption("threads", "threads (-1: the config's, 0: all cores)", "-1");
  a->AddOption("profile", "accurate or paper: the patch model (default: the config's "
               "pipeline.profile, else accurate)");
}
inline ExperimentOptions ExperimentOptionsFrom(const ArgParser& args) {
  ExperimentOptions o;
  o.profile = args.Has("profile") ? args.Get("profile") : "";
  o.threads = static_cast<int>(args.GetInt("threads"));
  o.version = TRAILPATCH_VERSION;
  return o;
}

inline void AddSlurmOptions(ArgParser* a) {
  a->AddFlag("submit", "with --slurm: submit the scripts with sbatch, each afterok the one before");
  a->AddFlag("dry-run", "with --slurm: print the scripts and the sbatch commands; write nothing");
  a->AddOption("array-throttle", "with --slurm: M, at most M tasks of an array at once (%M)");
  a->AddOption("partition", "with --slurm: #SBATCH --partition");
  a->AddOption("time", "with --slurm: #SBATCH --time (e.g. 2:00:00)");
  a->AddOption("cpus-per-task", "with --slurm: #SBATCH --cpus-per-task C, and --threads C");
  a->AddRepeated("sbatch-arg", "with --slurm: one more #SBATCH line, e.g. --sbatch-arg=--mem=8G");
}

inline void RefuseSlurmOptionsWithoutSlurm(const ArgParser& args, const std::string& command) {
  for (const char* slurm_only : {"submit", "dry-run", "array-throttle", "partition", "time",
                                 "cpus-per-task", "sbatch-arg"})
    if (args.Has(slurm_only))
      throw Error("trailpatch " + command + ": --" + slurm_only + " needs --slurm");
}

inline int PositiveOption(const ArgParser& args, const std::string& command, const char* name) {
  if (!args.Has(name)) return 0;
  const long long v = args.GetInt(name);
  if (v < 1)
    throw Error("trailpatch " + command + " --slurm: --" + name + " must be at least 1, got " + args.Get(name));
  return static_cast<int>(v);
}

// Everything but `shards` and the piece counts; sbatch must exist for --submit.
inline SlurmOptions SlurmOptionsFrom(const ArgParser& args, const std::string& command,
                                     const std::string& config, const std::string& out,
                                     const ExperimentOptions& eo) {
  if (args.Has("submit") && !args.Has("dry-run") && FindSbatch().empty()) throw Error(SbatchNotFoundMessage());
  SlurmOptions so;
  std::error_code ec;
  so.binary = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw Error("trailpatch " + command + " --slurm: cannot read /proc/self/exe: " + ec.message());
  so.config = std::filesystem::absolute(config).lexically_normal().string();
  so.out = std::filesystem::absolute(out).lexically_normal().string();
  while (so.out.size() > 1 && so.out.back() == '/') so.out.pop_back();
  so.array_throttle = PositiveOption(args, command, "array-throttle");
  so.partition = args.Get("partition");
  so.time = args.Get("time");
  so.cpus_per_task = PositiveOption(args, command, "cpus-per-task");
  so.threads = args.Has("threads") ? eo.threads : -1;
  so.profile = eo.profile;
  so.sbatch_args = args.GetAll("sbatch-arg");
  return so;
}

// Prints (--dry-run), writes, or writes and submits the plan; `summary` follows "wrote N scripts
// to DIR/slurm (", `progress` is the command that shows how far the jobs are.
inline int WriteOrSubmit(const ArgParser& args, const SlurmOptions& so, const std::string& summary,
                         const std::string& progress) {
  const bool submit = args.Has("submit"), dry_run = args.Has("dry-run");
  const SlurmPlan plan = MakeSlurmPlan(so);
  for (const std::string& n : plan.notes) std::printf("%s\n", n.c_str());
  if (dry_run) {
    for (const SlurmScript& s : plan.scripts) std::printf("==> %s <==\n%s\n", s.path.c_str(), s.text.c_str());
    std::printf("%s:\n", submit ? "would submit" : "would write the scripts above; to submit");
    for (const std::string& c : plan.commands) std::printf("  %s\n", c.c_str());
    return 0;
  }
  WriteSlurmScripts(plan);
  std::printf("slurm: wrote %zu scripts to %s/slurm (%s)\n", plan.scripts.size(), so.out.c_str(), summary.c_str());
  if (!submit) {
    std::printf("slurm: to submit, run (or sh %s/slurm/submit.sh):\n", so.out.c_str());
    for (const std::string& c : plan.commands) std::printf("  %s\n", c.c_str());
    return 0;
  }
  const std::vector<SlurmJob> jobs = SubmitSlurm(plan, RunCommand);
  for (const SlurmJob& j : jobs) std::printf("slurm: %-10s job %s\n", j.stage.c_str(), j.id.c_str());
  std::printf("slurm: %s job %s; progress: %s\n", jobs.back().stage.c_str(), jobs.back().id.c_str(),
              progress.c_str());
  return 0;
}

}  // namespace trailpatch
