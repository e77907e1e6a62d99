// A small synthetic trailpatch-format recording with analytic geometry, for the annotation tests
// and the GUI test: a camera 1 m above flat ground, pitched 45 deg down (IMU orientation says
// so), a spherical rock of radius kRockRadiusM whose top sits kRockHeightM above the ground, and
// the camera moving forward kStepM per frame. Ray-cast exactly, quantized to 1 mm.
#pragma once

#include <Eigen/Core>
#include <string>

#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch::test {

constexpr double kCameraHeightM = 1.0;
constexpr double kRockRadiusM = 0.2;
constexpr double kRockHeightM = 0.1;
constexpr double kStepM = 0.01;
constexpr double kFirstTimestampS = 1000.0;
constexpr double kFrameRateHz = 30.0;

struct TestScene {
  Intrinsics intrinsics;
  int frames = 10;
  // Pixel [px] of frame 0 that the rock's top projects near, and a ground pixel away from it.
  Eigen::Vector2d rock_pixel = Eigen::Vector2d(430, 300);
  Eigen::Vector2d ground_pixel = Eigen::Vector2d(180, 380);
  // A band of rows [hole_v0, hole_v1) x columns [hole_u0, hole_u1) has no depth (0).
  int hole_u0 = 0, hole_u1 = 40, hole_v0 = 0, hole_v1 = 40;
};

// Gravity (unit, down) in the camera frame: (0, sin 45, cos 45).
Eigen::Vector3d SceneGravity();
// [m] The centre of the rock's sphere at frame k, in the camera frame.
Eigen::Vector3d RockCentre(const TestScene& s, int k);
// The scene at frame k: depth [m] along the ray of (u, v); NaN when no surface is hit.
double SceneDepth(const TestScene& s, int k, double u, double v, bool* on_rock = nullptr);

// Writes the recording (depth + RGB + imu.csv) into `dir`, which must not exist or be empty.
void WriteTestRecording(const TestScene& s, const std::string& dir);
// A scene of width x height pixels (Kinect-like intrinsics scaled), `frames` frames.
TestScene MakeScene(int width, int height, int frames);

// Writes an MJPG AVI of `frames` frames (320x240, 30 Hz) whose frame k shows k in big digits.
void WriteTestVideo(const std::string& path, int frames);

}  // namespace trailpatch::test
