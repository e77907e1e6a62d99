# Time per report picture, with PCL's visualizer rendering the same cloud (ratio).
find_package(PCL 1.13 REQUIRED COMPONENTS common visualization)
trailpatch_add_benchmark(bench_figures SRCS figures_benchmark.cc DEPS trailpatch_report)
target_include_directories(bench_figures SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_figures PRIVATE ${PCL_LIBRARIES})
target_include_directories(bench_figures PRIVATE ${PROJECT_SOURCE_DIR}/test)
