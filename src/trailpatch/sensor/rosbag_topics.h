// Topic helpers rosbag_topics.cc (the choice of topics) and the reader (rosbag_recording.cc,
// rosbag_image_decode.cc, rosbag_imu.cc: reading them) share. Internal to sensor/.
#pragma once

#include <regex>
#include <string>
#include <vector>

#include "trailpatch/sensor/rosbag.h"

namespace trailpatch {
namespace rosbag_internal {

bool IsDepthEncoding(const std::string& encoding);   // 16UC1, 32FC1 or mono16.
bool IsColourEncoding(const std::string& encoding);  // rgb8, bgr8, rgba8 or bgra8.
int BytesPerPixel(const std::string& encoding);      // 0 for any other encoding.

// RealSense Viewer stream topics: /device_D/sensor_S/<Stream>_I/<kind>/...
extern const std::regex kViewerStream;

// "/a/b/c" -> "/a/b" ("" without a '/').
std::string Namespace(const std::string& topic);

// Whether `topics` has one named `name` (*found: it, when given).
bool HasTopic(const std::vector<BagTopicInfo>& topics, const std::string& name,
              const BagTopicInfo** found = nullptr);

}  // namespace rosbag_internal
}  // namespace trailpatch
