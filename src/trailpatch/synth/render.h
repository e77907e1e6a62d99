// Ray casting of the analytic terrain into a depth (and shaded RGB) image.
//
// Every pixel (u, v) of the pinhole camera casts the ray o + t d, d = R (u - cx, v - cy, f)/|.|,
// and the depth is the optical z of its FIRST intersection with the height field h of
// synth/terrain.h. Two stages make that both exact and fast (>= 20 frames/s on 2 cores):
//
//  1. Conservative proxy. The terrain is sampled once on a grid of `grid_cell_m` (1 cm) and
//     every vertex is lifted by eps = M c^2 / 4 + rounding slack, M a bound on ||Hess h||_2 over
//     the 4 x 4-cell blocks around it (Terrain::HessianBound). Linear interpolation on a right
//     triangle with legs c errs by at most M R^2 / 2 = M c^2 / 4 (R = c / sqrt 2, its
//     circumradius), so the lifted mesh lies on or above h everywhere. The front faces of the
//     mesh are rasterised with a z-buffer (fixed-point edge functions, 1/256 px: watertight),
//     giving per pixel t_up, the first crossing of the lifted mesh. Since mesh >= h, the ray is
//     still above h at t_up and the first root of f(t) = o_z + t d_z - h(o_xy + t d_xy) is >= t_up.
//  2. Exact refinement on the analytic surface from t_up: Newton's step after a first plain
//     evaluation on open ground, Halley's (f'' = -d_xy^T Hess h d_xy) near rocks and steps,
//     bracketed once f changes sign, to |f| <= tolerance_m. An evaluation is skipped when the
//     bound M of the pixel's block proves the last step already lands within the tolerance
//     (|f(t + s)| <= M |d_xy|^2 s^2); the normal is then carried along with the Hessian. Most
//     ground pixels need one evaluation, rock pixels two (measured: ~1.5 per pixel). Where
//     Newton cannot be trusted (the ray leaves the surface, f' >= 0, at a silhouette the lifted
//     mesh grazed, or it wanders > 5 cm) the pixel falls back to Terrain::IntersectRay (exact
//     Lipschitz marching) from t_up. Occlusion comes from stage 1: the z-buffer keeps the nearest
//     crossing, so a pixel behind a rock sees the rock.
//
// Shading (for a human annotator, not photometry): Lambert with a fixed sun, albedo brown for
// ground and grey for rock (blend on the rock height term), modulated by two octaves of value
// noise (4 cm and 1.1 cm lattices, values from Rng(terrain seed)) fixed to world xy, so texture
// sticks to the terrain from frame to frame.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/synth/terrain.h"

namespace trailpatch {

struct Box2d {
  double x_min = 0, x_max = -1, y_min = 0, y_max = -1;  // [m] Empty when min > max.
  bool empty() const { return !(x_min <= x_max && y_min <= y_max); }
  void Extend(const Box2d& b);
  void Extend(double x, double y);
};

struct RenderOptions {
  double grid_cell_m = 0.01;      // [m] Proxy height-grid spacing.
  double near_m = 0.05;           // [m] Triangles with a vertex closer (optical z) are not drawn.
  double max_depth_m = 4.5;       // [m] No return beyond (the Kinect model drops > 4 m anyway).
  double tolerance_m = 1e-7;      // [m] Stop refining when the ray is this close to h vertically.
  bool rgb = true;                // Render the shaded colour image.
  double sun_azimuth_deg = 150;   // [deg] From world x towards y.
  double sun_elevation_deg = 50;  // [deg] Above the horizon.
  double ambient = 0.35;          // Fraction of light that is not directional.

  bool Check(std::string* why = nullptr) const;
};

struct RenderedFrame {
  DepthImage depth_m;           // Noise-free optical z [m]; NaN where no surface <= max_depth_m.
  Image<float> cos_incidence;   // cos(angle between the ray and the normal), 0 where no hit.
  RgbImage rgb;                 // Empty unless RenderOptions::rgb.
  size_t hits = 0;              // Pixels with a surface.
  size_t fallback_rays = 0;     // Pixels resolved by Terrain::IntersectRay.
  size_t evaluations = 0;       // Analytic terrain evaluations spent refining.
};

class TerrainRenderer {
 public:
  // Builds the lifted proxy grid over `region` (world xy; see FrustumFootprint) with `threads`
  // (0 = all cores; the grid does not depend on it). The terrain must outlive the renderer.
  TerrainRenderer(const Terrain& terrain, const Intrinsics& intrinsics, const RenderOptions& options,
                  const Box2d& region, int threads = 0);

  // Thread-safe; deterministic. Rays that leave `region` before hitting get no return.
  void Render(const Eigen::Isometry3d& world_from_cam, RenderedFrame* out) const;

  // The world xy box that contains every point the camera sees at optical depth <= max_depth_m.
  static Box2d FrustumFootprint(const Intrinsics& intrinsics, const Eigen::Isometry3d& world_from_cam,
                                double max_depth_m);

  const Box2d& region() const { return region_; }
  size_t grid_vertices() const { return heights_.size(); }
  double max_lift_m() const { return max_lift_; }

 private:
  void DrawTile(int tx, int ty, const Eigen::Matrix3d& cam_from_world, const Eigen::Vector3d& origin,
                std::vector<float>* inv_z, std::vector<float>* hess) const;
  // Render's stage 1: whether tile t (box [x0, x1] x [y0, y1], its z range) may be seen, and the
  // z-buffer of the lifted proxy over the frame's footprint.
  bool TileInView(size_t t, double x0, double x1, double y0, double y1, const Eigen::Matrix3d& cam_from_world,
                  const Eigen::Vector3d& origin) const;
  void DrawProxy(const Eigen::Isometry3d& world_from_cam, std::vector<float>* inv_z, std::vector<float>* hess) const;
  // Render's stage 2 for one pixel: the ray origin + t dir's hit on the analytic surface, from the
  // proxy's t_up (dcz: the unit ray's camera z; M_local: the pixel's Hessian bound). *p holds the
  // surface at the hit. False when the ray has no hit (after the fallback).
  bool RefineRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double dcz, double t_up, double M_local,
                 TerrainPoint* p, double* t_hit, RenderedFrame* out) const;

  const Terrain* terrain_;
  Intrinsics intrinsics_;
  RenderOptions options_;
  Box2d region_;
  double gx0_ = 0, gy0_ = 0;            // Grid origin in cells (integers): x_i = (gx0_ + i) c.
  int nx_ = 0, ny_ = 0;                 // Vertices.
  int ntx_ = 0, nty_ = 0;               // Tiles.
  std::vector<float> heights_;          // Lifted, row-major (y rows, x columns).
  std::vector<float> tile_zmin_, tile_zmax_;
  double max_lift_ = 0;
  std::vector<float> block_hess_;       // Hessian bound per lift block [1/m].
  int nbx_ = 0;                         // Lift blocks along x.
  Eigen::Vector3d sun_ = Eigen::Vector3d::UnitZ();
  std::vector<float> lattice_;          // Value-noise lattice, 256 x 256.

  std::vector<double> ray_xn_, ray_yn_, ray_z_;  // Pixel rays: (xn[u], yn[v], 1) * z[u, v] is unit.

  float Texture(double x, double y, float inv_scale, uint32_t offset) const;
 public:
  // Shaded colour of the terrain point (x, y) with upward unit normal n (see the header comment).
  Rgb8 Shade(double x, double y, const Eigen::Vector3d& normal, double rock_height_m) const;
};

}  // namespace trailpatch
