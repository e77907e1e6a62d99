# The human-subject study of paper Sec. IV: human patches, thresholds, Table I, the report and
# the one-command experiment; accuracy against a synthetic recording's analytic truth. On top of pipeline, annotation and report.
trailpatch_add_library(trailpatch_study
  SRCS measures.cc table1.cc human.cc report.cc experiment.cc check.cc accuracy.cc
  PUBLIC_DEPS trailpatch_stats trailpatch_util trailpatch_pipeline trailpatch_annotation
    trailpatch_report trailpatch_synth trailpatch_io)
