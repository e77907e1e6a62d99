# The human-subject study of paper Sec. IV: human patches, thresholds, Table I, the report and
# the one-command experiment; accuracy against a synthetic recording's analytic truth. On top of pipeline, annotation and report.
# Two targets around io/: the Table I statistics (measures, table1: plain data, no files) sit
# below trailpatch_io, which writes them; the rest writes its files through io.
trailpatch_add_library(trailpatch_study
  SRCS human.cc report.cc report_input.cc experiment.cc shards.cc slurm.cc sweep.cc check.cc
    accuracy.cc
  PUBLIC_DEPS trailpatch_stats trailpatch_util trailpatch_pipeline trailpatch_annotation
    trailpatch_report trailpatch_synth trailpatch_measures trailpatch_io trailpatch_table)
