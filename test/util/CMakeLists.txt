trailpatch_add_test(util_test
  SRCS util_test.cc option_table_test.cc ordered_parallel_test.cc
  DEPS trailpatch_util)
