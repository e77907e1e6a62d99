#include "trailpatch/sensor/ground_plane.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "trailpatch/util/random.h"

namespace trailpatch {

bool GroundPlaneOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (iterations < 1) return fail("ground_plane.iterations must be >= 1");
  if (!(inlier_threshold_m > 0)) return fail("ground_plane.inlier_threshold_m must be > 0");
  if (stride_px < 1) return fail("ground_plane.stride_px must be >= 1");
  if (!(min_inlier_fraction > 0 && min_inlier_fraction <= 1))
    return fail("ground_plane.min_inlier_fraction must be in (0, 1]");
  if (!(prior_up_in_cam.allFinite() && prior_up_in_cam.norm() > 0.5))
    return fail("ground_plane.prior_up_in_cam must be a unit vector");
  if (!(max_angle_from_prior_deg > 0 && max_angle_from_prior_deg <= 180))
    return fail("ground_plane.max_angle_from_prior_deg must be in (0, 180]");
  return true;
}

namespace {

// A plane n.p + d = 0 with the camera (origin) on its positive side: n points "up".
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  double d = 0;
};

void OrientTowardsCamera(Eigen::Vector3d* n, double* d) {
  if (*d < 0) {
    *n = -*n;
    *d = -*d;
  }
}

int CountInliers(const std::vector<Eigen::Vector3d>& pts, const Plane& plane, double threshold_m) {
  int count = 0;
  for (const auto& p : pts) count += std::abs(plane.n.dot(p) + plane.d) < threshold_m;
  return count;
}

// The valid depth pixels on a stride_px grid, back-projected.
std::vector<Eigen::Vector3d> SamplePoints(const DepthImage& depth, const Intrinsics& k,
                                          int stride_px) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(depth.size() / (stride_px * stride_px) + 1);
  for (int v = 0; v < depth.height; v += stride_px)
    for (int u = 0; u < depth.width; u += stride_px) {
      const float z = depth(u, v);
      if (std::isfinite(z) && z > 0) pts.push_back(k.Backproject(u, v, z).cast<double>());
    }
  return pts;
}

// RANSAC over planes through three random points whose normal is within
// max_angle_from_prior_deg of the prior up direction. *inliers = 0 when none is.
Plane RansacPlane(const std::vector<Eigen::Vector3d>& pts, const GroundPlaneOptions& o,
                  int* inliers) {
  const Eigen::Vector3d prior = o.prior_up_in_cam.normalized();
  const double cos_max = std::cos(o.max_angle_from_prior_deg * M_PI / 180.0);
  Rng rng(o.seed, 0x6d6f6e64ull);
  int best = 0;
  Plane best_plane;
  const size_t n = pts.size();
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::Vector3d& a = pts[rng.Below(n)];
    const Eigen::Vector3d& b = pts[rng.Below(n)];
    const Eigen::Vector3d& c = pts[rng.Below(n)];
    Plane plane;
    plane.n = (b - a).cross(c - a);
    const double len = plane.n.norm();
    if (len < 1e-9) continue;
    plane.n /= len;
    plane.d = -plane.n.dot(a);
    OrientTowardsCamera(&plane.n, &plane.d);
    if (plane.n.dot(prior) < cos_max) continue;
    const int count = CountInliers(pts, plane, o.inlier_threshold_m);
    if (count > best) {
      best = count;
      best_plane = plane;
    }
  }
  *inliers = best;
  return best_plane;
}

// Least-squares refit on the inliers (PCA), twice, to settle the inlier set.
Plane RefinePlane(const std::vector<Eigen::Vector3d>& pts, Plane best, double threshold_m) {
  for (int refine = 0; refine < 2; ++refine) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int m = 0;
    for (const auto& p : pts)
      if (std::abs(best.n.dot(p) + best.d) < threshold_m) {
        mean += p;
        ++m;
      }
    if (m < 3) break;
    mean /= m;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts)
      if (std::abs(best.n.dot(p) + best.d) < threshold_m) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Eigen::Vector3d nn = es.eigenvectors().col(0);
    double d = -nn.dot(mean);
    OrientTowardsCamera(&nn, &d);
    best.n = nn;
    best.d = d;
  }
  return best;
}

}  // namespace

GroundPlaneResult EstimateGroundPlane(const DepthImage& depth, const Intrinsics& k,
                                      const GroundPlaneOptions& o) {
  GroundPlaneResult r;
  const std::vector<Eigen::Vector3d> pts = SamplePoints(depth, k, o.stride_px);
  if (pts.size() < 50) {
    r.note = "too few valid depth pixels for a ground plane (" + std::to_string(pts.size()) + ")";
    return r;
  }
  int ransac_inliers = 0;
  const Plane ransac = RansacPlane(pts, o, &ransac_inliers);
  if (ransac_inliers == 0) {
    r.note = "no plane facing the camera within " + std::to_string(o.max_angle_from_prior_deg) +
             " deg of the expected up direction";
    return r;
  }
  const Plane plane = RefinePlane(pts, ransac, o.inlier_threshold_m);
  const int inliers = CountInliers(pts, plane, o.inlier_threshold_m);
  r.inliers = inliers;
  r.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(pts.size());
  r.up_normal = plane.n;
  r.offset_m = plane.d;
  if (r.inlier_fraction < o.min_inlier_fraction) {
    r.note = "dominant plane holds only " + std::to_string(int(100 * r.inlier_fraction)) +
             "% of the valid points (need " + std::to_string(int(100 * o.min_inlier_fraction)) + "%)";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace trailpatch
