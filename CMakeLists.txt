cmake_minimum_required(VERSION 3.22)
# C too: VTK 9.1 (pulled in by PCL) needs MPI::MPI_C, which find_package(MPI) only makes with C.
project(trailpatch VERSION 0.1.0 LANGUAGES C CXX)

# Release unless asked otherwise: speed is part of correctness here.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Module dependencies must point one way (see ../shared/STYLE.md).
set_property(GLOBAL PROPERTY GLOBAL_DEPENDS_NO_CYCLES ON)

option(TRAILPATCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TRAILPATCH_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
option(TRAILPATCH_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(TRAILPATCH_BUILD_PYTHON "Build the Python module (pybind11) into build/python/trailpatch" ON)
option(TRAILPATCH_NATIVE "Tune for the build machine (-march=native)" OFF)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(TrailpatchHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
# ROS 1 bags (Debian's librosbag-storage-dev + message headers): cmake/FindRosbagStorage.cmake.
find_package(RosbagStorage REQUIRED)

# Where the shared, read-only test datasets live (CI lays them beside the checkout).
set(TRAILPATCH_SHARED_DATASETS "${PROJECT_SOURCE_DIR}/../shared/datasets"
    CACHE PATH "Folder with the shared real test datasets")

add_subdirectory(src/trailpatch)
add_subdirectory(apps)

if(TRAILPATCH_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(TRAILPATCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(test)
endif()

if(TRAILPATCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(TRAILPATCH_BUILD_FUZZERS)
  add_subdirectory(test/fuzz)
endif()
