// The ROS 1 bag recording (rosbag.h, OpenRosbagRecording), one class over three files by concept:
// rosbag_recording.cc opens the bag (topics and their choice, intrinsics, depth units, the depth
// frames and their colour, the identity hash, `info`'s details), rosbag_image_decode.cc decodes
// one frame's depth and colour Image messages, rosbag_imu.cc loads the IMU topics, tf and the
// gravity source. Internal to sensor/: include it only from those files.
#pragma once

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "trailpatch/sensor/recording.h"
#include "trailpatch/sensor/rosbag.h"

namespace trailpatch {
namespace rosbag_internal {

inline double ToSeconds(const ros::Time& t) { return t.sec + 1e-9 * t.nsec; }

// Which fields of a sensor_msgs/Imu are given (rosbag_imu.cc).
bool HasOrientation(const sensor_msgs::Imu& m);
bool HasAccel(const sensor_msgs::Imu& m);
bool HasGyro(const sensor_msgs::Imu& m);

class TfTree;  // The frames of /tf_static and /tf (rosbag_imu.cc).

class RosbagRecording : public Recording {
 public:
  RosbagRecording(const std::string& path, const RecordingOptions& options);

  std::string format() const override { return "rosbag"; }
  Json details() const override { return details_; }
  std::string content_hash() const override { return content_hash_; }

 protected:
  void Decode(size_t i, Frame* frame) const override;  // rosbag_image_decode.cc

 private:
  // --- rosbag_image_decode.cc: one Image message to a frame.
  void CheckImage(const sensor_msgs::Image& m, const std::string& encoding,
                  const std::string& where, const ros::Time* stamp) const;
  void DecodeDepth(const sensor_msgs::Image& m, const std::string& where, size_t i,
                   Frame* f) const;
  void DecodeRgb(const sensor_msgs::Image& m, const std::string& where, size_t j,
                 Frame* f) const;
  boost::shared_ptr<sensor_msgs::Image> Instantiate(const rosbag::MessageInstance& m,
                                                    const std::string& where) const;

  // --- rosbag_recording.cc: opening.
  std::vector<rosbag::MessageInstance> Messages(const std::string& topic) const;
  std::vector<ros::Time> HeaderStamps(const std::vector<rosbag::MessageInstance>& msgs,
                                      const std::string& info_topic, bool* from_info) const;
  void Warn(const std::string& message);
  void Load();
  std::vector<BagTopicInfo> ListBagTopics();
  void LoadIntrinsics(const BagTopicChoice& choice, const BagTopicInfo& depth_info);
  void LoadDepthUnits(const BagTopicChoice& choice);
  bool LoadDepthFrames(const BagTopicChoice& choice);
  void AssociateRgb(const std::vector<BagTopicInfo>& topics, bool any_stamp);
  void HashIdentity(const std::vector<BagTopicInfo>& topics);
  void FillDetails(const std::vector<BagTopicInfo>& topics, const BagTopicChoice& choice);
  static std::string Join(const std::vector<std::string>& v);

  // --- rosbag_imu.cc: the IMU and gravity.
  Eigen::Quaterniond CamFrom(const std::string& imu_topic, const std::string& imu_frame,
                             const TfTree& tf, const std::vector<BagTopicInfo>& topics,
                             std::string* how);
  void LoadImu(const BagTopicChoice& choice, const std::vector<BagTopicInfo>& topics);

  mutable rosbag::Bag bag_;
  mutable std::mutex mutex_;
  uintmax_t file_size_ = 0;
  std::string depth_topic_, rgb_topic_, depth_encoding_, rgb_encoding_, depth_frame_, time_source_;
  std::vector<std::string> imu_topics_, warnings_;
  std::vector<rosbag::MessageInstance> depth_msgs_, rgb_msgs_;
  std::vector<size_t> depth_index_;  // Message index within the depth topic, per frame.
  // Stamps taken from the per-image CameraInfo (HeaderStamps), checked when a frame is decoded.
  bool stamps_from_info_ = false, rgb_stamps_from_info_ = false;
  std::vector<ros::Time> depth_stamp_, rgb_stamp_;
  std::vector<long> rgb_of_;         // Colour message per frame, -1 for none.
  Json details_ = Json::object();
  std::string content_hash_;
};

}  // namespace rosbag_internal
}  // namespace trailpatch
