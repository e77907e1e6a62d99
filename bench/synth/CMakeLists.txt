# Benchmarks of the synth module. The ray caster is compared with PCL's nearest equivalent,
# pcl::RangeImagePlanar (z-buffer projection of a sampled point cloud); the whole-recording run
# reports frames/s against the >= 20 frames/s target.
find_package(PCL 1.13 REQUIRED COMPONENTS common)

trailpatch_add_benchmark(bench_synth SRCS synth_benchmark.cc DEPS trailpatch_synth)
target_include_directories(bench_synth SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_synth PRIVATE ${PCL_LIBRARIES})
