// Shared set-up of the synth tests.
#pragma once

#include <string>

#include "trailpatch/synth/terrain.h"

namespace trailpatch {
namespace test {

// Terrain options of `kind` whose rocks cover x in [-2, x_max_m] (the default y range).
inline TerrainOptions TerrainOver(const std::string& kind, double x_max_m) {
  TerrainOptions o;
  o.kind = kind;
  o.x_min_m = -2;
  o.x_max_m = x_max_m;
  return o;
}

}  // namespace test
}  // namespace trailpatch
