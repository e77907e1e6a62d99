// `trailpatch check` against the committed baselines (made by `trailpatch check --bless` from
// `trailpatch experiment datasets/synth_ci.json`): reports/baseline for the default (accurate)
// profile, reports/baseline-paper for `--profile paper` (the paper's method, so Table I of the
// paper stays reproducible): the unchanged pipeline passes both; a
// proposed threshold (phi_g 35 -> 5 deg via the config's "thresholds") and a changed fit option
// (neighbourhood radius 10 -> 6 cm) fail, and the table names what moved; bad input exits 2 with
// one line naming the file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

const std::string kBaseline = std::string(TRAILPATCH_SOURCE_DIR) + "/reports/baseline";
const std::string kPaperBaseline = std::string(TRAILPATCH_SOURCE_DIR) + "/reports/baseline-paper";

// datasets/synth_ci.json with the scene off (no display needed; the scene changes no statistic)
// and `extra` merged in, written into dir/config.json.
std::string Config(const std::string& dir, const Json& extra) {
  Json c = ReadJsonFile(std::string(TRAILPATCH_SOURCE_DIR) + "/datasets/synth_ci.json");
  c["scene"] = "off";
  for (const auto& [k, v] : extra.items()) c[k] = v;
  const std::string path = dir + "/config.json";
  WriteJsonFile(path, c);
  return path;
}

int Experiment(const std::string& config, const std::string& out, const std::string& extra = "") {
  std::string log;
  const int rc = test::RunCommand(
      test::CliPath() + " experiment " + config + " --out " + out + " " + extra, &log);
  EXPECT_EQ(rc, 0) << log;
  return rc;
}

int Check(const std::string& current, std::string* out, const std::string& extra = "",
          const std::string& baseline = kBaseline) {
  return test::RunCommand(test::CliPath() + " check --baseline " + baseline + " --current " +
                              current + " " + extra,
                          out);
}

TEST(CheckBaseline, TheUnchangedPipelinePasses) {
  const std::string dir = test::ScratchDir("check_unchanged");
  ASSERT_EQ(Experiment(Config(dir, Json::object()), dir + "/exp"), 0);
  std::string out;
  EXPECT_EQ(Check(dir + "/exp", &out), 0) << out;
  EXPECT_NE(out.find("all within tolerance"), std::string::npos) << out;
  EXPECT_EQ(Check(dir + "/exp", &out, "--all"), 0) << out;
  EXPECT_NE(out.find("dong_deg"), std::string::npos) << out;
}

TEST(CheckBaseline, ThePaperProfilePassesItsOwnBaselineAndNotTheDefaults) {
  const std::string dir = test::ScratchDir("check_paper");
  ASSERT_EQ(Experiment(Config(dir, Json::object()), dir + "/exp", "--profile paper"), 0);
  std::string out;
  EXPECT_EQ(Check(dir + "/exp", &out, "", kPaperBaseline), 0) << out;
  EXPECT_NE(out.find("all within tolerance"), std::string::npos) << out;
  // The two profiles measure different patches: the paper's Table I is not the default's.
  EXPECT_EQ(Check(dir + "/exp", &out), 1) << out;
  EXPECT_NE(out.find("MOVED"), std::string::npos) << out;
  // The profile named in the config works the same as --profile; a conflict is one line.
  ASSERT_EQ(Experiment(Config(dir, {{"pipeline", {{"profile", "paper"}}}}), dir + "/exp2"), 0);
  EXPECT_EQ(Check(dir + "/exp2", &out, "", kPaperBaseline), 0) << out;
  std::string log;
  EXPECT_EQ(test::RunCommand(test::CliPath() + " experiment " + dir + "/config.json --out " + dir +
                                 "/exp3 --profile accurate",
                             &log),
            2)
      << log;
  EXPECT_NE(log.find("pipeline.profile"), std::string::npos) << log;
  EXPECT_NE(log.find("--profile"), std::string::npos) << log;
}

TEST(CheckBaseline, AProposedDongThresholdFailsAndNamesTheStatistics) {
  const std::string dir = test::ScratchDir("check_threshold");
  Json t = ReadJsonFile(kBaseline + "/thresholds.json");
  Json proposed = {{"don_max_deg", t["don_max_deg"]}, {"dong_max_deg", 5.0},
                   {"kmin_min", t["kmin_min"]}, {"kmax_max", t["kmax_max"]}};
  WriteJsonFile(dir + "/phi_g.json", proposed);
  ASSERT_EQ(Experiment(Config(dir, {{"thresholds", "phi_g.json"}}), dir + "/exp"), 0);
  std::string out;
  EXPECT_EQ(Check(dir + "/exp", &out), 1) << out;
  EXPECT_NE(out.find("MOVED"), std::string::npos) << out;
  // The auto DoNG row moves (its maximum can no longer pass 5 deg); the human rows do not.
  bool auto_dong = false, man_moved = false;
  std::istringstream lines(out);
  for (std::string l; std::getline(lines, l);) {
    if (l.find("MOVED") == std::string::npos) continue;
    if (l.rfind("dong_deg", 0) == 0 && l.find(" auto ") != std::string::npos) auto_dong = true;
    if (l.find(" man ") != std::string::npos) man_moved = true;
  }
  EXPECT_TRUE(auto_dong) << out;
  EXPECT_FALSE(man_moved) << out;
  // A tolerance file wide enough for DoNG: no DoNG statistic is reported as moved any more.
  WriteJsonFile(dir + "/wide.json", {{"dong_deg", {{"abs", 1e6}}}});
  Check(dir + "/exp", &out, "--tolerances " + dir + "/wide.json");
  std::istringstream again(out);
  for (std::string l; std::getline(again, l);)
    EXPECT_FALSE(l.rfind("dong_deg", 0) == 0 && l.find("MOVED") != std::string::npos) << l;
}

TEST(CheckBaseline, AChangedFitOptionFails) {
  const std::string dir = test::ScratchDir("check_fit_option");
  ASSERT_EQ(Experiment(Config(dir, {{"pipeline", {{"neighbourhood", {{"radius_m", 0.06}}}}}}),
                       dir + "/exp"),
            0);
  std::string out;
  EXPECT_EQ(Check(dir + "/exp", &out), 1) << out;
  EXPECT_NE(out.find("MOVED"), std::string::npos) << out;
}

TEST(CheckBaseline, BadInputExitsTwoWithOneLineNamingTheFile) {
  const std::string dir = test::ScratchDir("check_bad");
  std::string out;
  EXPECT_EQ(Check(dir + "/nothing_here", &out), 2) << out;
  EXPECT_NE(out.find("nothing_here"), std::string::npos) << out;
  EXPECT_NE(out.find("table1.json"), std::string::npos) << out;
  WriteJsonFile(dir + "/tol.json", {{"dong", {{"abs", 1.0}}}});
  EXPECT_EQ(Check(kBaseline, &out, "--tolerances " + dir + "/tol.json"), 2) << out;
  EXPECT_NE(out.find("tol.json"), std::string::npos) << out;
  EXPECT_NE(out.find("dong"), std::string::npos) << out;
  WriteJsonFile(dir + "/tol2.json", {{"kmin.median", {{"abs", 1.0}}}});
  EXPECT_EQ(Check(kBaseline, &out, "--tolerances " + dir + "/tol2.json"), 2) << out;
  // A current table1.json without a field the comparison reads: the line names the file and the
  // dotted field.
  const std::string current = test::ScratchDir("check_bad_current");
  Json table = ReadJsonFile(kBaseline + "/table1.json");
  table["dropped"].erase("dropped_fraction");
  WriteJsonFile(current + "/table1.json", table);
  WriteJsonFile(current + "/thresholds.json", ReadJsonFile(kBaseline + "/thresholds.json"));
  EXPECT_EQ(Check(current, &out), 2) << out;
  EXPECT_NE(out.find(current + "/table1.json"), std::string::npos) << out;
  EXPECT_NE(out.find("dropped.dropped_fraction"), std::string::npos) << out;
  EXPECT_NE(out.find("missing"), std::string::npos) << out;
  table["dropped"]["dropped_fraction"] = "high";
  WriteJsonFile(current + "/table1.json", table);
  EXPECT_EQ(Check(current, &out), 2) << out;
  EXPECT_NE(out.find("expected a number"), std::string::npos) << out;
  // The baseline against itself is trivially within.
  EXPECT_EQ(Check(kBaseline, &out), 0) << out;
}

}  // namespace
}  // namespace trailpatch
