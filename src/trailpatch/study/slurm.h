// Slurm as the engine of a staged experiment (study/shards.h; README "Running on a cluster"):
// `trailpatch experiment CONFIG --out DIR --slurm --shards N` writes DIR/slurm/, one batch script
// per stage, and either prints the sbatch commands that chain them or submits them:
//   human.sbatch       job array 0..N-1 (%M with a throttle): --stage human --shard $TASK/N
//   thresholds.sbatch  one job, afterok the human array
//   auto.sbatch        job array 0..N-1, afterok thresholds
//   report.sbatch      one job, afterok the auto array
// The scripts hold absolute paths (the trailpatch binary, CONFIG, DIR) and no scheduler state:
// what is done is read from the pieces' files, so resubmitting redoes only what was lost.
// Plain data in, plain data out; SubmitSlurm runs sbatch through a caller-given runner.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace trailpatch {

struct SlurmOptions {
  std::string binary;  // Absolute path of the trailpatch binary the jobs run.
  std::string config;  // Absolute CONFIG.json.
  std::string out;     // Absolute DIR; the scripts go to DIR/slurm.
  int shards = 1;      // N: tasks of each job array.
  int array_throttle = 0;  // M > 0: at most M tasks of an array at once (--array=0-(N-1)%M).
  std::string partition, time;  // #SBATCH --partition / --time when not empty.
  int cpus_per_task = 0;        // > 0: #SBATCH --cpus-per-task=C and trailpatch --threads C.
  int threads = -1;             // trailpatch --threads when cpus_per_task is 0 (-1: not passed).
  std::string profile;          // trailpatch --profile when not empty.
  std::vector<std::string> sbatch_args;  // One "#SBATCH ARG" line each, after the others.
  // Pieces per sharded stage (ExperimentPieces), for the note when N exceeds them; 0: unknown.
  size_t human_pieces = 0, auto_pieces = 0;
  // Not empty: the plan is `trailpatch sweep --grid GRID`'s instead: points.sbatch, an array of
  // `shards` tasks (one grid point each, --point K), then summary.sbatch afterok (--summary).
  std::string sweep_grid;

  // One-line errors: relative paths, N < 1, a negative throttle or C, whitespace or newlines
  // where an #SBATCH line cannot hold them.
  void Check() const;
};

struct SlurmScript {
  std::string stage;  // human, thresholds, auto, report (the order they run in); sweep: points, summary.
  std::string path;   // DIR/slurm/STAGE.sbatch.
  std::string text;
  bool array = false;
};

struct SlurmPlan {
  std::vector<SlurmScript> scripts;  // In submission order.
  // The commands a user runs, in order, each job's id in a shell variable named after its stage:
  //   human=$(sbatch --parsable DIR/slurm/human.sbatch)
  //   thresholds=$(sbatch --parsable --dependency=afterok:$human DIR/slurm/thresholds.sbatch) ...
  std::vector<std::string> commands;
  std::vector<std::string> notes;  // One line each: N larger than a stage's pieces (at most one).
};

// Throws Check()'s errors.
SlurmPlan MakeSlurmPlan(const SlurmOptions& options);

// Writes the scripts (atomically; DIR/slurm is created).
void WriteSlurmScripts(const SlurmPlan& plan);

// The argv of `sbatch --parsable [--dependency=afterok:PREV] SCRIPT` for script i, PREV the
// previous script's job id (ignored for i == 0).
std::vector<std::string> SbatchCommand(const SlurmPlan& plan, size_t i, const std::string& previous_id);

struct SlurmJob {
  std::string stage, id;
};
// Submits the scripts in order, each afterok the one before. `run` runs an argv and returns its
// stdout, throwing on failure; sbatch --parsable prints "ID" or "ID;CLUSTER". A reply without an
// id is a one-line error naming the stage and the jobs already submitted.
std::vector<SlurmJob> SubmitSlurm(const SlurmPlan& plan,
                                  const std::function<std::string(const std::vector<std::string>&)>& run);

// `sbatch` on PATH (its path, or empty).
std::string FindSbatch();
// The one-line error when it is not: names Debian's slurm-client and the README section.
std::string SbatchNotFoundMessage();
// Runs argv (no shell) and returns its stdout; a one-line error with its exit status and stderr's
// last line when it fails.
std::string RunCommand(const std::vector<std::string>& argv);

// A word for a POSIX shell: as is when safe, else in single quotes.
std::string ShellQuote(const std::string& word);

}  // namespace trailpatch
