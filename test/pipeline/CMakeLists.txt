trailpatch_add_test(pipeline_test
  SRCS options_test.cc pipeline_test.cc synth_truth_test.cc
  DEPS trailpatch_pipeline trailpatch_synth)

trailpatch_add_test(cli_auto_test
  SRCS cli_auto_test.cc
  DEPS trailpatch_pipeline trailpatch_synth)
add_dependencies(cli_auto_test trailpatch)
