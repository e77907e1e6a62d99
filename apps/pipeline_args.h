// Options every command that runs the pipeline's patch model shares: --profile and --config.
#pragma once

#include <string>

#include "trailpatch/pipeline/options.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

inline void AddPipelineOptions(ArgParser* p, const char* config_help) {
  p->AddOption("profile",
               "accurate (default: stage IV on the unfiltered depth, vertex on the seed's ray) or "
               "paper (the paper's method: filtered cloud, centroid-line vertex)");
  p->AddOption("config", config_help);
}

// --profile, then --config on top of it. A config that names another profile than --profile
// is an error (which one was meant is unclear).
inline PipelineOptions PipelineOptionsFrom(const ArgParser& p) {
  const std::string profile = p.Has("profile") ? p.Get("profile") : "accurate";
  if (!PipelineOptions::IsProfile(profile))
    ThrowError("", 0, "--profile", "expected accurate or paper, got '" + profile + "'");
  PipelineOptions o = PipelineOptions::ForProfile(profile);
  if (p.Has("config")) {
    const std::string path = p.Get("config");
    const Json j = ReadJsonFile(path);
    const JsonReader r(j, path);
    if (p.Has("profile") && j.is_object() && r.Has("profile") && r["profile"].String() != profile)
      r["profile"].Fail("names profile '" + r["profile"].String() + "' but --profile is '" +
                        profile + "'");
    o.UpdateFromJson(r);
  }
  return o;
}

}  // namespace trailpatch
