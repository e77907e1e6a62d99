trailpatch_add_test(table_test
  SRCS auto_table_test.cc
  DEPS trailpatch_table trailpatch_io trailpatch_pipeline trailpatch_synth)
