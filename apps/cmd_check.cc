// `trailpatch check`: Table-I statistics against a committed baseline (exit 0 within, 1 moved,
// 2 bad input); --bless rewrites the baseline on purpose.
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "trailpatch/study/check.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

int RunCheck(int argc, char** argv) {
  ArgParser args("check", "--baseline DIR --current DIR [--tolerances TOL.json] [--bless]");
  args.AddRequired("baseline", "baseline directory (table1.json, thresholds.json)");
  args.AddRequired("current", "an experiment's output directory (or table1.json + thresholds.json)");
  args.AddOption("tolerances", "per-measure {\"abs\", \"rel\"} tolerances over the defaults");
  args.AddFlag("bless", "rewrite the baseline with the current statistics (previous kept as .bak)");
  args.AddFlag("all", "print every compared statistic, not only the moved ones");
  if (!args.Parse(argc, argv)) return 0;
  CheckOptions options = CheckOptions::Defaults();
  if (args.Has("tolerances")) options.UpdateFromJsonFile(args.Get("tolerances"));
  const std::string baseline = args.Get("baseline"), current = args.Get("current");

  if (args.Flag("bless")) {
    const std::string t1 = FindTable1(current), th = FindThresholds(current);
    bool had = std::filesystem::exists(baseline + "/table1.json") &&
               std::filesystem::exists(baseline + "/thresholds.json");
    if (had) {
      const CheckResult r = CheckAgainstBaseline(baseline, current, options);
      std::printf("check --bless: %d of %zu statistics change:\n%s", r.moved, r.rows.size(),
                  CheckTable(r, true).c_str());
    }
    MakeDirectories(baseline);
    AtomicWriteOptions keep;
    keep.keep_backup = true;
    WriteJsonFile(baseline + "/table1.json", ReadJsonFile(t1), keep);
    WriteJsonFile(baseline + "/thresholds.json", ReadJsonFile(th), keep);
    std::printf("check --bless: baseline %s rewritten from %s%s\n", baseline.c_str(), current.c_str(),
                had ? " (previous files kept as .bak)" : "");
    return 0;
  }

  const CheckResult r = CheckAgainstBaseline(baseline, current, options);
  if (args.Flag("all") || !r.ok()) std::printf("%s", CheckTable(r, !args.Flag("all")).c_str());
  std::printf("check: %zu statistics compared with %s: %s\n", r.rows.size(), baseline.c_str(),
              r.ok() ? "all within tolerance" : (std::to_string(r.moved) + " moved beyond tolerance").c_str());
  return r.ok() ? 0 : 1;
}

}  // namespace trailpatch
