# Benchmarks of the sensor module (each with PCL's equivalent in the same run, so a ratio prints).
find_package(PCL 1.13 REQUIRED COMPONENTS common io)

trailpatch_add_benchmark(bench_decode SRCS decode_benchmark.cc
  DEPS trailpatch_sensor RosbagStorage::RosbagStorage)
target_include_directories(bench_decode SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_decode PRIVATE ${PCL_LIBRARIES})
target_compile_definitions(bench_decode PRIVATE
  TRAILPATCH_SHARED_DATASETS="${TRAILPATCH_SHARED_DATASETS}")
# The PNG cases compare png_codec.h with OpenCV's libpng path (what ReadDepth16 used before).
target_link_libraries(bench_decode PRIVATE opencv_core opencv_imgcodecs)
# ... and with libpng called directly, the library under cv::imdecode.
find_package(PNG REQUIRED)
target_link_libraries(bench_decode PRIVATE PNG::PNG)
