// trailpatch accuracy: auto / human patches against the analytic truth of a synthetic recording.
#include <cstdio>

#include "commands.h"
#include "trailpatch/study/accuracy.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

int RunAccuracyCommand(int argc, char** argv) {
  ArgParser args("accuracy", "--recording DIR [--auto P.json] [--human H.json] [--json OUT.json] [--tau K]");
  args.AddRequired("recording", "a recording made by trailpatch synth (with its truth/ folder)");
  args.AddOption("auto", "output of trailpatch auto on it (its valid patches are evaluated)");
  args.AddOption("human", "output of trailpatch human on it (every fitted footstep patch)");
  args.AddOption("json", "write the statistics here (atomically)");
  args.AddOption("tau", "curvature threshold of the classes [1/m]", "2");
  if (!args.Parse(argc, argv)) return 0;
  if (!args.Has("auto") && !args.Has("human"))
    throw Error("trailpatch accuracy: nothing to evaluate: give --auto P.json and/or --human H.json");
  AccuracyOptions o;
  o.tau_per_m = args.GetDouble("tau");
  std::string why;
  if (!o.Check(&why)) throw Error("--tau: expected a number > 0, got '" + args.Get("tau") + "'");
  const AccuracyResult r = RunAccuracy(args.Get("recording"), args.Get("auto"), args.Get("human"), o);
  std::printf("%s", r.Markdown().c_str());
  if (args.Has("json")) {
    WriteJsonFile(args.Get("json"), r.ToJson(TRAILPATCH_VERSION));
    std::printf("accuracy: wrote %s\n", args.Get("json").c_str());
  }
  return 0;
}

}  // namespace trailpatch
