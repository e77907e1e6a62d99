// The synth module's JSON for the code above synth (study, apps, python, tests): the options as
// recording.json "source.synth" records them and the terrain as truth/terrain.json stores it.
// The synth headers carry no JSON types (issue 15); synth writes these files itself through its
// internal synth/synth_json.h, and each function here forwards to the one of the same name
// there, so every conversion is written once. Only the conversions used above synth are here
// (the per-section options are parts of SynthOptionsToJson). To read or write terrain.json as a
// file, use Terrain::ReadJsonFile / WriteJsonFile.
#pragma once

#include "trailpatch/synth/terrain.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

// recording.json "source.synth": everything that determines the generator's output (not
// `threads`), the terrain with the rock region EffectiveTerrainOptions gives it. The options of
// the trail kind ("terrain.trail", "footsteps.trail_walker") only for that kind, so recordings
// of the other kinds keep their bytes. `experiment` compares it to reuse a recording.
Json SynthOptionsToJson(const SynthOptions& o);

// truth/terrain.json's content (Terrain::WriteJsonFile writes it): the definition's fields plus
// "format" and "format_version".
Json TerrainToJson(const Terrain& terrain);
// The definition's fields alone, and back (throws Error naming the file and the field).
Json TerrainDefinitionToJson(const TerrainDefinition& d);
TerrainDefinition TerrainDefinitionFromJson(const JsonReader& j);

}  // namespace trailpatch
