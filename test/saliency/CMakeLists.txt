# Tests of the saliency module: known answers, properties, and PCL as the oracle.
find_package(PCL 1.13 REQUIRED COMPONENTS common io features filters search kdtree)

trailpatch_add_test(saliency_test
  SRCS bilateral_test.cc downsample_test.cc normals_test.cc saliency_test.cc
       neighbourhood_test.cc smoothing_test.cc
  DEPS trailpatch_saliency)
target_include_directories(saliency_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(saliency_test PRIVATE ${PCL_LIBRARIES})
