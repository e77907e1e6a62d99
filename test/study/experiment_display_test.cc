// experiment with "scene": "on" and no display fails before any work (README "experiment"):
// run with DISPLAY unset, not under xvfb-run. And the one scene-mode parse report and experiment
// share.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "test_util.h"
#include "trailpatch/study/experiment.h"
#include "trailpatch/study/report.h"
#include "trailpatch/util/atomic_file.h"

namespace trailpatch {
namespace {

TEST(SceneMode, ParsesItsOwnNamesOnly) {
  for (SceneMode m : {SceneMode::kAuto, SceneMode::kOn, SceneMode::kOff}) {
    SceneMode parsed = m == SceneMode::kOff ? SceneMode::kOn : SceneMode::kOff;
    EXPECT_TRUE(ParseSceneMode(SceneModeName(m), &parsed));
    EXPECT_EQ(parsed, m);
  }
  SceneMode kept = SceneMode::kOff;
  EXPECT_FALSE(ParseSceneMode("yes", &kept));
  EXPECT_FALSE(ParseSceneMode("On", &kept));
  EXPECT_EQ(kept, SceneMode::kOff);
}

TEST(Experiment, SceneOnWithoutADisplayFailsBeforeAnyWork) {
  ::unsetenv("DISPLAY");
  const std::string dir = test::ScratchDir("experiment_no_display");
  const std::string config = dir + "/config.json";
  WriteFileAtomic(config,
                  R"({"name": "no display", "scene": "on",
                      "recordings": [{"name": "a", "synth": {"frames": 30, "seed": 1}}]})");
  const std::string out = dir + "/out";
  ExperimentOptions o;
  o.progress = false;
  const std::string what = test::ErrorOf([&] { RunExperiment(config, out, o); });
  EXPECT_NE(what.find("cannot open a display"), std::string::npos) << what;
  EXPECT_NE(what.find("DISPLAY=unset"), std::string::npos) << what;
  // Nothing was generated or computed: not even the output folder exists.
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace trailpatch
