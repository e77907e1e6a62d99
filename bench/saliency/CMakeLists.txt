# Benchmarks of stages I-III and the step-11 neighbourhood, with PCL's equivalents beside them.
find_package(PCL 1.13 REQUIRED COMPONENTS common features filters search kdtree)

trailpatch_add_benchmark(saliency_benchmark
  SRCS saliency_benchmark.cc
  DEPS trailpatch_saliency)
target_include_directories(saliency_benchmark SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(saliency_benchmark PRIVATE ${PCL_LIBRARIES})
target_include_directories(saliency_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/test)
