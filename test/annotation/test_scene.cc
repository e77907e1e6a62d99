#include "test_scene.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/util/error.h"

namespace trailpatch::test {
namespace {

// world_from_cam of a camera pitched 45 deg down looking along world +x (world z up).
Eigen::Quaterniond WorldFromCam() {
  const Eigen::Matrix3d level = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()) * level);
}

Eigen::Vector3d Ray(const Intrinsics& k, double u, double v) {
  return {(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0};
}

// Horizontal forward direction in the camera frame: [1 0 0] x g (the paper's step 5 direction).
Eigen::Vector3d Forward() { return Eigen::Vector3d::UnitX().cross(SceneGravity()).normalized(); }

}  // namespace

Eigen::Vector3d SceneGravity() { return Eigen::Vector3d(0, std::sqrt(0.5), std::sqrt(0.5)); }

Eigen::Vector3d RockCentre(const TestScene& s, int k) {
  const Eigen::Vector3d g = SceneGravity();
  const Eigen::Vector3d d = Ray(s.intrinsics, s.rock_pixel.x(), s.rock_pixel.y());
  const Eigen::Vector3d ground = d * (kCameraHeightM / d.dot(g));
  // The sphere's centre lies (radius - height) below the ground; the camera moves forward.
  return ground + g * (kRockRadiusM - kRockHeightM) - Forward() * (kStepM * k);
}

double SceneDepth(const TestScene& s, int k, double u, double v, bool* on_rock) {
  if (on_rock) *on_rock = false;
  const Eigen::Vector3d d = Ray(s.intrinsics, u, v);
  const Eigen::Vector3d g = SceneGravity();
  double t = std::numeric_limits<double>::quiet_NaN();
  if (d.dot(g) > 1e-9) t = kCameraHeightM / d.dot(g);
  // Ray-sphere: |t d - c|^2 = R^2.
  const Eigen::Vector3d c = RockCentre(s, k);
  const double a = d.squaredNorm(), b = -2 * d.dot(c), cc = c.squaredNorm() - kRockRadiusM * kRockRadiusM;
  const double disc = b * b - 4 * a * cc;
  if (disc >= 0) {
    const double ts = (-b - std::sqrt(disc)) / (2 * a);
    if (ts > 0 && (!(t > 0) || ts < t)) {
      t = ts;
      if (on_rock) *on_rock = true;
    }
  }
  return t;  // z of t d is t, since d.z = 1.
}

TestScene MakeScene(int width, int height, int frames) {
  TestScene s;
  s.frames = frames;
  const double f = 525.0 * width / 640.0;
  s.intrinsics.width = width;
  s.intrinsics.height = height;
  s.intrinsics.fx = s.intrinsics.fy = f;
  s.intrinsics.cx = width / 2.0;
  s.intrinsics.cy = height / 2.0;
  const double sx = width / 640.0, sy = height / 480.0;
  s.rock_pixel = Eigen::Vector2d(430 * sx, 300 * sy);
  s.ground_pixel = Eigen::Vector2d(180 * sx, 380 * sy);
  s.hole_u0 = 0;
  s.hole_u1 = static_cast<int>(40 * sx);
  s.hole_v0 = 0;
  s.hole_v1 = static_cast<int>(40 * sy);
  return s;
}

void WriteTestRecording(const TestScene& s, const std::string& dir) {
  CanonicalRecordingMeta meta;
  meta.sensor = "annotation-test-scene";
  meta.intrinsics = s.intrinsics;
  meta.depth_scale_m = 0.001;
  meta.cam_from_imu = Eigen::Quaterniond::Identity();
  CanonicalWriter writer(dir, meta);
  const Eigen::Quaterniond world_from_cam = WorldFromCam();
  const Eigen::Matrix3d cam_to_world = world_from_cam.toRotationMatrix();
  for (int k = 0; k < s.frames; ++k) {
    RawDepthImage depth(s.intrinsics.width, s.intrinsics.height);
    RgbImage rgb(s.intrinsics.width, s.intrinsics.height);
    for (int v = 0; v < s.intrinsics.height; ++v)
      for (int u = 0; u < s.intrinsics.width; ++u) {
        bool rock = false;
        const double z = SceneDepth(s, k, u, v, &rock);
        const bool hole = u >= s.hole_u0 && u < s.hole_u1 && v >= s.hole_v0 && v < s.hole_v1;
        if (!(z > 0) || hole) {
          depth(u, v) = 0;
          rgb(u, v) = Rgb8{20, 20, 30};
          continue;
        }
        depth(u, v) = static_cast<uint16_t>(std::lround(z * 1000.0));
        // Colour: a 10 cm checkerboard on the ground (world coordinates, moving with the camera
        // step), the rock brown, both shaded with depth so the pictures read as a scene.
        const Eigen::Vector3d p_world = cam_to_world * (Ray(s.intrinsics, u, v) * z);
        const double shade = std::clamp(1.6 - 0.5 * z, 0.4, 1.0);
        if (rock) {
          rgb(u, v) = Rgb8{uint8_t(150 * shade), uint8_t(100 * shade), uint8_t(60 * shade)};
        } else {
          const double wx = p_world.x() + kStepM * k, wy = p_world.y();
          const bool dark = (static_cast<long>(std::floor(wx / 0.1)) + static_cast<long>(std::floor(wy / 0.1))) % 2 != 0;
          const uint8_t c = uint8_t((dark ? 90 : 170) * shade);
          rgb(u, v) = Rgb8{c, uint8_t(c + 10 * shade), c};
        }
      }
    writer.WriteFrame(k, kFirstTimestampS + k / kFrameRateHz, depth, &rgb);
  }
  std::vector<ImuSample> imu;
  const int samples = static_cast<int>(std::ceil((s.frames / kFrameRateHz) * 100)) + 10;
  for (int i = 0; i < samples; ++i) {
    ImuSample m;
    m.t_s = kFirstTimestampS - 0.05 + i * 0.01;
    m.has_orientation = true;
    m.world_from_imu = world_from_cam;  // cam_from_imu = identity.
    imu.push_back(m);
  }
  writer.Finish(imu);
}

void WriteTestVideo(const std::string& path, int frames) {
  cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, cv::Size(320, 240));
  if (!w.isOpened()) ThrowError(path, "cannot create the test video (OpenCV MJPG writer)");
  for (int k = 0; k < frames; ++k) {
    cv::Mat m(240, 320, CV_8UC3, cv::Scalar(40, 90, 40));
    cv::circle(m, cv::Point(40 + (k * 4) % 240, 180), 20, cv::Scalar(60, 60, 200), cv::FILLED);
    cv::putText(m, std::to_string(k), cv::Point(20, 100), cv::FONT_HERSHEY_SIMPLEX, 3.0,
                cv::Scalar(255, 255, 255), 6);
    w.write(m);
  }
}

}  // namespace trailpatch::test
