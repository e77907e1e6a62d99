// Geometry of the 3D patch scene: the patch meshes and rims, the view angle that fits the cloud.
#include <algorithm>
#include <cmath>

#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>

#include "trailpatch/report/scene_internal.h"

namespace trailpatch {
namespace report_internal {
namespace {

// Moves surface points toward the eye (AppendPatchMesh's comment): `scale` times offset_m plus 4
// picture pixels' worth of depth, at most half the way.
struct TowardEye {
  Eigen::Vector3d eye;
  double offset_m, pixel_per_m;
  Eigen::Vector3d operator()(const Eigen::Vector3d& p, double scale) const {
    const Eigen::Vector3d ray = eye - p;
    const double dist = ray.norm();
    if (dist <= 1e-9) return Eigen::Vector3d::Zero();
    const double shift = std::min(scale * (offset_m + 4.0 * pixel_per_m * dist), 0.5 * dist);
    return shift / dist * ray;
  }
};

// The patch surface point above local xy u, in the world frame (Eq. 1).
Eigen::Vector3d SurfacePoint(const Patch& patch, const Eigen::Matrix3d& R, const Eigen::Vector2d& u) {
  const double kx = patch.k.x(), ky = patch.k.y();
  const Eigen::Vector3d local(u.x(), u.y(), 0.5 * (kx * u.x() * u.x() + ky * u.y() * u.y()));
  return R * local + patch.c;
}

// The surface triangles; returns how many points the boundary polyline has (the mesh's outer
// vertices, so the rim meets the surface's edge).
int AppendSurface(const Patch& patch, const Rgb8& colour, int grid, const TowardEye& shift,
                                           const PatchMeshArrays& out) {
  const Eigen::Matrix3d R = patch.Rotation();
  const double kx = patch.k.x(), ky = patch.k.y();
  const vtkIdType base = out.points->GetNumberOfPoints();
  auto add = [&](const Eigen::Vector2d& u) {
    Eigen::Vector3d p = SurfacePoint(patch, R, u);
    p += shift(p, 1.0);
    const Eigen::Vector3d n = R * Eigen::Vector3d(-kx * u.x(), -ky * u.y(), 1.0).normalized();
    out.points->InsertNextPoint(p.x(), p.y(), p.z());
    const float nf[3] = {float(n.x()), float(n.y()), float(n.z())};
    out.normals->InsertNextTypedTuple(nf);
    const unsigned char c[3] = {colour.r, colour.g, colour.b};
    out.colours->InsertNextTypedTuple(c);
  };
  auto tri = [&](vtkIdType a, vtkIdType b, vtkIdType c) {
    const vtkIdType ids[3] = {base + a, base + b, base + c};
    out.triangles->InsertNextCell(3, ids);
  };
  const double dx = patch.d.x(), dy = patch.d.y();
  if (patch.boundary == BoundaryType::kRectangle) {
    const int n = grid;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) add({dx * (2.0 * i / n - 1.0), dy * (2.0 * j / n - 1.0)});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const vtkIdType a = j * (n + 1) + i, b = a + 1, c = a + (n + 1), d = c + 1;
        tri(a, b, d);
        tri(a, d, c);
      }
    return 4 * n;
  }
  // Ellipse / circle: u = (dx rho cos t, dy rho sin t), rings rho = r / nr.
  const int nr = std::max(2, grid / 2), na = std::max(16, 2 * grid);
  add({0.0, 0.0});
  for (int r = 1; r <= nr; ++r)
    for (int a = 0; a < na; ++a) {
      const double t = 2.0 * kPi * a / na, rho = double(r) / nr;
      add({dx * rho * std::cos(t), dy * rho * std::sin(t)});
    }
  auto ring = [na](int r, int a) -> vtkIdType { return 1 + (r - 1) * na + (a % na); };
  for (int a = 0; a < na; ++a) tri(0, ring(1, a), ring(1, a + 1));
  for (int r = 1; r < nr; ++r)
    for (int a = 0; a < na; ++a) {
      tri(ring(r, a), ring(r + 1, a), ring(r + 1, a + 1));
      tri(ring(r, a), ring(r + 1, a + 1), ring(r, a + 1));
    }
  return na;
}

// The rim: a closed polyline in a darker shade, a little further toward the eye so it draws
// over the surface's edge.
void AppendRim(const Patch& patch, const Rgb8& colour, int rim_points, const TowardEye& shift,
               const PatchMeshArrays& out) {
  const std::vector<Eigen::Vector3d> rim = PatchBoundary(patch, rim_points);
  const vtkIdType rim_base = out.rim_points->GetNumberOfPoints();
  const unsigned char dark[3] = {static_cast<unsigned char>(colour.r * 0.55),
                                 static_cast<unsigned char>(colour.g * 0.55),
                                 static_cast<unsigned char>(colour.b * 0.55)};
  for (Eigen::Vector3d p : rim) {
    p += shift(p, 1.5);
    out.rim_points->InsertNextPoint(p.x(), p.y(), p.z());
    out.rim_colours->InsertNextTypedTuple(dark);
  }
  std::vector<vtkIdType> ids(rim.size() + 1);
  for (size_t i = 0; i < rim.size(); ++i) ids[i] = rim_base + vtkIdType(i);
  ids.back() = rim_base;
  out.rims->InsertNextCell(vtkIdType(ids.size()), ids.data());
}

}  // namespace

void AppendPatchMesh(const Patch& patch, const Rgb8& colour, int grid, double offset_m, double pixel_per_m,
                     const Eigen::Vector3d& eye, const PatchMeshArrays& out) {
  const TowardEye shift{eye, offset_m, pixel_per_m};
  AppendRim(patch, colour, AppendSurface(patch, colour, grid, shift, out), shift, out);
}

Eigen::Vector3d MedianPoint(std::vector<Eigen::Vector3f> pts) {
  Eigen::Vector3d m;
  for (int k = 0; k < 3; ++k) {
    auto mid = pts.begin() + pts.size() / 2;
    std::nth_element(pts.begin(), mid, pts.end(),
                     [k](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a[k] < b[k]; });
    m[k] = (*mid)[k];
  }
  return m;
}

float PercentileOf(std::vector<float> v, double p) {
  auto it = v.begin() + static_cast<ptrdiff_t>(std::lround(p * double(v.size() - 1)));
  std::nth_element(v.begin(), it, v.end());
  return *it;
}

double FitViewAngleDeg(vtkCamera& camera, const std::vector<Eigen::Vector3f>& pts,
                       const PatchSceneSpec& spec) {
  double p[3], f[3], u[3];
  camera.GetPosition(p);
  camera.GetDirectionOfProjection(f);
  camera.GetViewUp(u);
  const Eigen::Vector3d eye(p[0], p[1], p[2]), fwd(f[0], f[1], f[2]), up(u[0], u[1], u[2]);
  const Eigen::Vector3d right = fwd.cross(up).normalized();
  const double aspect = double(spec.width_px) / spec.height_px;
  std::vector<float> tx, ty;
  const size_t step = std::max<size_t>(1, pts.size() / 20000);
  for (size_t i = 0; i < pts.size(); i += step) {
    const Eigen::Vector3d d = pts[i].cast<double>() - eye;
    const double z = d.dot(fwd);
    if (z <= 1e-3) continue;  // Behind the camera: cannot be fitted by an angle.
    tx.push_back(float(std::abs(d.dot(right) / z) / aspect));
    ty.push_back(float(std::abs(d.dot(up) / z)));
  }
  if (tx.empty()) return 50.0;
  const double t = 1.05 * std::max(PercentileOf(tx, 0.98), PercentileOf(ty, 0.98));
  return std::clamp(2.0 * std::atan(t) * 180.0 / kPi, 10.0, 120.0);
}

}  // namespace report_internal
}  // namespace trailpatch
