// Synthetic depth images with known geometry for the saliency tests, and PCL conversions.
#pragma once

#include "pcl_oracle.h"  // test::ToPcl

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/util/random.h"

namespace trailpatch::test {

inline double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}
inline double AngleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return AngleDeg(Eigen::Vector3d(a.cast<double>()), Eigen::Vector3d(b.cast<double>()));
}

inline double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i];
}

// Ray through pixel (u, v) scaled to z = 1, so a hit at parameter t has depth t.
inline Eigen::Vector3d Ray(const Intrinsics& k, double u, double v) {
  return {(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0};
}

// Depth of the plane {p : n . p = d} (n unit) along every pixel's ray; NaN when it is behind the
// camera or farther than max_z.
inline DepthImage PlaneDepth(const Intrinsics& k, const Eigen::Vector3d& n, double d,
                             double max_z = 10.0) {
  DepthImage img(k.width, k.height, kInvalidDepth);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double nd = n.dot(Ray(k, u, v));
      if (std::abs(nd) < 1e-12) continue;
      const double t = d / nd;
      if (t > 0 && t < max_z) img(u, v) = static_cast<float>(t);
    }
  return img;
}

// Near side of the sphere (centre c, radius r) where it covers the pixel, else `background`.
inline DepthImage SphereDepth(const Intrinsics& k, const Eigen::Vector3d& c, double r,
                              float background = kInvalidDepth) {
  DepthImage img(k.width, k.height, background);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = Ray(k, u, v);
      const double a = d.squaredNorm(), b = d.dot(c), cc = c.squaredNorm() - r * r;
      const double disc = b * b - a * cc;
      if (disc < 0) continue;
      const double t = (b - std::sqrt(disc)) / a;
      if (t > 0) img(u, v) = static_cast<float>(t);
    }
  return img;
}

// The paraboloid z = z0 + (kx x^2 + ky y^2) / 2 in the camera frame (opening away from the
// camera for k > 0), nearest positive hit along each ray.
inline DepthImage ParaboloidDepth(const Intrinsics& k, double z0, double kx, double ky) {
  DepthImage img(k.width, k.height, kInvalidDepth);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = Ray(k, u, v);
      // t = z0 + t^2 (kx dx^2 + ky dy^2) / 2  ->  A t^2 - t + z0 = 0
      const double A = 0.5 * (kx * d.x() * d.x() + ky * d.y() * d.y());
      double t;
      if (std::abs(A) < 1e-12) {
        t = z0;
      } else {
        const double disc = 1.0 - 4.0 * A * z0;
        if (disc < 0) continue;
        t = (1.0 - std::sqrt(disc)) / (2.0 * A);
      }
      if (t > 0) img(u, v) = static_cast<float>(t);
    }
  return img;
}
// Its unit normal at p, toward the camera.
inline Eigen::Vector3d ParaboloidNormal(const Eigen::Vector3d& p, double kx, double ky) {
  Eigen::Vector3d n(kx * p.x(), ky * p.y(), -1.0);
  return n.normalized();
}

inline void AddNoise(DepthImage* d, double sigma_m, Rng* rng) {
  for (float& z : d->data)
    if (std::isfinite(z)) z = static_cast<float>(z + rng->Normal(0.0, sigma_m));
}

// The z channel of an organized PCL cloud as a depth image (NaN stays NaN).
template <typename PointT>
DepthImage DepthOf(const pcl::PointCloud<PointT>& c) {
  DepthImage d(static_cast<int>(c.width), static_cast<int>(c.height), kInvalidDepth);
  for (size_t i = 0; i < c.points.size(); ++i) d.data[i] = c.points[i].z;
  return d;
}

// True where no invalid pixel lies within `radius` px (Chebyshev) of the pixel.
inline Image<uint8_t> FarFromInvalid(const DepthImage& d, int radius) {
  Image<int> integral(d.width + 1, d.height + 1, 0);
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u)
      integral(u + 1, v + 1) = integral(u, v + 1) + integral(u + 1, v) - integral(u, v) +
                               (std::isfinite(d(u, v)) ? 0 : 1);
  Image<uint8_t> far(d.width, d.height, 0);
  for (int v = radius; v < d.height - radius; ++v)
    for (int u = radius; u < d.width - radius; ++u) {
      const int n = integral(u + radius + 1, v + radius + 1) -
                    integral(u - radius, v + radius + 1) - integral(u + radius + 1, v - radius) +
                    integral(u - radius, v - radius);
      far(u, v) = n == 0;
    }
  return far;
}

}  // namespace trailpatch::test
