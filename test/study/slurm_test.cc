// study/slurm.h: the batch scripts and sbatch commands of `experiment --slurm`, as known answers
// (the #SBATCH lines, the array spec and its throttle, the afterok chain, the one-line errors),
// and the submission through a fake sbatch. The real cluster: test/slurm/slurm_experiment_test.sh.
#include <gtest/gtest.h>

#include <sstream>

#include "test_util.h"
#include "trailpatch/study/slurm.h"
#include "trailpatch/util/atomic_file.h"

namespace trailpatch {
namespace {

SlurmOptions Options() {
  SlurmOptions o;
  o.binary = "/opt/tp/bin/trailpatch";
  o.config = "/data/study/config.json";
  o.out = "/scratch/run1";
  o.shards = 8;
  return o;
}

std::vector<std::string> Lines(const std::string& text, const std::string& prefix = "") {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.compare(0, prefix.size(), prefix) == 0) out.push_back(line);
  return out;
}

using Strings = std::vector<std::string>;

TEST(Slurm, FourScriptsInOrderHumanAndAutoArrays) {
  const SlurmPlan p = MakeSlurmPlan(Options());
  ASSERT_EQ(p.scripts.size(), 4u);
  EXPECT_EQ(p.scripts[0].stage, "human");
  EXPECT_EQ(p.scripts[1].stage, "thresholds");
  EXPECT_EQ(p.scripts[2].stage, "auto");
  EXPECT_EQ(p.scripts[3].stage, "report");
  EXPECT_TRUE(p.scripts[0].array);
  EXPECT_FALSE(p.scripts[1].array);
  EXPECT_TRUE(p.scripts[2].array);
  EXPECT_FALSE(p.scripts[3].array);
  EXPECT_EQ(p.scripts[0].path, "/scratch/run1/slurm/human.sbatch");
  EXPECT_EQ(p.scripts[3].path, "/scratch/run1/slurm/report.sbatch");
  EXPECT_TRUE(p.notes.empty());
}

TEST(Slurm, HumanArrayScriptKnownAnswer) {
  const SlurmPlan p = MakeSlurmPlan(Options());
  const std::string& t = p.scripts[0].text;
  EXPECT_EQ(t.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_EQ(Lines(t, "#SBATCH"), (Strings{"#SBATCH --job-name=trailpatch-human",
                                          "#SBATCH --output=/scratch/run1/slurm/human-%A_%a.log",
                                          "#SBATCH --array=0-7"}));
  EXPECT_EQ(Lines(t, "exec"), (Strings{"exec /opt/tp/bin/trailpatch experiment /data/study/config.json "
                                       "--out /scratch/run1 --stage human --shard \"$SLURM_ARRAY_TASK_ID/8\""}));
}

TEST(Slurm, OneStepScriptsHaveNoArrayAndOneLogPerJob) {
  const SlurmPlan p = MakeSlurmPlan(Options());
  EXPECT_EQ(Lines(p.scripts[1].text, "#SBATCH"),
            (Strings{"#SBATCH --job-name=trailpatch-thresholds",
                     "#SBATCH --output=/scratch/run1/slurm/thresholds-%j.log"}));
  EXPECT_EQ(Lines(p.scripts[3].text, "exec"),
            (Strings{"exec /opt/tp/bin/trailpatch experiment /data/study/config.json --out /scratch/run1 "
                     "--stage report"}));
}

TEST(Slurm, OptionsBecomeSbatchLinesAndThreads) {
  SlurmOptions o = Options();
  o.shards = 3;
  o.array_throttle = 2;
  o.partition = "short";
  o.time = "1:30:00";
  o.cpus_per_task = 4;
  o.threads = 9;  // --cpus-per-task wins: the task has 4 CPUs.
  o.profile = "paper";
  o.sbatch_args = {"--mem=8G", "--account=geo lab"};
  const SlurmPlan p = MakeSlurmPlan(o);
  EXPECT_EQ(Lines(p.scripts[2].text, "#SBATCH"),
            (Strings{"#SBATCH --job-name=trailpatch-auto", "#SBATCH --output=/scratch/run1/slurm/auto-%A_%a.log",
                     "#SBATCH --array=0-2%2", "#SBATCH --partition=short", "#SBATCH --time=1:30:00",
                     "#SBATCH --cpus-per-task=4", "#SBATCH --mem=8G", "#SBATCH --account=geo lab"}));
  EXPECT_EQ(Lines(p.scripts[2].text, "exec"),
            (Strings{"exec /opt/tp/bin/trailpatch experiment /data/study/config.json --out /scratch/run1 "
                     "--stage auto --shard \"$SLURM_ARRAY_TASK_ID/3\" --threads 4 --profile paper"}));
  EXPECT_EQ(Lines(p.scripts[1].text, "#SBATCH --cpus"), (Strings{"#SBATCH --cpus-per-task=4"}));
  EXPECT_EQ(Lines(p.scripts[1].text, "#SBATCH --array"), Strings{});
}

TEST(Slurm, ThreadsPassedWithoutCpusPerTask) {
  SlurmOptions o = Options();
  o.threads = 2;
  EXPECT_EQ(Lines(MakeSlurmPlan(o).scripts[3].text, "exec"),
            (Strings{"exec /opt/tp/bin/trailpatch experiment /data/study/config.json --out /scratch/run1 "
                     "--stage report --threads 2"}));
}

TEST(Slurm, PathsAreShellQuoted) {
  SlurmOptions o = Options();
  o.config = "/data/my study/it's.json";
  EXPECT_EQ(Lines(MakeSlurmPlan(o).scripts[1].text, "exec"),
            (Strings{"exec /opt/tp/bin/trailpatch experiment '/data/my study/it'\\''s.json' --out "
                     "/scratch/run1 --stage thresholds"}));
}

TEST(Slurm, PrintedCommandsChainAfterok) {
  EXPECT_EQ(MakeSlurmPlan(Options()).commands,
            (Strings{"human=$(sbatch --parsable /scratch/run1/slurm/human.sbatch)",
                     "thresholds=$(sbatch --parsable --dependency=afterok:$human /scratch/run1/slurm/thresholds.sbatch)",
                     "auto=$(sbatch --parsable --dependency=afterok:$thresholds /scratch/run1/slurm/auto.sbatch)",
                     "report=$(sbatch --parsable --dependency=afterok:$auto /scratch/run1/slurm/report.sbatch)",
                     "echo \"report job: $report\""}));
}

TEST(Slurm, SubmitChainsTheJobIds) {
  const SlurmPlan p = MakeSlurmPlan(Options());
  std::vector<Strings> calls;
  int next = 100;
  const std::vector<SlurmJob> jobs = SubmitSlurm(p, [&](const Strings& argv) {
    calls.push_back(argv);
    const int id = next++;
    return std::to_string(id) + (id == 102 ? ";cluster\n" : "\n");  // --parsable on a federation.
  });
  ASSERT_EQ(calls.size(), 4u);
  EXPECT_EQ(calls[0], (Strings{"sbatch", "--parsable", "/scratch/run1/slurm/human.sbatch"}));
  EXPECT_EQ(calls[1], (Strings{"sbatch", "--parsable", "--dependency=afterok:100",
                               "/scratch/run1/slurm/thresholds.sbatch"}));
  EXPECT_EQ(calls[2], (Strings{"sbatch", "--parsable", "--dependency=afterok:101",
                               "/scratch/run1/slurm/auto.sbatch"}));
  EXPECT_EQ(calls[3], (Strings{"sbatch", "--parsable", "--dependency=afterok:102",
                               "/scratch/run1/slurm/report.sbatch"}));
  ASSERT_EQ(jobs.size(), 4u);
  EXPECT_EQ(jobs[1].stage, "thresholds");
  EXPECT_EQ(jobs[1].id, "101");
  EXPECT_EQ(jobs[3].id, "103");
}

TEST(Slurm, SubmitWithoutAnIdNamesTheStageAndWhatWasSubmitted) {
  const SlurmPlan p = MakeSlurmPlan(Options());
  int n = 0;
  EXPECT_EQ(test::ErrorOf([&] {
              SubmitSlurm(p, [&](const Strings&) { return ++n == 1 ? std::string("7\n") : std::string("oops\n"); });
            }),
            "trailpatch experiment --slurm: sbatch gave no job id for thresholds (got 'oops'); "
            "already submitted: human 7");
}

TEST(Slurm, MoreShardsThanPiecesSaysSoInOneLine) {
  SlurmOptions o = Options();
  o.human_pieces = 8;
  o.auto_pieces = 5;
  EXPECT_EQ(MakeSlurmPlan(o).notes,
            (Strings{"slurm: --shards 8 is more than the 5 auto pieces: 3 of its tasks will have nothing to do"}));
  o.human_pieces = 1;
  EXPECT_EQ(MakeSlurmPlan(o).notes,
            (Strings{"slurm: --shards 8 is more than the 1 human and 5 auto pieces: their arrays' extra "
                     "tasks will have nothing to do"}));
  o.human_pieces = o.auto_pieces = 8;
  EXPECT_TRUE(MakeSlurmPlan(o).notes.empty());
}

TEST(Slurm, ErrorsAreOneLine) {
  auto error = [](const std::function<void(SlurmOptions&)>& edit) {
    SlurmOptions o = Options();
    edit(o);
    return test::ErrorOf([&] { MakeSlurmPlan(o); });
  };
  EXPECT_EQ(error([](SlurmOptions& o) { o.shards = 0; }),
            "trailpatch experiment --slurm: --shards must be at least 1, got 0");
  EXPECT_EQ(error([](SlurmOptions& o) { o.array_throttle = -1; }),
            "trailpatch experiment --slurm: --array-throttle must be at least 1, got -1");
  EXPECT_EQ(error([](SlurmOptions& o) { o.out = "run1"; }),
            "trailpatch experiment --slurm: --out must be an absolute path, got 'run1'");
  EXPECT_EQ(error([](SlurmOptions& o) { o.config = "c.json"; }),
            "trailpatch experiment --slurm: CONFIG must be an absolute path, got 'c.json'");
  EXPECT_EQ(error([](SlurmOptions& o) { o.out = "/a b"; }),
            "trailpatch experiment --slurm: --out '/a b' holds whitespace, which an #SBATCH --output line cannot");
  EXPECT_EQ(error([](SlurmOptions& o) { o.sbatch_args = {"--mem=1G\n#SBATCH --x"}; }),
            "trailpatch experiment --slurm: --sbatch-arg '--mem=1G...' holds a newline");
  EXPECT_EQ(error([](SlurmOptions& o) { o.sbatch_args = {"mem=1G"}; }),
            "trailpatch experiment --slurm: --sbatch-arg 'mem=1G' is not an option (expected e.g. --mem=4G)");
}

TEST(Slurm, WritesTheScriptsAndSubmitSh) {
  SlurmOptions o = Options();
  o.out = test::ScratchDir("slurm_write");
  const SlurmPlan p = MakeSlurmPlan(o);
  WriteSlurmScripts(p);
  for (const SlurmScript& s : p.scripts) EXPECT_EQ(ReadFileToString(s.path), s.text);
  const std::string sh = ReadFileToString(o.out + "/slurm/submit.sh");
  for (const std::string& c : p.commands) EXPECT_NE(sh.find(c + "\n"), std::string::npos) << c;
}

TEST(Slurm, ShellQuote) {
  EXPECT_EQ(ShellQuote("/a/b-c_d.json"), "/a/b-c_d.json");
  EXPECT_EQ(ShellQuote(""), "''");
  EXPECT_EQ(ShellQuote("a b"), "'a b'");
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(ShellQuote("$HOME"), "'$HOME'");
}

TEST(Slurm, RunCommandReturnsStdoutAndFailsInOneLine) {
  EXPECT_EQ(RunCommand({"sh", "-c", "echo 42; echo noise >&2"}), "42\n");
  EXPECT_EQ(test::ErrorOf([] { RunCommand({"sh", "-c", "echo first >&2; echo 'no such partition' >&2; exit 3"}); }),
            "sh -c 'echo first >&2; echo '\\''no such partition'\\'' >&2; exit 3': exit status 3: no such partition");
}

TEST(Slurm, SbatchNotFoundMessage) {
  EXPECT_EQ(SbatchNotFoundMessage(),
            "--submit: sbatch not found (install Debian's slurm-client, or run the stages by hand: "
            "README \"Running on a cluster\")");
}

// `sweep --slurm`: an array over the grid points, then the summary, afterok.
TEST(Slurm, SweepPlanIsAPointsArrayThenTheSummary) {
  SlurmOptions o = Options();
  o.sweep_grid = "dong_max_deg=20:40:5,don_max_deg=10:20:5";
  o.shards = 15;
  o.cpus_per_task = 2;
  const SlurmPlan p = MakeSlurmPlan(o);
  ASSERT_EQ(p.scripts.size(), 2u);
  EXPECT_EQ(p.scripts[0].stage, "points");
  EXPECT_TRUE(p.scripts[0].array);
  EXPECT_EQ(p.scripts[1].stage, "summary");
  EXPECT_EQ(Lines(p.scripts[0].text, "#SBATCH --array"), (Strings{"#SBATCH --array=0-14"}));
  EXPECT_EQ(Lines(p.scripts[0].text, "exec"),
            (Strings{"exec /opt/tp/bin/trailpatch sweep /data/study/config.json --grid "
                     "dong_max_deg=20:40:5,don_max_deg=10:20:5 --out /scratch/run1 --point "
                     "\"$SLURM_ARRAY_TASK_ID\" --threads 2"}));
  EXPECT_EQ(Lines(p.scripts[1].text, "exec"),
            (Strings{"exec /opt/tp/bin/trailpatch sweep /data/study/config.json --grid "
                     "dong_max_deg=20:40:5,don_max_deg=10:20:5 --out /scratch/run1 --summary --threads 2"}));
  ASSERT_EQ(p.commands.size(), 3u);
  EXPECT_EQ(p.commands[1], "summary=$(sbatch --parsable --dependency=afterok:$points /scratch/run1/slurm/summary.sbatch)");
  EXPECT_EQ(p.commands[2], "echo \"summary job: $summary\"");
}

}  // namespace
}  // namespace trailpatch
