# Results to files and back (issue 15): the JSON of auto's, human's and the patch files. Above
# pipeline, annotation, patch and sensor; below study (study writes its files through io; io
# includes no study header).
add_library(trailpatch_io STATIC
  pipeline_json.cc
)
target_include_directories(trailpatch_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(trailpatch_io PUBLIC trailpatch_pipeline trailpatch_annotation trailpatch_patch
                                           trailpatch_sensor trailpatch_util)
set_target_properties(trailpatch_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
trailpatch_set_warnings(trailpatch_io)
