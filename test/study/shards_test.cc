#include "trailpatch/study/shards.h"
#include "trailpatch/study/sweep.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "test_util.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

// A small synthetic study, one footstep frame a piece (so 7 shards have work).
std::string WriteConfig(const std::string& dir, const Json& pipeline = Json::object()) {
  Json c = {{"recordings", {{{"name", "s"},
                             {"synth", {{"frames", 60}, {"seed", 3}, {"terrain", "rocks"},
                                        {"subjects", 2}, {"passes", 1}}}}}},
            {"seed", 1}, {"threads", 1}, {"scene", "off"}, {"piece_frames", 1}};
  if (!pipeline.empty()) c["pipeline"] = pipeline;
  WriteJsonFile(dir + "/config.json", c);
  return dir + "/config.json";
}

ExperimentOptions Quiet() {
  ExperimentOptions o;
  o.progress = false;
  o.version = "test";
  return o;
}

// Every output file but the data, the pieces and the timings, relative to `dir`.
std::vector<std::string> Outputs(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string f = fs::relative(e.path(), dir).string();
    if (f.rfind("data", 0) == 0 || f.rfind("pieces", 0) == 0) continue;
    if (f.find(".timings.json") != std::string::npos) continue;
    files.push_back(f);
  }
  std::sort(files.begin(), files.end());
  return files;
}

void RunAllStages(const std::string& config, const std::string& out, int n) {
  for (ExperimentStage s : {ExperimentStage::kHuman, ExperimentStage::kThresholds,
                            ExperimentStage::kAuto, ExperimentStage::kReport}) {
    if (!IsSharded(s)) {
      RunExperimentStage(config, out, Quiet(), s, {});
      continue;
    }
    for (int k = 0; k < n; ++k) RunExperimentStage(config, out, Quiet(), s, {k, n});
  }
}

// Moves the outputs (not the data) of a run to `to`.
void MoveOutputs(const std::string& out, const std::string& to) {
  for (const char* f : {"human", "auto", "thresholds.json", "report", "experiment.json", "pieces"}) {
    if (!fs::exists(out + "/" + f)) continue;
    fs::create_directories(to);
    fs::rename(out + "/" + f, to + "/" + f);
  }
}

class Shards : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::ScratchDir("shards"));
    config_ = new std::string(WriteConfig(*dir_));
    RunExperiment(*config_, *dir_ + "/out", Quiet());
    MoveOutputs(*dir_ + "/out", *dir_ + "/one");
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete config_;
  }
  void TearDown() override { MoveOutputs(out(), *dir_ + "/trash/" + std::to_string(++trash_)); }
  static std::string out() { return *dir_ + "/out"; }
  static void ExpectSameAsOneMachine(const std::string& what) {
    const std::string one = *dir_ + "/one";
    ASSERT_EQ(Outputs(out()), Outputs(one)) << what;
    ASSERT_GE(Outputs(one).size(), 10u);
    for (const std::string& f : Outputs(one))
      EXPECT_TRUE(ReadFileToString(out() + "/" + f) == ReadFileToString(one + "/" + f)) << what << ": " << f;
  }
  static std::string* dir_;
  static std::string* config_;
  static int trash_;
};
std::string* Shards::dir_ = nullptr;
std::string* Shards::config_ = nullptr;
int Shards::trash_ = 0;

TEST_F(Shards, JoinedOutputsOfAnyShardCountAreTheOneMachineBytes) {
  EXPECT_GE(ExperimentPieces(*config_, out(), Quiet(), ExperimentStage::kAuto), 7u);
  for (int n : {1, 2, 7}) {
    RunAllStages(*config_, out(), n);
    ExpectSameAsOneMachine("N = " + std::to_string(n));
    MoveOutputs(out(), *dir_ + "/trash/n" + std::to_string(n));
  }
}

// A preempted shard loses the piece it was writing; run again, it redoes only that one.
TEST_F(Shards, ARequeuedShardRedoesOnlyWhatWasLost) {
  RunAllStages(*config_, out(), 2);
  const std::string lost = out() + "/pieces/auto/s.0002.sqlite";
  ASSERT_TRUE(fs::exists(lost));
  fs::remove(lost);
  fs::remove(lost + ".done");
  EXPECT_NE(test::ErrorOf([&] { RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kReport, {}); })
                .find("cannot join the auto pieces: s.0002 (missing)"),
            std::string::npos);
  const StageRun again = RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kAuto, {0, 2});
  EXPECT_EQ(again.pieces_run, 1u);
  EXPECT_GE(again.pieces_skipped, 2u);
  EXPECT_EQ(RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kAuto, {1, 2}).pieces_run, 0u);
  RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kReport, {});
  ExpectSameAsOneMachine("after the requeue");
}

TEST_F(Shards, StatusReadsTheFiles) {
  for (int k = 0; k < 2; ++k) RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kHuman, {k, 2});
  std::map<std::string, std::map<std::string, int>> states;
  for (const PieceStatus& p : ExperimentStatus(*config_, out(), Quiet())) states[p.stage][p.state]++;
  EXPECT_GT(states["human"]["done"], 0);
  EXPECT_EQ(states["human"].size(), 1u);
  EXPECT_EQ(states["thresholds"]["missing"], 1);
  EXPECT_GT(states["auto"]["missing"], 0);
  WriteFileAtomic(out() + "/pieces/human/s.0001.json.failed", "frame 4 cannot be read\n");
  fs::remove(out() + "/pieces/human/s.0001.json.done");
  bool failed = false;
  for (const PieceStatus& p : ExperimentStatus(*config_, out(), Quiet()))
    if (p.piece == "s.0001" && p.stage == "human")
      failed = p.state == "failed" && p.detail == "frame 4 cannot be read";
  EXPECT_TRUE(failed);
}

TEST_F(Shards, BadInputIsAOneLineError) {
  EXPECT_EQ(test::ErrorOf([] { ParseShard("3/3"); }), "--shard: shard 3 is outside 0..2");
  EXPECT_EQ(test::ErrorOf([] { ParseShard("a/3"); }), "--shard: expected K/N with N >= 1 (e.g. 0/4), got 'a/3'");
  EXPECT_EQ(test::ErrorOf([] { ParseStage("merge"); }),
            "--stage: expected human, thresholds, auto or report, got 'merge'");
  EXPECT_EQ(test::ErrorOf([&] { RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kAuto, {0, 1}); }),
            out() + "/thresholds.json: missing: run --stage thresholds first");
  RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kHuman, {0, 2});
  const std::string missing =
      test::ErrorOf([&] { RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kThresholds, {}); });
  EXPECT_NE(missing.find("cannot join the human pieces: s.0001 (missing)"), std::string::npos) << missing;
  RunExperimentStage(*config_, out(), Quiet(), ExperimentStage::kHuman, {1, 2});
  // The config changed between the stages: the pieces' hashes show it.
  fs::create_directories(*dir_ + "/changed");
  const std::string changed = WriteConfig(*dir_ + "/changed", {{"max_seeds", 50}});
  const std::string stale = test::ErrorOf([&] {
    RunExperimentStage(changed, out(), Quiet(), ExperimentStage::kThresholds, {});
  });
  EXPECT_NE(stale.find("made from other inputs"), std::string::npos) << stale;
}

// Each grid point is the experiment with that point's thresholds (the human stage shared): its
// Table I equals a one-machine run of the point's config, byte for byte.
TEST_F(Shards, SweepPointsAreTheExperimentWithTheirThresholds) {
  const std::vector<SweepAxis> grid = ParseSweepGrid("dong_max_deg=25:35:10,kmax_max=19.7");
  ASSERT_EQ(grid.size(), 2u);
  EXPECT_EQ(grid[0].values, (std::vector<double>{25, 35}));
  const std::string sweep = *dir_ + "/sweep";
  const SweepResult r = RunSweep(*config_, grid, sweep, Quiet());
  ASSERT_EQ(r.points.size(), 2u);
  const Json summary = ReadJsonFile(sweep + "/sweep.json");
  ASSERT_EQ(summary["points"].size(), 2u);
  EXPECT_EQ(summary["points"][1]["thresholds"]["dong_max_deg"], 35.0);
  EXPECT_TRUE(summary["points"][0]["distance_to_man"]["kmin"].contains("wasserstein"));
  EXPECT_NE(r.table_md.find("| p001 | 35.00 | 19.70 |"), std::string::npos) << r.table_md;
  const std::string alone = *dir_ + "/sweep_p001_alone";
  RunExperiment(sweep + "/points/p001/config.json", alone, Quiet());
  EXPECT_TRUE(ReadFileToString(alone + "/report/table1.json") ==
              ReadFileToString(sweep + "/points/p001/report/table1.json"));
  EXPECT_EQ(ReadJsonFile(sweep + "/points/p001/experiment.json")["thresholds_used"]["dong_max_deg"], 35.0);
}

TEST(Sweep, BadGridIsAOneLineError) {
  EXPECT_EQ(test::ErrorOf([] { ParseSweepGrid("phi=1:2:1"); }),
            "--grid: 'phi': expected one of don_max_deg, dong_max_deg, kmin_min, kmax_max");
  EXPECT_EQ(test::ErrorOf([] { ParseSweepGrid("don_max_deg=20:10:5"); }),
            "--grid: 'don_max_deg=20:10:5': expected lo <= hi and step > 0");
  EXPECT_EQ(test::ErrorOf([] { ParseSweepGrid("don_max_deg=a"); }),
            "--grid: 'don_max_deg=a': expected a number, got 'a'");
  EXPECT_EQ(test::ErrorOf([] { ParseSweepGrid("don_max_deg=1,don_max_deg=2"); }),
            "--grid: 'don_max_deg' given twice");
}

}  // namespace
}  // namespace trailpatch
