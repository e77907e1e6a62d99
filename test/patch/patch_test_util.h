// Synthetic patches and neighbourhoods for the patch tests and benchmarks: known surfaces at
// random poses in front of a sensor at the origin (camera optical frame, z forward), sampled
// noise-free or with the Kinect range noise of FitOptions::noise.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "trailpatch/geometry/so3.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/patch/patch.h"
#include "trailpatch/util/random.h"

namespace trailpatch::test {

// Every surface type, in the order of SurfaceType.
inline constexpr SurfaceType kAllSurfaceTypes[] = {SurfaceType::kElliptic, SurfaceType::kHyperbolic,
                                                   SurfaceType::kCylindric, SurfaceType::kCircular,
                                                   SurfaceType::kPlane};

// Curvatures [1/m] of a given type: magnitudes 1.5..15 (rocks of radius 7 cm .. 70 cm), signs
// random, the pair well away (>= 5 tol) from the classification boundaries of tol = 0.1.
inline Eigen::Vector2d RandomCurvatures(SurfaceType type, Rng* rng) {
  auto mag = [&] { return rng->Uniform(1.5, 15.0); };
  auto sign = [&] { return rng->Uniform() < 0.5 ? -1.0 : 1.0; };
  switch (type) {
    case SurfaceType::kElliptic: {
      const double s = sign();
      const double a = mag();
      double b = mag();
      while (std::abs(a - b) < 0.5) b = mag();
      return {s * std::min(a, b), s * std::max(a, b)};
    }
    case SurfaceType::kHyperbolic: {
      const double s = sign();
      return {-s * mag(), s * mag()};
    }
    case SurfaceType::kCylindric: return {0.0, sign() * mag()};
    case SurfaceType::kCircular: {
      const double k = sign() * mag();
      return {k, k};
    }
    case SurfaceType::kPlane:
    default: return {0.0, 0.0};
  }
}

// A patch of `type` with half-sizes ~0.1 m, centre 1-2 m in front of the sensor and a random
// orientation whose normal faces the sensor (within 60 deg of the ray).
inline Patch RandomPatch(SurfaceType type, Rng* rng, double min_range_m = 1.0,
                         double max_range_m = 2.0) {
  Patch p;
  p.surface = type;
  p.boundary = BoundaryForSurface(type);
  p.k = RandomCurvatures(type, rng);
  const double range = rng->Uniform(min_range_m, max_range_m);
  const Eigen::Vector3d dir =
      Eigen::Vector3d(rng->Uniform(-0.4, 0.4), rng->Uniform(-0.3, 0.3), 1.0).normalized();
  p.c = range * dir;
  // Normal within 60 deg of the direction back to the sensor, random turn about it.
  Eigen::Vector3d n;
  do {
    n = Eigen::Vector3d(rng->Normal(), rng->Normal(), rng->Normal()).normalized();
  } while (n.dot(-dir) < 0.5);
  Eigen::Vector3d x = Eigen::Vector3d(rng->Normal(), rng->Normal(), rng->Normal());
  x = (x - x.dot(n) * n).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = n.cross(x);
  R.col(2) = n;
  p.r = LogSO3(R);
  const double dx = rng->Uniform(0.07, 0.1);
  const double dy = p.boundary == BoundaryType::kCircle ? dx : rng->Uniform(0.07, 0.1);
  p.d = {dx, dy};
  return p;
}

// Draws one sample of N(0, cov) with a fixed number of normal draws (3).
inline Eigen::Vector3d GaussianSample(const Eigen::Matrix3d& cov, Rng* rng) {
  const Eigen::Matrix3d L = cov.llt().matrixL();
  return L * Eigen::Vector3d(rng->Normal(), rng->Normal(), rng->Normal());
}

// Adds Kinect range noise (the FitOptions default model, sensor at the origin).
inline std::vector<Eigen::Vector3d> AddKinectNoise(const std::vector<Eigen::Vector3d>& points,
                                                   Rng* rng, const KinectNoiseModel& model = {}) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points)
    out.push_back(p + GaussianSample(model.Covariance(p, Eigen::Vector3d::Zero()), rng));
  return out;
}

// Angle [rad] between two directions.
inline double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// A rock-like benchmark neighbourhood: convex elliptic patch (kx = -4, ky = -2.5 1/m) 1.5 m in
// front of the sensor, 50 (or `count`) points with Kinect noise.
inline std::vector<Eigen::Vector3d> RockNeighbourhood(uint64_t seed, Patch* truth = nullptr,
                                                      int count = 50) {
  Rng rng(seed, 77);
  Patch p;
  p.surface = SurfaceType::kElliptic;
  p.boundary = BoundaryType::kEllipse;
  p.k = {-4.0, -2.5};
  p.c = {0.1, 0.3, 1.5};
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.5, -1.0).normalized();
  Eigen::Vector3d x = Eigen::Vector3d(1, 0, 0);
  x = (x - x.dot(n) * n).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = n.cross(x);
  R.col(2) = n;
  p.r = LogSO3(R);
  p.d = {0.09, 0.08};
  if (truth) *truth = p;
  return AddKinectNoise(SamplePatch(p, count, &rng), &rng);
}

}  // namespace trailpatch::test
