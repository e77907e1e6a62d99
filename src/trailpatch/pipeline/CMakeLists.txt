# Stage IV and the whole automatic pipeline (paper Sec. III) on top of saliency and patch.
trailpatch_add_library(trailpatch_pipeline
  SRCS options.cc patch_at_point.cc pipeline.cc auto_run.cc
  PUBLIC_DEPS trailpatch_saliency trailpatch_patch trailpatch_stats)
