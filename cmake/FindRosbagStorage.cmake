# Finds Debian's ROS 1 bag reader (librosbag-storage-dev) and the message headers we read
# (libsensor-msgs-dev, libtf2-msgs-dev; geometry_msgs and std_msgs come with them) and defines
# the imported target RosbagStorage::RosbagStorage.
#
# Why not find_package(rosbag_storage CONFIG): Debian 12's config runs pluginlib's ament hooks,
# which need the Python module ament_package (not a dependency of any of these packages), so it
# fails on a bare machine. The headers and libraries themselves are plain and found here.
# bag.h includes pluginlib -> class_loader -> rcpputils / rcutils headers, which Debian installs
# under their own include roots (as dependencies of librosbag-storage-dev).

find_path(RosbagStorage_INCLUDE_DIR rosbag/bag.h)
find_path(RosbagStorage_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
find_path(RosbagStorage_TF2_MSGS_INCLUDE_DIR tf2_msgs/TFMessage.h)
find_path(RosbagStorage_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(RosbagStorage_CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp
          PATH_SUFFIXES class_loader)
find_path(RosbagStorage_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(RosbagStorage_RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils)
find_path(RosbagStorage_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_resource.hpp
          PATH_SUFFIXES ament_index_cpp)

find_library(RosbagStorage_LIBRARY rosbag_storage)
find_library(RosbagStorage_SERIALIZATION_LIBRARY roscpp_serialization)
find_library(RosbagStorage_ROSTIME_LIBRARY rostime)
find_library(RosbagStorage_CPP_COMMON_LIBRARY cpp_common)
find_library(RosbagStorage_CONSOLE_BRIDGE_LIBRARY console_bridge)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(RosbagStorage
  REQUIRED_VARS
    RosbagStorage_LIBRARY RosbagStorage_INCLUDE_DIR RosbagStorage_SENSOR_MSGS_INCLUDE_DIR
    RosbagStorage_TF2_MSGS_INCLUDE_DIR RosbagStorage_PLUGINLIB_INCLUDE_DIR
    RosbagStorage_CLASS_LOADER_INCLUDE_DIR RosbagStorage_RCPPUTILS_INCLUDE_DIR
    RosbagStorage_RCUTILS_INCLUDE_DIR RosbagStorage_AMENT_INDEX_INCLUDE_DIR
    RosbagStorage_SERIALIZATION_LIBRARY RosbagStorage_ROSTIME_LIBRARY
    RosbagStorage_CPP_COMMON_LIBRARY RosbagStorage_CONSOLE_BRIDGE_LIBRARY)

if(RosbagStorage_FOUND AND NOT TARGET RosbagStorage::RosbagStorage)
  find_package(Boost REQUIRED COMPONENTS filesystem)
  add_library(RosbagStorage::RosbagStorage INTERFACE IMPORTED)
  set(_rosbag_includes
    "${RosbagStorage_INCLUDE_DIR};${RosbagStorage_SENSOR_MSGS_INCLUDE_DIR};${RosbagStorage_TF2_MSGS_INCLUDE_DIR};${RosbagStorage_PLUGINLIB_INCLUDE_DIR};${RosbagStorage_CLASS_LOADER_INCLUDE_DIR};${RosbagStorage_RCPPUTILS_INCLUDE_DIR};${RosbagStorage_RCUTILS_INCLUDE_DIR};${RosbagStorage_AMENT_INDEX_INCLUDE_DIR}")
  list(REMOVE_DUPLICATES _rosbag_includes)
  # Imported targets' include directories are system ones (no warnings from ROS headers).
  set_target_properties(RosbagStorage::RosbagStorage PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${_rosbag_includes}"
    INTERFACE_LINK_LIBRARIES
      "${RosbagStorage_LIBRARY};${RosbagStorage_SERIALIZATION_LIBRARY};${RosbagStorage_ROSTIME_LIBRARY};${RosbagStorage_CPP_COMMON_LIBRARY};${RosbagStorage_CONSOLE_BRIDGE_LIBRARY};Boost::filesystem")
endif()
mark_as_advanced(RosbagStorage_INCLUDE_DIR RosbagStorage_LIBRARY)
