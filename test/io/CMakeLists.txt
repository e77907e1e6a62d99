# Results to files and back (io/): P.json and P.timings.json, the patch JSON and packed form.
trailpatch_add_test(io_test
  SRCS patch_json_test.cc pipeline_json_test.cc
  DEPS trailpatch_io)
target_include_directories(io_test PRIVATE ${PROJECT_SOURCE_DIR}/test/patch)  # patch_test_util.h
