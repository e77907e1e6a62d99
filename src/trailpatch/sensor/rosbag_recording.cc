// ROS 1 bags as recordings (rosbag.h). Opening reads the bag's index (rosbag::Bag), the first
// message of every image / IMU topic (to choose topics by content), the IMU, tf and CameraInfo
// messages (small), and the header of every depth and colour message (streamed one at a time: the
// frame time is the header stamp). Decode(i) then reads one message straight from its chunk.
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Header.h>
#include <tf2_msgs/TFMessage.h>
#include <geometry_msgs/Transform.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <queue>
#include <regex>
#include <set>

#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/sensor/rosbag.h"
#include "trailpatch/sensor/rosbag_topics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace fs = std::filesystem;

namespace {

using rosbag_internal::BytesPerPixel;
using rosbag_internal::HasTopic;
using rosbag_internal::kViewerStream;
using rosbag_internal::Namespace;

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

double ToSeconds(const ros::Time& t) { return t.sec + 1e-9 * t.nsec; }

// A float option value as its shortest decimal (0.001f -> 0.001, not 0.0010000000475).
double ShortestDecimal(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  double d = v;
  ParseDouble(std::string_view(buf, r.ptr - buf), &d);
  return d;
}

Eigen::Isometry3d ToIsometry(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (!(q.norm() > 0.5)) q = Eigen::Quaterniond(0, 0, 0, 0);  // Invalid: caught by the caller.
  x.linear() = q.norm() > 0.5 ? q.normalized().toRotationMatrix() : Eigen::Matrix3d::Zero();
  x.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return x;
}

// A field of sensor_msgs/Imu is given when its covariance[0] is not -1 (REP 145) and it is not
// all zeros (the RealSense Viewer leaves unused fields zero).
bool HasOrientation(const sensor_msgs::Imu& m) {
  const auto& q = m.orientation;
  return m.orientation_covariance[0] != -1 &&
         std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z) > 0.5;
}
bool HasAccel(const sensor_msgs::Imu& m) {
  const auto& a = m.linear_acceleration;
  return m.linear_acceleration_covariance[0] != -1 && (a.x != 0 || a.y != 0 || a.z != 0);
}
bool HasGyro(const sensor_msgs::Imu& m) {
  const auto& w = m.angular_velocity;
  return m.angular_velocity_covariance[0] != -1 && (w.x != 0 || w.y != 0 || w.z != 0);
}

// The tree of frames from /tf_static and /tf: parent_from_child per edge, the first value seen
// (a camera's IMU mount is rigid; a moving /tf edge between them would be a different problem).
class TfTree {
 public:
  // tf1-era bags (e.g. the TUM RGB-D ones) write "/frame"; tf2 drops the leading slash.
  static std::string Frame(const std::string& id) {
    return !id.empty() && id[0] == '/' ? id.substr(1) : id;
  }
  void Add(const geometry_msgs::TransformStamped& t, bool is_static) {
    const auto key = std::make_pair(Frame(t.header.frame_id), Frame(t.child_frame_id));
    if (edges_.count(key) && !(is_static && !static_.count(key))) return;
    edges_[key] = ToIsometry(t.transform);
    if (is_static) static_.insert(key);
  }
  // a_from_b through the tree, or false.
  bool Lookup(const std::string& a_id, const std::string& b_id, Eigen::Isometry3d* a_from_b,
              std::string* chain) const {
    const std::string a = Frame(a_id), b = Frame(b_id);
    if (a == b) {
      *a_from_b = Eigen::Isometry3d::Identity();
      *chain = a;
      return true;
    }
    // Breadth-first over edges used both ways: x_from_b for every frame x reached from b.
    std::map<std::string, Eigen::Isometry3d> from_b = {{b, Eigen::Isometry3d::Identity()}};
    std::map<std::string, std::string> via;
    std::queue<std::string> todo;
    todo.push(b);
    while (!todo.empty()) {
      const std::string x = todo.front();
      todo.pop();
      for (const auto& [key, parent_from_child] : edges_) {
        std::string next;
        Eigen::Isometry3d next_from_x;
        if (key.second == x) {
          next = key.first;
          next_from_x = parent_from_child;
        } else if (key.first == x) {
          next = key.second;
          next_from_x = parent_from_child.inverse();
        } else {
          continue;
        }
        if (from_b.count(next)) continue;
        from_b[next] = next_from_x * from_b[x];
        via[next] = x;
        todo.push(next);
      }
    }
    if (!from_b.count(a)) return false;
    *a_from_b = from_b[a];
    std::string c = a;
    for (std::string x = a; x != b; x = via[x]) c = via[x] + " -> " + c;
    *chain = c;
    return true;
  }
  bool empty() const { return edges_.empty(); }

 private:
  std::map<std::pair<std::string, std::string>, Eigen::Isometry3d> edges_;
  std::set<std::pair<std::string, std::string>> static_;
};

class RosbagRecording : public Recording {
 public:
  RosbagRecording(const std::string& path, const RecordingOptions& options)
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

  std::string format() const override { return "rosbag"; }
  Json details() const override { return details_; }
  std::string content_hash() const override { return content_hash_; }

 protected:
  void Decode(size_t i, Frame* frame) const override {
    const std::string where = depth_topic_ + " message " + std::to_string(depth_index_[i]);
    DecodeDepth(*Instantiate(depth_msgs_[i], where), where, i, frame);
    if (rgb_of_[i] >= 0) {
      const size_t j = static_cast<size_t>(rgb_of_[i]);
      const std::string rgb_where = rgb_topic_ + " message " + std::to_string(j);
      DecodeRgb(*Instantiate(rgb_msgs_[j], rgb_where), rgb_where, j, frame);
    }
  }

 private:
  // Checks an Image against what the topic promised (and, when the frame's stamp came from its
  // CameraInfo, against that stamp); throws naming the message.
  void CheckImage(const sensor_msgs::Image& m, const std::string& encoding,
                  const std::string& where, const ros::Time* stamp) const {
    if (stamp && m.header.stamp != *stamp)
      ThrowError(path_, 0, where, "header stamp " + FormatDouble(ToSeconds(m.header.stamp)) +
                                      " differs from its CameraInfo's " +
                                      FormatDouble(ToSeconds(*stamp)));
    if (m.encoding != encoding)
      ThrowError(path_, 0, where, "encoding " + m.encoding + ", expected " + encoding +
                                      " (as the topic's first message)");
    if (static_cast<int>(m.width) != intrinsics_.width ||
        static_cast<int>(m.height) != intrinsics_.height)
      ThrowError(path_, 0, where, "image is " + std::to_string(m.width) + "x" +
                                      std::to_string(m.height) + ", expected " +
                                      std::to_string(intrinsics_.width) + "x" +
                                      std::to_string(intrinsics_.height) + " (the CameraInfo)");
    const size_t row = size_t(m.width) * BytesPerPixel(encoding);
    if (m.step != row)
      ThrowError(path_, 0, where, "step " + std::to_string(m.step) + ", expected " +
                                      std::to_string(row) + " (width x bytes per pixel, unpadded)");
    if (m.data.size() != size_t(m.step) * m.height)
      ThrowError(path_, 0, where, "data has " + std::to_string(m.data.size()) + " bytes, expected " +
                                      std::to_string(size_t(m.step) * m.height) + " (step x height)");
  }

  void DecodeDepth(const sensor_msgs::Image& m, const std::string& where, size_t i,
                   Frame* f) const {
    CheckImage(m, depth_encoding_, where, stamps_from_info_ ? &depth_stamp_[i] : nullptr);
    const int w = intrinsics_.width, h = intrinsics_.height;
    const bool swap = m.is_bigendian != 0;
    if (depth_encoding_ == "32FC1") {
      f->depth_m = DepthImage(w, h);
      for (size_t p = 0; p < f->depth_m.size(); ++p) {
        uint32_t u;
        std::memcpy(&u, m.data.data() + 4 * p, 4);
        if (swap) u = __builtin_bswap32(u);
        float z;
        std::memcpy(&z, &u, 4);
        f->depth_m.data[p] = std::isfinite(z) && z > 0 ? z : kInvalidDepth;
      }
      f->depth_scale_m = 0;
    } else {
      f->depth_raw = RawDepthImage(w, h);
      std::memcpy(f->depth_raw.data.data(), m.data.data(), f->depth_raw.size() * 2);
      if (swap)
        for (uint16_t& v : f->depth_raw.data) v = __builtin_bswap16(v);
      f->depth_scale_m = depth_scale_m_;
      f->depth_m = RawToMetres(f->depth_raw, depth_scale_m_);
    }
  }

  void DecodeRgb(const sensor_msgs::Image& m, const std::string& where, size_t j,
                 Frame* f) const {
    CheckImage(m, rgb_encoding_, where, rgb_stamps_from_info_ ? &rgb_stamp_[j] : nullptr);
    const int bpp = BytesPerPixel(rgb_encoding_);
    const bool bgr = rgb_encoding_[0] == 'b';
    f->rgb = RgbImage(intrinsics_.width, intrinsics_.height);
    for (size_t p = 0; p < f->rgb.size(); ++p) {
      const uint8_t* s = m.data.data() + bpp * p;
      f->rgb.data[p] = bgr ? Rgb8{s[2], s[1], s[0]} : Rgb8{s[0], s[1], s[2]};
    }
  }

  // Reads one Image from its chunk: a single copy, under the lock (rosbag::Bag's reads share one
  // file position and chunk cache, so they are not thread-safe); the conversion runs outside it.
  boost::shared_ptr<sensor_msgs::Image> Instantiate(const rosbag::MessageInstance& m,
                                                    const std::string& where) const {
    boost::shared_ptr<sensor_msgs::Image> msg;
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      msg = m.instantiate<sensor_msgs::Image>();
    } catch (const std::exception& e) {
      ThrowError(path_, 0, where, std::string("unreadable: ") + e.what());
    }
    if (!msg) ThrowError(path_, 0, where, "not a sensor_msgs/Image");
    return msg;
  }

  std::vector<rosbag::MessageInstance> Messages(const std::string& topic) const {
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
  std::vector<ros::Time> HeaderStamps(const std::vector<rosbag::MessageInstance>& msgs,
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

  void Warn(const std::string& message) {
    std::cerr << "warning: " << message << "\n";
    warnings_.push_back(message);
  }

  // Opening, in order: the topics and the choice among them, intrinsics, depth units, the
  // depth frames and their colour, the IMU, then the identity hash and `info`'s details.
  void Load() {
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
  std::vector<BagTopicInfo> ListBagTopics() {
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
  void LoadIntrinsics(const BagTopicChoice& choice, const BagTopicInfo& depth_info) {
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
  void LoadDepthUnits(const BagTopicChoice& choice) {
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
  bool LoadDepthFrames(const BagTopicChoice& choice) {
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
  void AssociateRgb(const std::vector<BagTopicInfo>& topics, bool any_stamp) {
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
  void HashIdentity(const std::vector<BagTopicInfo>& topics) {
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
  void FillDetails(const std::vector<BagTopicInfo>& topics, const BagTopicChoice& choice) {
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

  static std::string Join(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
    return s;
  }

  // cam_from_frame for an IMU topic: the Viewer's extrinsics, else tf. Throws naming both frames.
  Eigen::Quaterniond CamFrom(const std::string& imu_topic, const std::string& imu_frame,
                             const TfTree& tf, const std::vector<BagTopicInfo>& topics,
                             std::string* how) {
    std::smatch dm, im;
    if (std::regex_match(depth_topic_, dm, kViewerStream) &&
        std::regex_match(imu_topic, im, kViewerStream)) {
      // librealsense's ros_writer stores each stream's extrinsics to a reference stream as
      // <stream>/tf/<ref>: ref_from_stream. Both must be there for the same reference.
      const std::string depth_stream = std::string(dm[1]) + "/" + std::string(dm[2]) + "_" +
                                       std::string(dm[3]);
      const std::string imu_stream = std::string(im[1]) + "/" + std::string(im[2]) + "_" +
                                     std::string(im[3]);
      for (const BagTopicInfo& t : topics) {
        if (!StartsWith(t.name, imu_stream + "/tf/") || t.type != "geometry_msgs/Transform") continue;
        const std::string ref = t.name.substr(imu_stream.size() + 4);
        const std::string depth_tf = depth_stream + "/tf/" + ref;
        if (!HasTopic(topics, depth_tf)) continue;
        const auto a = Messages(t.name).front().instantiate<geometry_msgs::Transform>();
        const auto b = Messages(depth_tf).front().instantiate<geometry_msgs::Transform>();
        if (!a || !b) continue;
        const Eigen::Isometry3d ref_from_imu = ToIsometry(*a), ref_from_depth = ToIsometry(*b);
        if (ref_from_imu.linear().isZero() || ref_from_depth.linear().isZero())
          ThrowError(path_, 0, t.name, "zero rotation quaternion in the RealSense extrinsics");
        *how = "RealSense extrinsics " + t.name + " and " + depth_tf;
        return Eigen::Quaterniond(ref_from_depth.linear().transpose() * ref_from_imu.linear())
            .normalized();
      }
    }
    Eigen::Isometry3d cam_from_imu;
    std::string chain;
    if (tf.Lookup(depth_frame_, imu_frame, &cam_from_imu, &chain)) {
      if (cam_from_imu.linear().isZero())
        ThrowError(path_, 0, "/tf_static", "zero rotation quaternion on the chain " + chain);
      *how = TfTree::Frame(imu_frame) == TfTree::Frame(depth_frame_) ? "same frame '" + imu_frame + "'"
                                                                     : "tf: " + chain;
      return Eigen::Quaterniond(cam_from_imu.linear()).normalized();
    }
    ThrowError(path_, 0, imu_topic,
               "no transform between the IMU frame '" + imu_frame + "' and the depth frame '" +
                   depth_frame_ + "' in /tf_static, /tf or RealSense extrinsics (gravity needs it; "
                   "use --imu-topic none to read the bag without the IMU)");
  }

  // Long because it is one sequence whose steps feed each other: tf, each IMU topic's messages
  // (one combined topic or an accelerometer + gyro pair, stamps checked), their frames'
  // rotation to the camera, one merged time-ordered stream, then the gravity source.
  void LoadImu(const BagTopicChoice& choice, const std::vector<BagTopicInfo>& topics) {
    imu_topics_ = choice.imu;
    if (imu_topics_.empty()) {
      details_["gravity"] = "no IMU topic";
      return;
    }
    TfTree tf;
    for (const char* name : {"/tf_static", "/tf"}) {
      const BagTopicInfo* t = nullptr;
      if (!HasTopic(topics, name, &t) || t->type != "tf2_msgs/TFMessage") continue;
      for (const rosbag::MessageInstance& m : Messages(name))
        if (auto msg = m.instantiate<tf2_msgs::TFMessage>())
          for (const auto& x : msg->transforms) tf.Add(x, std::string(name) == "/tf_static");
    }
    // Read each topic; stamps that go backwards are reported and the message skipped.
    struct Reading {
      double t;
      sensor_msgs::Imu msg;
    };
    std::vector<std::vector<Reading>> per_topic;
    std::vector<Eigen::Quaterniond> cam_from_topic;
    Json frames = Json::array();
    for (const std::string& topic : imu_topics_) {
      std::vector<Reading> r;
      size_t index = 0;
      size_t backwards = 0;
      for (const rosbag::MessageInstance& m : Messages(topic)) {
        const auto msg = m.instantiate<sensor_msgs::Imu>();
        const size_t k = index++;
        if (!msg) continue;
        const double t = msg->header.stamp.isZero() ? ToSeconds(m.getTime()) : ToSeconds(msg->header.stamp);
        if (!r.empty() && t < r.back().t) {
          if (backwards++ == 0)
            Warn(path_ + ": " + topic + " message " + std::to_string(k) + ": stamp " +
                 FormatDouble(t) + " goes backwards (previous " + FormatDouble(r.back().t) +
                 "); such messages are skipped");
          continue;
        }
        if (!r.empty() && t == r.back().t) continue;  // A duplicate stamp adds nothing.
        r.push_back({t, *msg});
      }
      if (backwards > 1)
        Warn(path_ + ": " + topic + ": " + std::to_string(backwards) +
             " messages with stamps going backwards skipped in all");
      if (r.empty()) ThrowError(path_, 0, topic, "no readable sensor_msgs/Imu messages");
      std::string how;
      cam_from_topic.push_back(CamFrom(topic, r.front().msg.header.frame_id, tf, topics, &how));
      frames.push_back({{"topic", topic}, {"frame_id", r.front().msg.header.frame_id}, {"to_depth", how}});
      per_topic.push_back(std::move(r));
    }
    // One time-ordered stream in the first topic's frame (the gyro of a second topic rotated into
    // it); samples at the same stamp merged.
    cam_from_imu_ = cam_from_topic[0];
    std::map<double, ImuSample> merged;
    for (size_t k = 0; k < per_topic.size(); ++k) {
      const Eigen::Quaterniond first_from_this = cam_from_topic[0].conjugate() * cam_from_topic[k];
      for (const Reading& r : per_topic[k]) {
        ImuSample& s = merged[r.t];
        s.t_s = r.t;
        const auto& m = r.msg;
        if (HasOrientation(m) && k == 0) {
          s.has_orientation = true;
          s.world_from_imu = Eigen::Quaterniond(m.orientation.w, m.orientation.x, m.orientation.y,
                                                m.orientation.z);
        }
        if (HasAccel(m)) {
          s.has_accel = true;
          s.accel_mps2 = first_from_this * Eigen::Vector3d(m.linear_acceleration.x,
                                                           m.linear_acceleration.y,
                                                           m.linear_acceleration.z);
        }
        if (HasGyro(m)) {
          s.has_gyro = true;
          s.gyro_radps = first_from_this * Eigen::Vector3d(m.angular_velocity.x,
                                                           m.angular_velocity.y,
                                                           m.angular_velocity.z);
        }
      }
    }
    std::vector<ImuSample> samples;
    bool orientation = false, accel = false, gyro = false;
    for (auto& [t, s] : merged) {
      if (!s.has_orientation && !s.has_accel && !s.has_gyro) continue;
      orientation |= s.has_orientation;
      accel |= s.has_accel;
      gyro |= s.has_gyro;
      samples.push_back(s);
    }
    const std::string source = path_ + ":" + Join(imu_topics_);
    std::string gravity;
    if (orientation) {
      imu_ = ImuStream(std::move(samples), source);
      gravity = "imu_orientation: the IMU's own orientation (orientation_covariance[0] != -1)";
    } else if (accel && gyro && options_.imu_filter) {
      imu_ = ImuStream(MahonyAttitudeFilter(samples, options_.attitude_filter), source, true);
      gravity = "imu_filter: Mahony filter of gyro + accelerometer (kp " +
                FormatDouble(options_.attitude_filter.kp) + " /s, ki " +
                FormatDouble(options_.attitude_filter.ki) + " /s^2)";
    } else if (accel) {
      for (ImuSample& s : samples) s.has_gyro = false;
      imu_ = ImuStream(std::move(samples), source);
      gravity = gyro ? "accelerometer (filter turned off)" : "accelerometer (no gyro, no orientation)";
    } else {
      ThrowError(path_, 0, Join(imu_topics_),
                 "the IMU messages have neither an orientation nor an accelerometer reading: no "
                 "gravity (use --imu-topic none to read the bag without it)");
    }
    details_["gravity"] = gravity;
    details_["imu_frames"] = frames;
  }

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

}  // namespace

std::unique_ptr<Recording> OpenRosbagRecording(const std::string& path,
                                               const RecordingOptions& options) {
  return std::make_unique<RosbagRecording>(path, options);
}

}  // namespace trailpatch
