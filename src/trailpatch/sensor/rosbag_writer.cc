// Writes recordings as ROS 1 bags with rosbag::Bag::write (rosbag.h).
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float32.h>
#include <tf2_msgs/TFMessage.h>
#include <geometry_msgs/Transform.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "trailpatch/sensor/rosbag.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/parallel.h"

namespace trailpatch {
namespace {

// REP-103: the optical frame seen from the body-like camera_depth_frame (x forward, y left,
// z up): optical x = -y, y = -z, z = x.
Eigen::Matrix3d LinkFromOptical() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return r;
}

geometry_msgs::Quaternion ToMsg(const Eigen::Quaterniond& q) {
  geometry_msgs::Quaternion m;
  m.w = q.w();
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
  return m;
}

geometry_msgs::Transform Rotation(const Eigen::Quaterniond& q) {
  geometry_msgs::Transform t;
  t.rotation = ToMsg(q.normalized());
  return t;
}

}  // namespace

bool RosbagWriteOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (layout != "realsense2_camera" && layout != "realsense_viewer")
    return fail("layout '" + layout + "' is not realsense2_camera or realsense_viewer");
  if (depth_encoding != "16UC1" && depth_encoding != "32FC1" && depth_encoding != "mono16")
    return fail("depth encoding '" + depth_encoding + "' is not 16UC1, 32FC1 or mono16");
  if (imu != "orientation" && imu != "accel" && imu != "accel_gyro")
    return fail("imu '" + imu + "' is not orientation, accel or accel_gyro");
  if (compression != "none" && compression != "lz4" && compression != "bz2")
    return fail("compression '" + compression + "' is not none, lz4 or bz2");
  if (!(std::isfinite(time_base_s) && time_base_s >= 0)) return fail("time base must be >= 0 s");
  return true;
}

struct RosbagWriter::Impl {
  RosbagWriteOptions o;
  Intrinsics k;
  double scale = 0.001;
  Eigen::Quaterniond cam_from_imu;
  rosbag::Bag bag;
  RosbagWriteSummary summary;
  bool viewer = false;
  uint32_t seq = 0;
  std::string depth_topic, info_topic, rgb_topic, depth_frame = "camera_depth_optical_frame";

  // Header stamp of a time [s]; false below ROS time 0.
  bool Stamp(double t, ros::Time* out) const {
    const double s = t + o.time_base_s;
    if (!(s >= 0)) return false;
    *out = ros::Time().fromSec(s);
    return true;
  }
  // The bag's record time must be >= ros::TIME_MIN (1 ns); a header stamp may be 0.
  static ros::Time RecordTime(const ros::Time& stamp) { return std::max(stamp, ros::TIME_MIN); }
};

RosbagWriter::RosbagWriter(const std::string& path, const RosbagWriteOptions& options,
                           const Intrinsics& intrinsics, double depth_scale_m,
                           const Eigen::Quaterniond& cam_from_imu)
    : impl_(std::make_unique<Impl>()) {
  ThrowIfInvalid(options, "bag options", path);
  Impl& m = *impl_;
  m.o = options;
  m.k = intrinsics;
  m.scale = depth_scale_m;
  m.cam_from_imu = cam_from_imu.normalized();
  m.viewer = options.layout == "realsense_viewer";
  if (m.viewer) {
    m.depth_topic = "/device_0/sensor_0/Depth_0/image/data";
    m.info_topic = "/device_0/sensor_0/Depth_0/info/camera_info";
    m.rgb_topic = "/device_0/sensor_1/Color_0/image/data";
    m.depth_frame = "0";
  } else {
    m.depth_topic = "/camera/depth/image_rect_raw";
    m.info_topic = "/camera/depth/camera_info";
    m.rgb_topic = "/camera/color/image_raw";
  }
  try {
    m.bag.open(path, rosbag::bagmode::Write);
    m.bag.setCompression(options.compression == "lz4"   ? rosbag::compression::LZ4
                         : options.compression == "bz2" ? rosbag::compression::BZ2
                                                        : rosbag::compression::Uncompressed);
  } catch (const rosbag::BagException& e) {
    ThrowError(path, std::string("cannot write the bag: ") + e.what());
  }
  const ros::Time t0(std::max(1e-9, options.time_base_s));
  if (m.viewer) {
    std_msgs::Float32 units;
    units.data = static_cast<float>(options.depth_encoding == "16UC1" ? 0.001 : depth_scale_m);
    m.bag.write("/device_0/sensor_0/option/Depth_Units/value", t0, units);
    if (options.write_tf) {
      // ref_from_stream, the reference being the depth stream.
      m.bag.write("/device_0/sensor_0/Depth_0/tf/0", t0, Rotation(Eigen::Quaterniond::Identity()));
      m.bag.write("/device_0/sensor_1/Color_0/tf/0", t0, Rotation(Eigen::Quaterniond::Identity()));
      m.bag.write("/device_0/sensor_2/Accel_0/tf/0", t0, Rotation(m.cam_from_imu));
      m.bag.write("/device_0/sensor_2/Gyro_0/tf/0", t0, Rotation(m.cam_from_imu));
    }
  } else if (options.write_tf) {
    // realsense2_camera's static tree: camera_link -> camera_depth_frame -> optical, and the IMU
    // frames under camera_link, so that reading composes a three-edge chain.
    tf2_msgs::TFMessage tf;
    const Eigen::Quaterniond link_from_optical(LinkFromOptical());
    auto edge = [&](const std::string& parent, const std::string& child,
                    const Eigen::Quaterniond& q) {
      geometry_msgs::TransformStamped t;
      t.header.stamp = t0;
      t.header.frame_id = parent;
      t.child_frame_id = child;
      t.transform = Rotation(q);
      tf.transforms.push_back(t);
    };
    edge("camera_link", "camera_depth_frame", Eigen::Quaterniond::Identity());
    edge("camera_depth_frame", "camera_depth_optical_frame", link_from_optical);
    edge("camera_link", "camera_color_frame", Eigen::Quaterniond::Identity());
    edge("camera_color_frame", "camera_color_optical_frame", link_from_optical);
    for (const char* imu : {"camera_imu_optical_frame", "camera_accel_optical_frame",
                            "camera_gyro_optical_frame"})
      edge("camera_link", imu, link_from_optical * m.cam_from_imu);
    m.bag.write("/tf_static", t0, tf);
  }
}

RosbagWriter::~RosbagWriter() {
  if (impl_ && impl_->bag.isOpen()) impl_->bag.close();
}

void RosbagWriter::WriteFrame(double t_s, const RawDepthImage* raw, const DepthImage* depth_m,
                              const RgbImage* rgb) {
  Impl& m = *impl_;
  ros::Time stamp;
  if (!m.Stamp(t_s, &stamp))
    ThrowError(m.bag.getFileName(), 0, "frame at t=" + std::to_string(t_s),
               "stamp below ROS time 0 (use a time base)");
  const int w = m.k.width, h = m.k.height;
  sensor_msgs::Image img;
  img.header.seq = m.seq;
  img.header.stamp = stamp;
  img.header.frame_id = m.depth_frame;
  img.width = w;
  img.height = h;
  img.is_bigendian = 0;
  const std::string& enc = m.o.layout == "realsense_viewer" && m.o.depth_encoding == "16UC1"
                               ? std::string("mono16")  // The Viewer's own encoding.
                               : m.o.depth_encoding;
  img.encoding = enc;
  const size_t n = size_t(w) * h;
  if (enc == "32FC1") {
    img.step = 4 * w;
    img.data.resize(4 * n);
    // Metres exactly as RawToMetres makes them from integers, so 32FC1 is bit-exact too.
    const float scale = static_cast<float>(m.scale);
    for (size_t p = 0; p < n; ++p) {
      float z = kInvalidDepth;
      if (depth_m) z = depth_m->data[p];
      else if (raw->data[p] != 0) z = static_cast<float>(raw->data[p]) * scale;
      std::memcpy(img.data.data() + 4 * p, &z, 4);
    }
  } else {
    // 16UC1 is millimetres by convention; mono16 is in the source's units (Depth_Units).
    const double unit = enc == "16UC1" || (m.o.depth_encoding == "16UC1") ? 0.001 : m.scale;
    img.step = 2 * w;
    img.data.resize(2 * n);
    for (size_t p = 0; p < n; ++p) {
      uint16_t v = 0;
      if (raw && std::abs(m.scale - unit) < 1e-15) {
        v = raw->data[p];
      } else {
        const double z = raw ? (raw->data[p] ? raw->data[p] * m.scale : NAN) : depth_m->data[p];
        const double u = std::round(z / unit);
        v = std::isfinite(z) && z > 0 && u < 65536 ? static_cast<uint16_t>(u) : 0;
      }
      std::memcpy(img.data.data() + 2 * p, &v, 2);
    }
  }
  sensor_msgs::CameraInfo info;
  info.header = img.header;
  info.width = w;
  info.height = h;
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  info.K = {m.k.fx, 0, m.k.cx, 0, m.k.fy, m.k.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {m.k.fx, 0, m.k.cx, 0, 0, m.k.fy, m.k.cy, 0, 0, 0, 1, 0};
  // realsense2_camera publishes a CameraInfo with every image; the Viewer writes one.
  const ros::Time record = Impl::RecordTime(stamp);
  if (!m.viewer || m.seq == 0) m.bag.write(m.info_topic, record, info);
  m.bag.write(m.depth_topic, record, img);
  if (rgb && !rgb->empty()) {
    sensor_msgs::Image c;
    c.header.seq = m.seq;
    c.header.stamp = stamp;
    c.header.frame_id = m.viewer ? "1" : "camera_color_optical_frame";
    c.width = w;
    c.height = h;
    c.encoding = "rgb8";
    c.step = 3 * w;
    c.data.resize(3 * n);
    std::memcpy(c.data.data(), rgb->data.data(), 3 * n);
    m.bag.write(m.rgb_topic, record, c);
    ++m.summary.rgb_frames;
  }
  ++m.seq;
  ++m.summary.frames;
}

void RosbagWriter::WriteImu(const std::vector<ImuSample>& samples) {
  Impl& m = *impl_;
  const bool orientation = m.o.imu == "orientation", gyro = m.o.imu != "accel";
  const bool separate = m.viewer || m.o.separate_imu_topics;
  const std::string accel_topic = m.viewer ? "/device_0/sensor_2/Accel_0/imu/data"
                                  : separate ? "/camera/accel/sample"
                                             : "/camera/imu";
  const std::string gyro_topic =
      m.viewer ? "/device_0/sensor_2/Gyro_0/imu/data" : "/camera/gyro/sample";
  const std::string frame = m.viewer ? "2" : separate ? "camera_accel_optical_frame"
                                                      : "camera_imu_optical_frame";
  const std::string gyro_frame = m.viewer ? "2" : "camera_gyro_optical_frame";
  auto empty_msg = [&](const ros::Time& t, const std::string& f) {
    sensor_msgs::Imu msg;
    msg.header.stamp = t;
    msg.header.frame_id = f;
    msg.orientation_covariance[0] = -1;  // REP 145: not provided.
    msg.angular_velocity_covariance[0] = -1;
    msg.linear_acceleration_covariance[0] = -1;
    return msg;
  };
  for (size_t i = 0; i < samples.size(); ++i) {
    const ImuSample& s = samples[i];
    ros::Time t;
    if (!m.Stamp(s.t_s, &t)) {
      ++m.summary.imu_samples_dropped;
      continue;
    }
    // The gyro: measured, or the rotation to the next orientation over the time step.
    bool has_gyro = s.has_gyro;
    Eigen::Vector3d w = s.gyro_radps;
    if (!has_gyro && gyro && s.has_orientation) {
      const size_t j = i + 1 < samples.size() ? i + 1 : i - (i > 0);
      if (j != i && samples[j].has_orientation) {
        const Eigen::Quaterniond a = i < j ? s.world_from_imu : samples[j].world_from_imu;
        const Eigen::Quaterniond b = i < j ? samples[j].world_from_imu : s.world_from_imu;
        const Eigen::AngleAxisd d(a.conjugate() * b);
        w = d.axis() * d.angle() / std::abs(samples[j].t_s - s.t_s);
        has_gyro = true;
      }
    }
    sensor_msgs::Imu msg = empty_msg(t, frame);
    if (orientation && s.has_orientation) {
      msg.orientation = ToMsg(s.world_from_imu);
      msg.orientation_covariance[0] = 0;
    }
    if (s.has_accel) {
      msg.linear_acceleration.x = s.accel_mps2.x();
      msg.linear_acceleration.y = s.accel_mps2.y();
      msg.linear_acceleration.z = s.accel_mps2.z();
      msg.linear_acceleration_covariance[0] = 0;
    }
    sensor_msgs::Imu gmsg = empty_msg(t, gyro_frame);
    sensor_msgs::Imu* gyro_target = separate ? &gmsg : &msg;
    if (gyro && has_gyro) {
      gyro_target->angular_velocity.x = w.x();
      gyro_target->angular_velocity.y = w.y();
      gyro_target->angular_velocity.z = w.z();
      gyro_target->angular_velocity_covariance[0] = 0;
    }
    m.bag.write(accel_topic, Impl::RecordTime(t), msg);
    ++m.summary.imu_messages;
    if (separate && gyro && has_gyro) {
      m.bag.write(gyro_topic, Impl::RecordTime(t), gmsg);
      ++m.summary.imu_messages;
    }
  }
}

RosbagWriteSummary RosbagWriter::Close() {
  impl_->bag.close();
  return impl_->summary;
}

RosbagWriteSummary WriteRosbag(const Recording& rec, const std::string& path,
                               const RosbagWriteOptions& options, int threads,
                               std::vector<std::string>* skipped) {
  const double scale = rec.depth_scale_m() > 0 ? rec.depth_scale_m() : 0.001;
  RosbagWriter writer(path, options, rec.intrinsics(), scale, rec.cam_from_imu());
  const size_t n = rec.size(), chunk = 32;
  for (size_t start = 0; start < n; start += chunk) {
    const size_t end = std::min(n, start + chunk);
    std::vector<FrameReadResult> frames(end - start);
    ParallelFor(end - start, threads, [&](size_t k) { frames[k] = rec.TryRead(start + k); });
    for (size_t k = 0; k < frames.size(); ++k) {
      if (!frames[k].ok) {
        if (skipped) skipped->push_back(std::to_string(start + k) + ": " + frames[k].error);
        continue;
      }
      const Frame& f = frames[k].frame;
      const bool raw = !f.depth_raw.empty() && f.depth_scale_m == scale;
      writer.WriteFrame(f.timestamp_s, raw ? &f.depth_raw : nullptr, &f.depth_m,
                        f.rgb.empty() ? nullptr : &f.rgb);
    }
  }
  // IMU time = depth time + offset: a bag has one clock, the depth's.
  std::vector<ImuSample> imu = rec.imu().samples();
  for (ImuSample& s : imu) s.t_s -= rec.imu_time_offset_s();
  writer.WriteImu(imu);
  return writer.Close();
}

}  // namespace trailpatch
