// Gravity from the dominant ground plane (no IMU): RANSAC on a subsampled organized cloud, then a
// least-squares refit on the inliers. The plane must face the camera and lie roughly below it
// (its up-normal within max_angle_from_prior_deg of prior_up_in_cam), so a wall never wins.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch {

struct GroundPlaneOptions {
  int iterations = 300;                 // RANSAC hypotheses.
  double inlier_threshold_m = 0.015;    // Point-to-plane distance of an inlier [m].
  int stride_px = 4;                    // Use every stride-th pixel in u and v.
  double min_inlier_fraction = 0.15;    // Of the valid sampled points; else no estimate.
  // Expected "up" in the camera frame: a camera pitched 45 deg down. [unit vector]
  Eigen::Vector3d prior_up_in_cam = Eigen::Vector3d(0.0, -0.7071067811865476, -0.7071067811865476);
  double max_angle_from_prior_deg = 60.0;  // Planes tilted more than this from the prior lose.
  uint64_t seed = 1;                       // RANSAC sampling seed (deterministic).
  bool Check(std::string* why = nullptr) const;
};

struct GroundPlaneResult {
  bool ok = false;
  Eigen::Vector3d up_normal = Eigen::Vector3d::Zero();  // Unit, toward the camera side.
  double offset_m = 0.0;               // Plane: up_normal . p + offset_m = 0 (camera height).
  double inlier_fraction = 0.0;
  int inliers = 0;
  std::string note;                    // Why not, when !ok.
  Eigen::Vector3d gravity_in_cam() const { return -up_normal; }
};

GroundPlaneResult EstimateGroundPlane(const DepthImage& depth, const Intrinsics& intrinsics,
                                      const GroundPlaneOptions& options = {});

}  // namespace trailpatch
