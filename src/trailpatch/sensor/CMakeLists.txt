trailpatch_add_library(trailpatch_sensor
  SRCS
    intrinsics.cc organized_cloud.cc frame.cc imu.cc ground_plane.cc
    recording.cc recording_info.cc canonical_format.cc attitude_filter.cc convert.cc
    # Format readers (the decoders they use are in codec/).
    grabber_directory.cc pclzf_recording.cc pcd_recording.cc tiff_recording.cc tum_recording.cc
    rosbag_topics.cc rosbag_recording.cc rosbag_image_decode.cc rosbag_imu.cc rosbag_writer.cc
  PUBLIC_DEPS trailpatch_codec trailpatch_util Eigen3::Eigen
  PRIVATE_DEPS RosbagStorage::RosbagStorage)
