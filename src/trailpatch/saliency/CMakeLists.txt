# Stages I-III of the automatic pipeline and the step-11 neighbourhood search (paper Sec. III).
# Eigen only: PCL appears in the tests and benchmarks, as the oracle and the baseline.
trailpatch_add_library(trailpatch_saliency
  SRCS bilateral.cc downsample.cc preprocess.cc normals.cc saliency.cc neighbourhood.cc
  PUBLIC_DEPS trailpatch_sensor trailpatch_patch)
# sqrt and selects in the batched normal solver (normal_batch.h) vectorise only without errno /
# FP-trap semantics, which nothing here relies on. No FMA contraction: the SSE2 and AVX2 clones of
# the solver (and -march=native builds) then give bit-identical normals.
target_compile_options(trailpatch_saliency PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
