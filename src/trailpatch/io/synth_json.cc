#include "trailpatch/io/synth_json.h"

#include "trailpatch/synth/synth_json.h"

namespace trailpatch {

Json SynthOptionsToJson(const SynthOptions& o) { return synth_internal::SynthOptionsToJson(o); }

Json TerrainToJson(const Terrain& terrain) { return synth_internal::TerrainToJson(terrain); }
Json TerrainDefinitionToJson(const TerrainDefinition& d) { return synth_internal::TerrainDefinitionToJson(d); }
TerrainDefinition TerrainDefinitionFromJson(const JsonReader& j) { return synth_internal::TerrainDefinitionFromJson(j); }

}  // namespace trailpatch
