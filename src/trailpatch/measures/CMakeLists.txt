# The measures of Sec. IV (DoN, DoNG, kmin, kmax of human and automatic patches), Table I and the
# 3-sigma thresholds: statistics only, no files (io/ reads and writes them, study/ runs them).
trailpatch_add_library(trailpatch_measures
  SRCS measures.cc table1.cc
  PUBLIC_DEPS trailpatch_patch trailpatch_stats trailpatch_util)
