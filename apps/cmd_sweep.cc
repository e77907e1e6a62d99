// trailpatch sweep CONFIG.json --grid KEY=LO:HI:STEP[,KEY=...] --out DIR [--point K | --summary]
// The experiment at every point of a grid of thresholds, the human stage shared (study/sweep.h).
#include <cstdio>
#include <string>

#include "commands.h"
#include "slurm_args.h"
#include "trailpatch/study/sweep.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/error.h"

namespace trailpatch {

int RunSweepCommand(int argc, char** argv) {
  ArgParser args("sweep", "CONFIG.json --grid dong_max_deg=20:40:5,don_max_deg=10:20:5 --out DIR");
  args.SetPositionals(1, 1, "CONFIG.json: an experiment config (README \"Table I\")");
  args.AddRequired("grid", "thresholds to vary: KEY=LO:HI:STEP or KEY=VALUE, comma-separated "
                   "(keys don_max_deg, dong_max_deg, kmin_min, kmax_max)");
  args.AddRequired("out", "output directory (base/, points/pNNN/, sweep.md, sweep.csv, sweep.json)");
  AddExperimentOptions(&args);
  args.AddOption("point", "run only this grid point (a cluster array task); no summary");
  args.AddFlag("summary", "only write the summary (every point must be done)");
  args.AddFlag("points", "print the number of grid points");
  args.AddFlag("slurm", "write Slurm batch scripts to DIR/slurm: a job array over the grid points, "
               "then the summary; print the sbatch commands");
  AddSlurmOptions(&args);
  if (!args.Parse(argc, argv)) return 0;
  const ExperimentOptions o = ExperimentOptionsFrom(args);
  const std::vector<SweepAxis> grid = ParseSweepGrid(args.Get("grid"));
  const std::string config = args.positionals()[0], out = args.Get("out");
  if (args.Has("slurm")) {
    for (const char* refused : {"point", "summary", "points"})
      if (args.Has(refused)) throw Error(std::string("trailpatch sweep: --slurm cannot be given with --") + refused);
    SlurmOptions so = SlurmOptionsFrom(args, "sweep", config, out, o);
    so.sweep_grid = args.Get("grid");
    so.shards = static_cast<int>(SweepPoints(grid, out).size());
    so.Check();
    return WriteOrSubmit(args, so, std::to_string(so.shards) + " grid points",
                         "ls " + so.out + "/points/*/report/table1.json");
  }
  RefuseSlurmOptionsWithoutSlurm(args, "sweep");
  if (args.Has("points")) {
    std::printf("%zu\n", SweepPoints(grid, args.Get("out")).size());
    return 0;
  }
  if (args.Has("point") && args.Has("summary")) throw Error("trailpatch sweep: give --point or --summary, not both");
  int point = -1;
  if (args.Has("point")) {
    const long long p = args.GetInt("point");
    if (p < 0) throw Error("trailpatch sweep: --point must be >= 0");
    point = static_cast<int>(p);
  }
  if (args.Has("summary")) point = -2;
  const SweepResult r = RunSweep(args.positionals()[0], grid, args.Get("out"), o, point);
  if (point >= 0) {
    std::printf("sweep: point %d done in %s\n", point, r.points[static_cast<size_t>(point)].dir.c_str());
    return 0;
  }
  std::printf("%s", r.table_md.c_str());
  std::printf("sweep: %zu points; wrote %s/sweep.md, sweep.csv, sweep.json\n", r.points.size(),
              args.Get("out").c_str());
  return 0;
}

}  // namespace trailpatch
