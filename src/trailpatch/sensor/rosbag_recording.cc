// ROS 1 bags as recordings (rosbag.h). Opening reads the bag's index (rosbag::Bag), the first
// message of every image / IMU topic (to choose topics by content), the IMU, tf and CameraInfo
// messages (small), and the header of every depth and colour message (streamed one at a time: the
// frame time is the header stamp). Decode(i) then reads one message straight from its chunk
// (rosbag_image_decode.cc); the IMU is loaded in rosbag_imu.cc. The class is declared in
// rosbag_recording_internal.h.
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Header.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include "trailpatch/sensor/rosbag.h"
#include "trailpatch/sensor/rosbag_recording_internal.h"
#include "trailpatch/sensor/rosbag_topics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace fs = std::filesystem;
namespace rosbag_internal {
namespace {

// A Stream for MessageInstance::write: the serialised message into a reusable buffer.
struct BufferStream {
  std::vector<uint8_t>* buffer;
  uint8_t* advance(uint32_t n) {
    buffer->resize(n);
    return buffer->data();
  }
};

template <typename T>
T Deserialise(const std::vector<uint8_t>& bytes) {
  T msg;
  ros::serialization::IStream s(const_cast<uint8_t*>(bytes.data()),
                                static_cast<uint32_t>(bytes.size()));
  ros::serialization::deserialize(s, msg);
  return msg;
}

// A float option value as its shortest decimal (0.001f -> 0.001, not 0.0010000000475).
double ShortestDecimal(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  double d = v;
  ParseDouble(std::string_view(buf, r.ptr - buf), &d);
  return d;
}

}  // namespace

RosbagRecording::RosbagRecording(const std::string& path, const RecordingOptions& options)
    : Recording(path, options) {
  std::error_code ec;
  if (!fs::is_regular_file(path_, ec)) ThrowError(path_, "not a file (a ROS bag is one .bag file)");
  file_size_ = fs::file_size(path_, ec);
  try {
    bag_.open(path_, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    ThrowError(path_, "the bag is not indexed (truncated: the recording was interrupted?); "
                      "rebuild its index with `rosbag reindex " + path_ + "` and try again");
  } catch (const rosbag::BagException& e) {
    ThrowError(path_, std::string("not a readable ROS bag: ") + e.what() +
                          " (a truncated bag can be repaired with `rosbag reindex`)");
  }
  try {
    Load();
  } catch (const rosbag::BagException& e) {
    ThrowError(path_, std::string("reading the bag: ") + e.what() +
                          " (a truncated bag can be repaired with `rosbag reindex`)");
  } catch (const ros::Exception& e) {
    ThrowError(path_, std::string("a message does not deserialise: ") + e.what());
  }
}

std::vector<rosbag::MessageInstance> RosbagRecording::Messages(const std::string& topic) const {
  rosbag::View view(bag_, rosbag::TopicQuery(topic));
  std::vector<rosbag::MessageInstance> out;
  out.reserve(view.size());
  for (const rosbag::MessageInstance& m : view) out.push_back(m);
  return out;
}

// Header stamps of `msgs` (messages of an image topic). realsense2_camera and image_transport's
// camera publishers send a CameraInfo with every image, same header, same record time: when
// `info_topic` has exactly that, its small messages give the stamps and the images (megabytes
// each) are not read at open. Decode then checks each image's stamp against it. Otherwise every
// image is read once (streamed) for its header.
std::vector<ros::Time> RosbagRecording::HeaderStamps(const std::vector<rosbag::MessageInstance>& msgs,
                                    const std::string& info_topic, bool* from_info) const {
  std::vector<ros::Time> stamps(msgs.size());
  *from_info = false;
  if (!info_topic.empty()) {
    const auto infos = Messages(info_topic);
    bool same = infos.size() == msgs.size();
    for (size_t i = 0; same && i < msgs.size(); ++i) same = infos[i].getTime() == msgs[i].getTime();
    if (same) {
      for (size_t i = 0; i < msgs.size(); ++i) {
        const auto k = infos[i].instantiate<sensor_msgs::CameraInfo>();
        if (!k) return HeaderStamps(msgs, "", from_info);
        stamps[i] = k->header.stamp;
      }
      *from_info = true;
      return stamps;
    }
  }
  std::vector<uint8_t> bytes;
  for (size_t i = 0; i < msgs.size(); ++i) {
    BufferStream s{&bytes};
    msgs[i].write(s);
    stamps[i] = Deserialise<std_msgs::Header>(bytes).stamp;
  }
  return stamps;
}

void RosbagRecording::Warn(const std::string& message) {
  std::cerr << "warning: " << message << "\n";
  warnings_.push_back(message);
}

// Opening, in order: the topics and the choice among them, intrinsics, depth units, the
// depth frames and their colour, the IMU, then the identity hash and `info`'s details.
void RosbagRecording::Load() {
  const std::vector<BagTopicInfo> topics = ListBagTopics();
  const BagTopicChoice choice = ChooseBagTopics(topics, options_, path_);
  depth_topic_ = choice.depth;
  rgb_topic_ = choice.rgb;
  const BagTopicInfo* depth_info = nullptr;
  HasTopic(topics, depth_topic_, &depth_info);
  depth_encoding_ = depth_info->encoding;
  depth_frame_ = depth_info->frame_id;

  LoadIntrinsics(choice, *depth_info);
  LoadDepthUnits(choice);
  const bool any_stamp = LoadDepthFrames(choice);
  AssociateRgb(topics, any_stamp);
  LoadImu(choice, topics);
  ValidateEntries(path_ + ":" + depth_topic_);
  HashIdentity(topics);
  FillDetails(topics, choice);
}

// Topics, counts and the first message of each image / CameraInfo / IMU topic.
std::vector<BagTopicInfo> RosbagRecording::ListBagTopics() {
  std::vector<BagTopicInfo> topics;
  {
    rosbag::View all(bag_);
    std::map<std::string, BagTopicInfo> by_name;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      BagTopicInfo& t = by_name[c->topic];
      t.name = c->topic;
      t.type = c->datatype;
    }
    for (auto& [name, t] : by_name) {
      rosbag::View v(bag_, rosbag::TopicQuery(name));
      t.count = v.size();
      auto it = v.begin();
      if (it == v.end()) continue;
      const rosbag::MessageInstance first = *it;  // A copy: *it lives in the iterator.
      if (t.type == "sensor_msgs/Image") {
        if (auto m = first.instantiate<sensor_msgs::Image>()) {
          t.encoding = m->encoding;
          t.frame_id = m->header.frame_id;
          t.width = m->width;
          t.height = m->height;
        }
      } else if (t.type == "sensor_msgs/CameraInfo") {
        if (auto m = first.instantiate<sensor_msgs::CameraInfo>()) {
          t.frame_id = m->header.frame_id;
          t.width = m->width;
          t.height = m->height;
        }
      } else if (t.type == "sensor_msgs/Imu") {
        if (auto m = first.instantiate<sensor_msgs::Imu>()) {
          t.frame_id = m->header.frame_id;
          t.imu_orientation = HasOrientation(*m);
          t.imu_accel = HasAccel(*m);
          t.imu_gyro = HasGyro(*m);
        }
      }
      topics.push_back(t);
    }
    for (auto& [name, t] : by_name)
      if (t.count == 0) topics.push_back(t);
  }
  std::sort(topics.begin(), topics.end(),
            [](const BagTopicInfo& a, const BagTopicInfo& b) { return a.name < b.name; });
  return topics;
}

// Intrinsics: the first CameraInfo (later ones must agree in size).
void RosbagRecording::LoadIntrinsics(const BagTopicChoice& choice, const BagTopicInfo& depth_info) {
  const auto infos = Messages(choice.camera_info);
  const auto k = infos.front().instantiate<sensor_msgs::CameraInfo>();
  const std::string where = choice.camera_info + " message 0";
  if (!k) ThrowError(path_, 0, where, "not a sensor_msgs/CameraInfo");
  if (static_cast<int>(k->width) != depth_info.width ||
      static_cast<int>(k->height) != depth_info.height)
    ThrowError(path_, 0, where, "CameraInfo is " + std::to_string(k->width) + "x" +
                                    std::to_string(k->height) + " but the depth images (" +
                                    depth_topic_ + ") are " + std::to_string(depth_info.width) +
                                    "x" + std::to_string(depth_info.height));
  intrinsics_.width = k->width;
  intrinsics_.height = k->height;
  intrinsics_.fx = k->K[0];
  intrinsics_.fy = k->K[4];
  intrinsics_.cx = k->K[2];
  intrinsics_.cy = k->K[5];
  std::string why;
  if (!intrinsics_.Check(&why)) ThrowError(path_, 0, where + " K", why);
  Json d = Json::array();
  bool distorted = false;
  for (double x : k->D) {
    d.push_back(x);
    distorted |= x != 0;
  }
  details_["distortion"] = {{"model", k->distortion_model}, {"D", d}, {"non_zero", distorted}};
  if (distorted)
    Warn(path_ + ": " + where + ": distortion " + k->distortion_model +
         " is not zero; trailpatch uses the pinhole K only (rectify the images first for "
         "exact geometry)");
}

// Depth units: mm for 16UC1, the Viewer's Depth_Units for mono16 (32FC1 is metres).
void RosbagRecording::LoadDepthUnits(const BagTopicChoice& choice) {
  if (depth_encoding_ == "16UC1") {
    depth_scale_m_ = 0.001;
  } else if (depth_encoding_ == "mono16") {
    const auto units = Messages(choice.depth_units);
    const auto v = units.front().instantiate<std_msgs::Float32>();
    if (!v || !(v->data > 0 && std::isfinite(v->data)))
      ThrowError(path_, 0, choice.depth_units + " message 0",
                 "expected a positive std_msgs/Float32 (metres per depth unit)");
    depth_scale_m_ = ShortestDecimal(v->data);
  }
  sensor_ = "ROS bag (" + depth_topic_ + ", " + depth_encoding_ + ")";
}

// Depth and colour messages: index entries and header stamps. Returns whether any
// header stamp is set (else frame times are the bag record times).
bool RosbagRecording::LoadDepthFrames(const BagTopicChoice& choice) {
  depth_msgs_ = Messages(depth_topic_);
  const std::vector<ros::Time> header_stamps =
      HeaderStamps(depth_msgs_, choice.camera_info, &stamps_from_info_);
  std::vector<double> stamps(depth_msgs_.size()), bag_times(depth_msgs_.size());
  bool any_stamp = false;
  for (size_t i = 0; i < depth_msgs_.size(); ++i) {
    stamps[i] = ToSeconds(header_stamps[i]);
    bag_times[i] = ToSeconds(depth_msgs_[i].getTime());
    any_stamp |= !header_stamps[i].isZero();
  }
  time_source_ = !any_stamp          ? "bag record time (every header stamp is zero)"
                 : stamps_from_info_ ? "header.stamp (read from " + choice.camera_info +
                                           ", sent with every image)"
                                     : "header.stamp";
  if (!any_stamp) {
    stamps = bag_times;
    Warn(path_ + ": " + depth_topic_ + ": every header stamp is zero; using the bag record time");
  }
  // Frames whose stamp does not increase are skipped (reported), the rest kept.
  for (size_t i = 0; i < depth_msgs_.size(); ++i) {
    if (!frames_.empty() && !(stamps[i] > frames_.back().timestamp_s)) {
      Warn(path_ + ": " + depth_topic_ + " message " + std::to_string(i) + ": stamp " +
           FormatDouble(stamps[i]) + " does not follow " + FormatDouble(frames_.back().timestamp_s) +
           "; message skipped");
      continue;
    }
    FrameEntry e;
    e.timestamp_s = stamps[i];
    e.depth_file = path_ + ":" + depth_topic_ + "#" + std::to_string(i);
    frames_.push_back(e);
    depth_index_.push_back(i);
    depth_stamp_.push_back(header_stamps[i]);
  }
  {
    std::vector<rosbag::MessageInstance> kept;
    for (size_t i : depth_index_) kept.push_back(depth_msgs_[i]);
    depth_msgs_.clear();
    for (auto& m : kept) depth_msgs_.push_back(m);
  }
  if (frames_.empty()) ThrowError(path_, 0, depth_topic_, "no depth messages");
  return any_stamp;
}

// Each frame's colour image: the nearest stamp within association_tolerance_s.
void RosbagRecording::AssociateRgb(const std::vector<BagTopicInfo>& topics, bool any_stamp) {
  rgb_of_.assign(frames_.size(), -1);
  if (!rgb_topic_.empty()) {
    const BagTopicInfo* rgb_info = nullptr;
    HasTopic(topics, rgb_topic_, &rgb_info);
    rgb_encoding_ = rgb_info->encoding;
    rgb_msgs_ = Messages(rgb_topic_);
    std::vector<double> rgb_t(rgb_msgs_.size());
    const std::string rgb_info_topic = Namespace(rgb_topic_) + "/camera_info";
    const std::vector<ros::Time> rgb_stamps = HeaderStamps(
        rgb_msgs_, HasTopic(topics, rgb_info_topic) ? rgb_info_topic : "", &rgb_stamps_from_info_);
    for (size_t j = 0; j < rgb_msgs_.size(); ++j)
      rgb_t[j] = any_stamp ? ToSeconds(rgb_stamps[j]) : ToSeconds(rgb_msgs_[j].getTime());
    if (rgb_stamps_from_info_) rgb_stamp_.assign(rgb_stamps.begin(), rgb_stamps.end());
    // Nearest stamp per frame (as TUM's associate.py), over the stamps sorted once.
    std::vector<size_t> order(rgb_t.size());
    for (size_t j = 0; j < order.size(); ++j) order[j] = j;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return rgb_t[a] < rgb_t[b]; });
    for (size_t i = 0; i < frames_.size(); ++i) {
      const double t = frames_[i].timestamp_s;
      auto it = std::lower_bound(order.begin(), order.end(), t,
                                 [&](size_t j, double x) { return rgb_t[j] < x; });
      long best = -1;
      if (it != order.end()) best = static_cast<long>(*it);
      if (it != order.begin() &&
          (best < 0 || t - rgb_t[*(it - 1)] <= rgb_t[best] - t))
        best = static_cast<long>(*(it - 1));
      if (best >= 0 && std::abs(rgb_t[best] - t) <= options_.association_tolerance_s) {
        rgb_of_[i] = best;
        frames_[i].rgb_file = path_ + ":" + rgb_topic_ + "#" + std::to_string(best);
      }
    }
  }
}

// Identity without reading frames again: size, topics, counts and the depth index.
void RosbagRecording::HashIdentity(const std::vector<BagTopicInfo>& topics) {
  Sha256 hash;
  hash.Update("trailpatch-rosbag-identity 1\n" + std::to_string(file_size_) + "\n");
  for (const BagTopicInfo& t : topics)
    hash.Update(t.name + " " + t.type + " " + std::to_string(t.count) + "\n");
  hash.Update(depth_topic_ + " " + rgb_topic_ + " " + Join(imu_topics_) + "\n");
  for (size_t i = 0; i < frames_.size(); ++i) {
    const ros::Time& bt = depth_msgs_[i].getTime();
    hash.Update(FormatDouble(frames_[i].timestamp_s) + " " + std::to_string(bt.sec) + "." +
                std::to_string(bt.nsec) + " " + std::to_string(depth_msgs_[i].size()) + "\n");
  }
  content_hash_ = "sha256:" + hash.HexDigest();
}

// `info`'s view of the bag: its topics, the chosen ones and the other candidates, warnings.
void RosbagRecording::FillDetails(const std::vector<BagTopicInfo>& topics, const BagTopicChoice& choice) {
  Json topic_list = Json::array();
  for (const BagTopicInfo& t : topics) {
    Json j = {{"name", t.name}, {"type", t.type}, {"count", t.count}};
    if (!t.encoding.empty()) j["encoding"] = t.encoding;
    topic_list.push_back(j);
  }
  details_["topics"] = topic_list;
  details_["depth_topic"] = depth_topic_;
  details_["depth_encoding"] = depth_encoding_;
  details_["camera_info_topic"] = choice.camera_info;
  details_["rgb_topic"] = rgb_topic_.empty() ? Json(nullptr) : Json(rgb_topic_);
  details_["imu_topic"] = imu_topics_.empty() ? Json(nullptr) : Json(Join(imu_topics_));
  details_["candidates"] = {{"depth", choice.depth_candidates},
                            {"rgb", choice.rgb_candidates},
                            {"imu", choice.imu_candidates}};
  details_["time_source"] = time_source_;
  details_["warnings"] = warnings_;
}

std::string RosbagRecording::Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

}  // namespace rosbag_internal

std::unique_ptr<Recording> OpenRosbagRecording(const std::string& path,
                                               const RecordingOptions& options) {
  return std::make_unique<rosbag_internal::RosbagRecording>(path, options);
}

}  // namespace trailpatch
