# Whole-frame speed of the automatic pipeline (issue 4) on a synthetic 640x480 frame, per stage,
# with PCL's IntegralImageNormalEstimation on the same input, and 1 vs 2 threads over a recording.
find_package(PCL 1.13 REQUIRED COMPONENTS common features)

trailpatch_add_benchmark(bench_pipeline
  SRCS pipeline_benchmark.cc
  DEPS trailpatch_pipeline trailpatch_synth)
target_include_directories(bench_pipeline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_pipeline PRIVATE ${PCL_LIBRARIES})
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/test)
