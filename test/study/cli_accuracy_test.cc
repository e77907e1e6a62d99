// `trailpatch accuracy` end to end: synth -> auto / human -> accuracy (table, byte-identical JSON),
// and bad input as one line naming the file and the field, exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>

#include "test_util.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

class CliAccuracy : public ::testing::Test {
 protected:
  // One 30-frame noise-free trail with auto (3 frames) and human outputs for the whole binary.
  static void SetUpTestSuite() {
    dir_ = new std::string(test::ScratchDir("cli_accuracy"));
    const std::string cli = test::CliPath();
    std::string log;
    ASSERT_EQ(test::RunCommand(cli + " synth --out " + Rec() + " --frames 30 --terrain rocks --no-noise --no-rgb --threads 2", &log), 0) << log;
    ASSERT_EQ(test::RunCommand(cli + " auto --recording " + Rec() + " --out " + *dir_ + "/p.json --frames 0,12,29 --threads 2", &log), 0) << log;
    ASSERT_EQ(test::RunCommand(cli + " human --recording " + Rec() + " --annotations " + Rec() +
                                   "/annotations/footsteps.json --out " + *dir_ + "/h.json --threads 2",
                               &log),
              0)
        << log;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Rec() { return *dir_ + "/trail"; }
  static std::string P() { return *dir_ + "/p.json"; }
  static std::string H() { return *dir_ + "/h.json"; }
  // Runs `trailpatch accuracy ARGS`, returns the exit status; output in *log.
  static int Accuracy(const std::string& args, std::string* log) {
    return test::RunCommand(test::CliPath() + " accuracy " + args, log);
  }
  // Expects exit 2 and exactly the one line `expected`.
  static void ExpectError(const std::string& args, const std::string& expected) {
    std::string log;
    EXPECT_EQ(Accuracy(args, &log), 2) << log;
    EXPECT_EQ(log, "error: " + expected + "\n");
  }
  // P.json with `edit` applied to its first valid patch, written to dir_/name; *field is that
  // patch's place in the file ("frames[F].patches[I]").
  static std::string EditedAuto(const std::string& name, const std::function<void(Json*)>& edit,
                                std::string* field) {
    Json p = ReadJsonFile(P());
    for (size_t f = 0; f < p["frames"].size(); ++f)
      for (size_t i = 0; i < p["frames"][f]["patches"].size(); ++i) {
        Json& patch = p["frames"][f]["patches"][i];
        if (patch["status"] != "valid") continue;
        edit(&patch);
        const std::string path = *dir_ + "/" + name;
        WriteJsonFile(path, p);
        *field = "frames[" + std::to_string(f) + "].patches[" + std::to_string(i) + "]";
        return path;
      }
    ADD_FAILURE() << "no valid patch in " << P();
    return "";
  }
  static std::string* dir_;
};
std::string* CliAccuracy::dir_ = nullptr;

TEST_F(CliAccuracy, PrintsTheTableAndWritesByteIdenticalJson) {
  std::string log;
  const std::string a1 = *dir_ + "/a1.json", a2 = *dir_ + "/a2.json";
  ASSERT_EQ(Accuracy("--recording " + Rec() + " --auto " + P() + " --human " + H() + " --json " + a1, &log), 0) << log;
  EXPECT_NE(log.find("| class | n | normal [deg] | DoNG [deg] | dkmin [1/m] | dkmax [1/m] | vertex [mm] |"),
            std::string::npos) << log;
  EXPECT_NE(log.find("| all |"), std::string::npos) << log;
  EXPECT_NE(log.find("| rock_top |"), std::string::npos) << log;
  EXPECT_NE(log.find("human ("), std::string::npos) << log;
  EXPECT_NE(log.find("| vertex [mm] | surface [mm] |"), std::string::npos) << log;
  ASSERT_EQ(Accuracy("--recording " + Rec() + " --auto " + P() + " --human " + H() + " --json " + a2, &log), 0) << log;
  EXPECT_EQ(ReadFileToString(a1), ReadFileToString(a2));

  const Json a = ReadJsonFile(a1);
  const Json p = ReadJsonFile(P()), h = ReadJsonFile(H());
  EXPECT_EQ(a["tool"], "trailpatch accuracy");
  EXPECT_EQ(a["input"]["content_hash"], p["input"]["content_hash"]);
  EXPECT_EQ(a["options"]["tau_per_m"], 2.0);
  // Every valid auto patch and every fitted footstep is evaluated (none skipped on this trail).
  const Json& all = a["auto"]["classes"]["all"];
  EXPECT_EQ(all["n"], p["summary"]["valid"]);
  EXPECT_EQ(a["auto"]["not_evaluated"].get<int>(),
            p["summary"]["patches_fitted"].get<int>() + p["summary"]["fit_failed"].get<int>() -
                p["summary"]["valid"].get<int>());
  EXPECT_EQ(a["human"]["classes"]["all"]["n"], h["summary"]["fitted"]);
  EXPECT_EQ(a["human"]["classes"]["all"]["n_valid"], h["summary"]["valid"]);
  EXPECT_GE(h["summary"]["fitted"].get<int>(), 1);
  int by_class = 0;
  for (const char* c : {"ground", "rock_top", "ridge", "gap", "saddle"}) by_class += a["auto"]["classes"][c]["n"].get<int>();
  EXPECT_EQ(by_class, all["n"].get<int>());
  for (const char* m : {"normal_deg", "dong_deg", "kmin_abs", "kmax_abs", "vertex_mm", "surface_mm"}) {
    const Json& s = all[m];
    EXPECT_LE(s["median"].get<double>(), s["p90"].get<double>()) << m;
    EXPECT_LE(s["p90"].get<double>(), s["max"].get<double>()) << m;
  }
  // A noise-free trail: the median patch is within a degree and a couple of millimetres.
  EXPECT_LT(all["normal_deg"]["median"].get<double>(), 1.0);
  EXPECT_LT(all["vertex_mm"]["median"].get<double>(), 2.0);

  // --tau changes the classes, not the "all" row.
  const std::string a3 = *dir_ + "/a3.json";
  ASSERT_EQ(Accuracy("--recording " + Rec() + " --auto " + P() + " --tau 50 --json " + a3, &log), 0) << log;
  const Json t = ReadJsonFile(a3);
  EXPECT_EQ(t["auto"]["classes"]["all"], all);
  EXPECT_GT(t["auto"]["classes"]["ground"]["n"].get<int>(), a["auto"]["classes"]["ground"]["n"].get<int>());
  EXPECT_TRUE(t["human"].is_null());
}

TEST_F(CliAccuracy, BadInputIsOneLineNamingTheFileAndField) {
  ExpectError("--recording " + Rec(), "trailpatch accuracy: nothing to evaluate: give --auto P.json and/or --human H.json");
  ExpectError("--recording " + Rec() + " --auto " + P() + " --tau -1", "--tau: expected a number > 0, got '-1'");
  ExpectError("--recording " + Rec() + " --auto " + *dir_ + "/nope.json", *dir_ + "/nope.json: cannot open file: No such file or directory");

  // A recording without truth/.
  namespace fs = std::filesystem;
  const std::string bare = *dir_ + "/bare";
  fs::create_directories(bare);
  for (const char* f : {"recording.json", "frames.csv", "imu.csv"}) fs::copy_file(Rec() + "/" + f, bare + "/" + f);
  fs::create_directory_symlink(fs::absolute(Rec() + "/depth"), bare + "/depth");
  ExpectError("--recording " + bare + " --auto " + P(),
              bare + ": the recording has no truth/ folder (the analytic truth comes from `trailpatch synth`)");

  // Patch files: a frame out of range, a malformed centre, another recording, invalid JSON.
  std::string field;
  const std::string far = EditedAuto("far.json", [](Json* p) { (*p)["frame"] = 30; }, &field);
  ExpectError("--recording " + Rec() + " --auto " + far,
              far + ": " + field + ".frame: frame 30 is out of range (the truth has 30 poses, frames 0..29)");
  const std::string flat = EditedAuto("flat.json", [](Json* p) { (*p)["center"] = {0.1, 0.2}; }, &field);
  ExpectError("--recording " + Rec() + " --auto " + flat,
              flat + ": " + field + ".center: expected an array of 3 numbers, got 2");
  Json other = ReadJsonFile(H());
  const std::string hash = other["input"]["content_hash"];
  other["input"]["content_hash"] = "sha256:" + std::string(64, '0');
  const std::string other_path = *dir_ + "/other.json";
  WriteJsonFile(other_path, other);
  ExpectError("--recording " + Rec() + " --human " + other_path,
              other_path + ": input.content_hash: made from another recording (sha256:" + std::string(64, '0') +
                  "; the recording has " + hash + ")");
  const std::string broken = *dir_ + "/broken.json";
  WriteFileAtomic(broken, "{\"tool\": \"trailpatch auto\",\n  \"frames\": [\n");
  std::string log;
  EXPECT_EQ(Accuracy("--recording " + Rec() + " --auto " + broken, &log), 2);
  EXPECT_EQ(log.rfind("error: " + broken + ":3: invalid JSON: parse error", 0), 0u) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
}

}  // namespace
}  // namespace trailpatch
