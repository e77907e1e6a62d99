# Results to files and back (issue 15): the JSON of auto's results, of the Table I statistics
# and of synth's options and terrain (forwarding to synth's internal synth/synth_json.h).
# Above pipeline, annotation, synth, patch, sensor and study's trailpatch_measures; below the rest
# of study (which writes its files through io; io includes no header of it).
add_library(trailpatch_io STATIC
  patch_json.cc
  pipeline_json.cc
  study_json.cc
  synth_json.cc
)
target_include_directories(trailpatch_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(trailpatch_io PUBLIC trailpatch_pipeline trailpatch_annotation trailpatch_synth
                                           trailpatch_patch trailpatch_sensor trailpatch_measures
                                           trailpatch_util)
set_target_properties(trailpatch_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
trailpatch_set_warnings(trailpatch_io)
