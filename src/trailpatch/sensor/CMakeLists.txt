trailpatch_add_library(trailpatch_sensor
  SRCS
    intrinsics.cc organized_cloud.cc image_codec.cc png_codec.cc frame.cc imu.cc ground_plane.cc
    recording.cc recording_info.cc canonical_format.cc point_file.cc attitude_filter.cc
    convert.cc
    # Format readers.
    lzf.cc pclzf_recording.cc pcd_recording.cc tiff_recording.cc tum_recording.cc
    rosbag_recording.cc rosbag_writer.cc
  PUBLIC_DEPS trailpatch_util Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc ZLIB::ZLIB RosbagStorage::RosbagStorage)
