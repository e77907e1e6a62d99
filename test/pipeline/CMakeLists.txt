trailpatch_add_test(pipeline_test
  SRCS options_test.cc pipeline_test.cc
  DEPS trailpatch_pipeline trailpatch_io trailpatch_synth)

# Accuracy against the analytic truth (issue 13): the default trail, and strongly curved spots.
trailpatch_add_test(synth_truth_test
  SRCS synth_truth_test.cc
  DEPS trailpatch_study trailpatch_annotation trailpatch_pipeline trailpatch_synth)

trailpatch_add_test(cli_auto_test
  SRCS cli_auto_test.cc
  DEPS trailpatch_pipeline trailpatch_synth)
add_dependencies(cli_auto_test trailpatch)

trailpatch_add_test(curved_truth_test
  SRCS curved_truth_test.cc
  DEPS trailpatch_study trailpatch_annotation trailpatch_pipeline trailpatch_synth)
