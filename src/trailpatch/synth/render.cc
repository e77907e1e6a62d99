#include "trailpatch/synth/render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

constexpr int kTile = 16;              // Cells per tile side (culling).
constexpr int kLiftBlock = 4;          // Cells per block side of the lift (divides kTile).
constexpr double kSubpixel = 256.0;    // Fixed-point steps per pixel of the rasteriser.
constexpr double kMaxNewtonTravel = 0.05;  // [m] Newton beyond this from t_up: use the marcher.
constexpr int kMaxNewton = 12;

struct Vertex {
  int64_t X = 0, Y = 0;  // Fixed-point image position.
  float inv_z = 0;       // 1 / optical z.
  bool ok = false;       // In front of the near plane.
  bool far = false;      // Beyond max_depth.
};

// Edge function of the fixed-point triangle: > 0 left of a->b (image coordinates).
inline int64_t Edge(const Vertex& a, const Vertex& b, int64_t px, int64_t py) {
  return (b.X - a.X) * (py - a.Y) - (b.Y - a.Y) * (px - a.X);
}

// Draws one triangle given counter-clockwise seen from above (world). Seen from above (the
// front side) it projects with negative signed area in (u right, v down); back faces, which
// the first crossing of a height field from above never is, are skipped.
void RasterTriangle(const Vertex& p0, const Vertex& q1, const Vertex& q2, int width, int height,
                    float hess, float* inv_z, float* hess_buf) {
  int64_t area = Edge(p0, q1, q2.X, q2.Y);
  if (area >= 0) return;
  // Swap to positive orientation: inside means all three edge functions >= 0 (inclusive, so
  // pixels on shared edges are drawn twice rather than never: watertight).
  const Vertex& p1 = q2;
  const Vertex& p2 = q1;
  area = -area;
  const int64_t xmin = std::min({p0.X, p1.X, p2.X}), xmax = std::max({p0.X, p1.X, p2.X});
  const int64_t ymin = std::min({p0.Y, p1.Y, p2.Y}), ymax = std::max({p0.Y, p1.Y, p2.Y});
  const int64_t S = static_cast<int64_t>(kSubpixel);
  // Pixel centres are at integer (u, v): ceil / floor of the fixed-point extent.
  auto ceil_div = [S](int64_t a) { return a >= 0 ? (a + S - 1) / S : -((-a) / S); };
  auto floor_div = [S](int64_t a) { return a >= 0 ? a / S : -((-a + S - 1) / S); };
  const int64_t u0 = std::max<int64_t>(0, ceil_div(xmin)), u1 = std::min<int64_t>(width - 1, floor_div(xmax));
  const int64_t v0 = std::max<int64_t>(0, ceil_div(ymin)), v1 = std::min<int64_t>(height - 1, floor_div(ymax));
  if (u0 > u1 || v0 > v1) return;
  const float inv_area = 1.0f / static_cast<float>(area);
  const float z0 = p0.inv_z, z1 = p1.inv_z, z2 = p2.inv_z;
  // Steps of each edge function per pixel in u and v.
  const int64_t a0 = -(p2.Y - p1.Y) * S, b0 = (p2.X - p1.X) * S;
  const int64_t a1 = -(p0.Y - p2.Y) * S, b1 = (p0.X - p2.X) * S;
  const int64_t a2 = -(p1.Y - p0.Y) * S, b2 = (p1.X - p0.X) * S;
  int64_t r0 = Edge(p1, p2, u0 * S, v0 * S), r1 = Edge(p2, p0, u0 * S, v0 * S),
          r2 = Edge(p0, p1, u0 * S, v0 * S);
  for (int64_t v = v0; v <= v1; ++v, r0 += b0, r1 += b1, r2 += b2) {
    int64_t w0 = r0, w1 = r1, w2 = r2;
    float* row = inv_z + v * width;
    float* hrow = hess_buf + v * width;
    for (int64_t u = u0; u <= u1; ++u, w0 += a0, w1 += a1, w2 += a2) {
      if ((w0 | w1 | w2) < 0) continue;
      const float iz = (static_cast<float>(w0) * z0 + static_cast<float>(w1) * z1 +
                        static_cast<float>(w2) * z2) * inv_area;
      if (iz > row[u]) {
        row[u] = iz;
        hrow[u] = hess;
      }
    }
  }
}

}  // namespace

void Box2d::Extend(const Box2d& b) {
  if (b.empty()) return;
  Extend(b.x_min, b.y_min);
  Extend(b.x_max, b.y_max);
}

void Box2d::Extend(double x, double y) {
  if (empty()) {
    x_min = x_max = x;
    y_min = y_max = y;
    return;
  }
  x_min = std::min(x_min, x);
  x_max = std::max(x_max, x);
  y_min = std::min(y_min, y);
  y_max = std::max(y_max, y);
}

bool RenderOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(grid_cell_m >= 0.002 && grid_cell_m <= 0.1)) return fail("render.grid_cell_m must be in [0.002, 0.1] m");
  if (!(near_m > 0 && near_m < max_depth_m)) return fail("render.near_m must be in (0, max_depth_m)");
  if (!(max_depth_m <= 20)) return fail("render.max_depth_m must be <= 20 m");
  if (!(tolerance_m > 0 && tolerance_m <= 1e-4)) return fail("render.tolerance_m must be in (0, 1e-4] m");
  if (!std::isfinite(sun_azimuth_deg) || !(sun_elevation_deg > 0 && sun_elevation_deg <= 90))
    return fail("render.sun_elevation_deg must be in (0, 90] deg (and the azimuth finite)");
  if (!(ambient >= 0 && ambient <= 1)) return fail("render.ambient must be in [0, 1]");
  return true;
}

Box2d TerrainRenderer::FrustumFootprint(const Intrinsics& k, const Eigen::Isometry3d& world_from_cam,
                                        double max_depth_m) {
  // The visible volume is the pyramid apex + far rectangle: its xy box is that of its 5 corners.
  Box2d b;
  const Eigen::Vector3d o = world_from_cam.translation();
  b.Extend(o.x(), o.y());
  const double us[2] = {-1.0, static_cast<double>(k.width)}, vs[2] = {-1.0, static_cast<double>(k.height)};
  for (double u : us)
    for (double v : vs) {
      const Eigen::Vector3d p = world_from_cam * Eigen::Vector3d((u - k.cx) / k.fx * max_depth_m,
                                                                 (v - k.cy) / k.fy * max_depth_m, max_depth_m);
      b.Extend(p.x(), p.y());
    }
  return b;
}

TerrainRenderer::TerrainRenderer(const Terrain& terrain, const Intrinsics& intrinsics,
                                 const RenderOptions& options, const Box2d& region, int threads)
    : terrain_(&terrain), intrinsics_(intrinsics), options_(options), region_(region) {
  ThrowIfInvalid(options_, "");
  ThrowIfInvalid(intrinsics_, "render intrinsics");
  if (region_.empty()) throw Error("render: empty region");
  const double c = options_.grid_cell_m;
  const double cells = (region_.x_max - region_.x_min) / c * ((region_.y_max - region_.y_min) / c);
  if (!(cells < 4e8)) throw Error("render: region too large for the proxy grid (" +
                                  std::to_string(static_cast<long long>(cells)) + " cells)");
  // Grid vertices at integer multiples of c (one cell of margin), whole tiles.
  const double gx0 = std::floor(region_.x_min / c) - 1, gy0 = std::floor(region_.y_min / c) - 1;
  gx0_ = gx0;
  gy0_ = gy0;
  ntx_ = static_cast<int>(std::ceil((region_.x_max / c + 1 - gx0) / kTile));
  nty_ = static_cast<int>(std::ceil((region_.y_max / c + 1 - gy0) / kTile));
  nx_ = ntx_ * kTile + 1;
  ny_ = nty_ * kTile + 1;
  region_ = {gx0 * c, (gx0 + nx_ - 1) * c, gy0 * c, (gy0 + ny_ - 1) * c};

  // Lift per block of kLiftBlock^2 cells: eps = M c^2 / 4 (see the header), M the distance-aware
  // Hessian bound over the block. Every triangle lies in one block; a vertex takes the largest
  // lift of the blocks around it, so each triangle's vertices are lifted by >= its block's eps.
  const int nbx = ntx_ * (kTile / kLiftBlock), nby = nty_ * (kTile / kLiftBlock);
  std::vector<double> block_lift(size_t(nbx) * nby);
  ParallelFor(block_lift.size(), threads, [&](size_t b) {
    const int bx = static_cast<int>(b % nbx), by = static_cast<int>(b / nbx);
    const double x0 = (gx0 + bx * kLiftBlock) * c, x1 = (gx0 + (bx + 1) * kLiftBlock) * c;
    const double y0 = (gy0 + by * kLiftBlock) * c, y1 = (gy0 + (by + 1) * kLiftBlock) * c;
    block_lift[b] = terrain_->HessianBound(x0, x1, y0, y1) * c * c / 4;
  });
  block_hess_.resize(block_lift.size());
  nbx_ = nbx;
  for (size_t b = 0; b < block_lift.size(); ++b) {
    max_lift_ = std::max(max_lift_, block_lift[b]);
    block_hess_[b] = static_cast<float>(block_lift[b] * 4 / (c * c));
  }
  heights_.assign(size_t(nx_) * ny_, 0.0f);
  ParallelFor(size_t(ny_), threads, [&](size_t j) {
    const int jy = static_cast<int>(j);
    const int by_lo = std::max(0, (jy - 1) / kLiftBlock), by_hi = std::min(nby - 1, jy / kLiftBlock);
    for (int i = 0; i < nx_; ++i) {
      const int bx_lo = std::max(0, (i - 1) / kLiftBlock), bx_hi = std::min(nbx - 1, i / kLiftBlock);
      double lift = 0;
      for (int by = by_lo; by <= by_hi; ++by)
        for (int bx = bx_lo; bx <= bx_hi; ++bx) lift = std::max(lift, block_lift[size_t(by) * nbx + bx]);
      const double h = terrain_->Height((gx0 + i) * c, (gy0 + jy) * c);
      // Slack: float rounding (2 ulp) so the stored value is still >= h + eps.
      heights_[j * nx_ + i] = static_cast<float>(h + lift + 1e-6 + 2.4e-7 * std::abs(h));
    }
  });
  tile_zmin_.assign(size_t(ntx_) * nty_, std::numeric_limits<float>::infinity());
  tile_zmax_.assign(size_t(ntx_) * nty_, -std::numeric_limits<float>::infinity());
  for (int ty = 0; ty < nty_; ++ty)
    for (int tx = 0; tx < ntx_; ++tx) {
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (int j = ty * kTile; j <= (ty + 1) * kTile; ++j)
        for (int i = tx * kTile; i <= (tx + 1) * kTile; ++i) {
          lo = std::min(lo, heights_[size_t(j) * nx_ + i]);
          hi = std::max(hi, heights_[size_t(j) * nx_ + i]);
        }
      tile_zmin_[size_t(ty) * ntx_ + tx] = lo;
      tile_zmax_[size_t(ty) * ntx_ + tx] = hi;
    }
  const double az = options_.sun_azimuth_deg * kPi / 180, el = options_.sun_elevation_deg * kPi / 180;
  sun_ = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  ray_xn_.resize(intrinsics_.width);
  ray_yn_.resize(intrinsics_.height);
  ray_z_.resize(size_t(intrinsics_.width) * intrinsics_.height);
  for (int u = 0; u < intrinsics_.width; ++u) ray_xn_[u] = (u - intrinsics_.cx) / intrinsics_.fx;
  for (int v = 0; v < intrinsics_.height; ++v) ray_yn_[v] = (v - intrinsics_.cy) / intrinsics_.fy;
  for (int v = 0; v < intrinsics_.height; ++v)
    for (int u = 0; u < intrinsics_.width; ++u)
      ray_z_[size_t(v) * intrinsics_.width + u] = 1.0 / std::sqrt(ray_xn_[u] * ray_xn_[u] + ray_yn_[v] * ray_yn_[v] + 1);
  Rng rng(terrain_->definition().seed, 0x74657874757265ull);  // "texture"
  lattice_.resize(256 * 256);
  for (float& l : lattice_) l = static_cast<float>(rng.Uniform());
}

void TerrainRenderer::DrawTile(int tx, int ty, const Eigen::Matrix3d& R, const Eigen::Vector3d& o,
                               std::vector<float>* inv_z, std::vector<float>* hess) const {
  const double c = options_.grid_cell_m;
  const int W = intrinsics_.width, H = intrinsics_.height;
  const double fx = intrinsics_.fx, fy = intrinsics_.fy, cx = intrinsics_.cx, cy = intrinsics_.cy;
  constexpr int N = kTile + 1;
  Vertex vert[N * N];
  for (int j = 0; j < N; ++j) {
    const int gj = ty * kTile + j;
    const double y = (gy0_ + gj) * c;
    for (int i = 0; i < N; ++i) {
      const int gi = tx * kTile + i;
      // Same arithmetic for a vertex whichever tile draws it: the mesh stays watertight.
      const Eigen::Vector3d p = R * (Eigen::Vector3d((gx0_ + gi) * c, y,
                                                     heights_[size_t(gj) * nx_ + gi]) - o);
      Vertex& v = vert[j * N + i];
      v.ok = p.z() > options_.near_m;
      if (!v.ok) continue;
      v.far = p.z() > options_.max_depth_m;
      const double iz = 1.0 / p.z();
      const double u = std::clamp(fx * p.x() * iz + cx, -1e6, 1e6);
      const double w = std::clamp(fy * p.y() * iz + cy, -1e6, 1e6);
      v.X = std::llround(u * kSubpixel);
      v.Y = std::llround(w * kSubpixel);
      v.inv_z = static_cast<float>(iz);
    }
  }
  float* buf = inv_z->data();
  float* hbuf = hess->data();
  for (int j = 0; j < kTile; ++j)
    for (int i = 0; i < kTile; ++i) {
      const float M = block_hess_[size_t((ty * kTile + j) / kLiftBlock) * nbx_ + (tx * kTile + i) / kLiftBlock];
      const Vertex& a = vert[j * N + i];
      const Vertex& b = vert[j * N + i + 1];
      const Vertex& cc = vert[(j + 1) * N + i + 1];
      const Vertex& d = vert[(j + 1) * N + i];
      if (!(a.ok && b.ok && cc.ok && d.ok)) continue;
      if (a.far && b.far && cc.far && d.far) continue;
      RasterTriangle(a, b, cc, W, H, M, buf, hbuf);
      RasterTriangle(a, cc, d, W, H, M, buf, hbuf);
    }
}

bool TerrainRenderer::TileInView(size_t t, double x0, double x1, double y0, double y1, const Eigen::Matrix3d& Rcw,
                                 const Eigen::Vector3d& o) const {
  const int W = intrinsics_.width, H = intrinsics_.height;
  // Cull the tile when its box is wholly behind, beyond or beside the view.
  int behind = 0, beyond = 0, left = 0, right = 0, top = 0, bottom = 0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p = Rcw * (Eigen::Vector3d(k & 1 ? x1 : x0, k & 2 ? y1 : y0,
                                                     k & 4 ? tile_zmax_[t] : tile_zmin_[t]) - o);
    if (p.z() <= options_.near_m) {
      ++behind;
      continue;
    }
    beyond += p.z() > options_.max_depth_m;
    const double u = intrinsics_.fx * p.x() / p.z() + intrinsics_.cx;
    const double v = intrinsics_.fy * p.y() / p.z() + intrinsics_.cy;
    left += u < -1;
    right += u > W;
    top += v < -1;
    bottom += v > H;
  }
  if (behind == 8 || beyond == 8) return false;
  return !(behind == 0 && (left == 8 || right == 8 || top == 8 || bottom == 8));
}

void TerrainRenderer::DrawProxy(const Eigen::Isometry3d& world_from_cam, std::vector<float>* inv_z,
                                std::vector<float>* hess) const {
  const Eigen::Matrix3d Rcw = world_from_cam.linear().transpose();
  const Eigen::Vector3d o = world_from_cam.translation();
  const double c = options_.grid_cell_m;
  const Box2d fp = FrustumFootprint(intrinsics_, world_from_cam, options_.max_depth_m);
  const int tx0 = std::max(0, static_cast<int>(std::floor((fp.x_min - region_.x_min) / (c * kTile))));
  const int tx1 = std::min(ntx_ - 1, static_cast<int>(std::floor((fp.x_max - region_.x_min) / (c * kTile))));
  const int ty0 = std::max(0, static_cast<int>(std::floor((fp.y_min - region_.y_min) / (c * kTile))));
  const int ty1 = std::min(nty_ - 1, static_cast<int>(std::floor((fp.y_max - region_.y_min) / (c * kTile))));
  for (int ty = ty0; ty <= ty1; ++ty)
    for (int tx = tx0; tx <= tx1; ++tx) {
      const size_t t = size_t(ty) * ntx_ + tx;
      const double x0 = region_.x_min + tx * kTile * c, x1 = x0 + kTile * c;
      const double y0 = region_.y_min + ty * kTile * c, y1 = y0 + kTile * c;
      if (TileInView(t, x0, x1, y0, y1, Rcw, o)) DrawTile(tx, ty, Rcw, o, inv_z, hess);
    }
}

// One Halley / Newton iteration loop with its bracket, acceptance tests and fallback: long
// because its exits (converged, accepted without another evaluation, silhouette, travelled too
// far) share the bracket and the last evaluation, and splitting it would pass them all around.
bool TerrainRenderer::RefineRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double dcz, double t_up,
                                double M_local, TerrainPoint* pt, double* t_hit, RenderedFrame* out) const {
  TerrainPoint& p = *pt;
  const double tol = options_.tolerance_m;
  const Eigen::Vector2d dxy(d.x(), d.y());
  const double dxy2 = dxy.squaredNorm();
  // f(t) = ray height above h; f' = d_z - grad h . d_xy; f'' = -d_xy^T Hess h d_xy.
  double df = 0, d2f = 0;
  bool have_hessian = false;
  // The first evaluation takes the Hessian only near rocks and steps (M > 1 /m), where it
  // is needed for Halley's step and to carry the normal to the final point; on open ground
  // one plain evaluation is enough. Later evaluations always take it.
  auto eval = [&](double t, bool hessian) {
    terrain_->Evaluate(o.x() + t * d.x(), o.y() + t * d.y(), &p, hessian);
    ++out->evaluations;
    df = d.z() - p.gradient.dot(dxy);
    d2f = hessian ? -dxy.dot(p.hessian * dxy) : 0.0;
    have_hessian = hessian;
    return o.z() + t * d.z() - p.height_m;
  };
  double t = t_up;
  double f = eval(t, M_local > 1.0);
  double t_lo = -1, t_hi = -1;  // Bracket once known: f(t_lo) > 0 > f(t_hi).
  bool done = false, fallback = false;
  for (int it = 0; it < kMaxNewton; ++it) {
    if (std::abs(f) <= tol) {
      done = true;
      break;
    }
    if (f > 0) t_lo = t; else t_hi = t;
    if (f > 0 && df >= 0) {  // Leaving the surface: the lifted mesh was hit at a silhouette.
      fallback = true;
      break;
    }
    // Halley's step (cubic convergence: the start can be mm away on small stones), Newton's
    // when Halley's is not a sound multiple of it (or f'' is not known: then they agree).
    const double newton = -f / df;
    const double denom = 2 * df * df - f * d2f;
    double step = newton;
    if (denom > 0) {
      const double halley = -2 * f * df / denom;
      if (halley * newton > 0 && std::abs(halley) <= 2 * std::abs(newton)) step = halley;
    }
    double tn = t + step;
    if (t_lo >= 0 && t_hi >= 0 && !(tn > t_lo && tn < t_hi)) tn = 0.5 * (t_lo + t_hi);
    if (!(std::abs(tn - t_up) <= kMaxNewtonTravel)) {
      fallback = true;
      break;
    }
    // Close enough without another evaluation: |f(tn)| <= M |d_xy|^2 max(|step|, |newton|)^2,
    // M the bound of the pixel's block (doubled: the step may reach the next block). The
    // gradient (the normal) is carried to tn with the Hessian when we have it, else it must
    // move by at most M |d_xy| s <= 5e-5 rad from the one we have (cos_incidence, shading).
    const double s = std::max(std::abs(tn - t), std::abs(newton));
    if (df < 0 && 2.0 * M_local * dxy2 * s * s <= 0.5 * tol &&
        (have_hessian || 2.0 * M_local * s <= 5e-5)) {
      if (have_hessian) p.gradient += p.hessian * ((tn - t) * dxy);
      t = tn;
      done = true;
      break;
    }
    t = tn;
    f = eval(t, true);
  }
  if (!done && !fallback && std::abs(f) <= tol) done = true;
  if (!done) {
    ++out->fallback_rays;
    // Start where the ray is known to be above h: t_up (or the camera if rounding broke that).
    double start = t_up;
    if (eval(start, false) < 0) start = 0;
    double th;
    if (!terrain_->IntersectRay(o, d, start, options_.max_depth_m * 1.05 / dcz, &th, tol)) return false;
    t = th;
    eval(t, false);
  }
  *t_hit = t;
  return true;
}

void TerrainRenderer::Render(const Eigen::Isometry3d& world_from_cam, RenderedFrame* out) const {
  const int W = intrinsics_.width, H = intrinsics_.height;
  const Eigen::Matrix3d Rwc = world_from_cam.linear();
  const Eigen::Vector3d o = world_from_cam.translation();

  // Stage 1: z-buffer of the lifted proxy, tile by tile over this frame's footprint.
  std::vector<float> inv_z(size_t(W) * H, 0.0f);
  std::vector<float> hess(size_t(W) * H, 0.0f);  // Hessian bound of the block that won the z-test.
  DrawProxy(world_from_cam, &inv_z, &hess);

  // Stage 2: exact refinement on the analytic surface.
  out->depth_m = DepthImage(W, H, kInvalidDepth);
  out->cos_incidence = Image<float>(W, H, 0.0f);
  if (options_.rgb) out->rgb = RgbImage(W, H, Rgb8{170, 190, 212});  // Sky / no return.
  else out->rgb = RgbImage();
  out->hits = out->fallback_rays = out->evaluations = 0;
  TerrainPoint p;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float iz = inv_z[size_t(v) * W + u];
      if (!(iz > 0)) continue;
      const double dcz = ray_z_[size_t(v) * W + u];  // Unit ray (xn, yn, 1) dcz, camera frame.
      const Eigen::Vector3d d = Rwc * Eigen::Vector3d(ray_xn_[u] * dcz, ray_yn_[v] * dcz, dcz);
      const double t_up = 1.0 / (static_cast<double>(iz) * dcz);
      double t;
      if (!RefineRay(o, d, dcz, t_up, hess[size_t(v) * W + u], &p, &t, out)) continue;
      const double z = t * dcz;
      if (!(z <= options_.max_depth_m) || !(z > 0)) continue;
      const Eigen::Vector3d n = Eigen::Vector3d(-p.gradient.x(), -p.gradient.y(), 1).normalized();
      const size_t idx = size_t(v) * W + u;
      out->depth_m.data[idx] = static_cast<float>(z);
      out->cos_incidence.data[idx] = static_cast<float>(std::max(0.0, -d.dot(n)));
      ++out->hits;
      if (options_.rgb) out->rgb.data[idx] = Shade(o.x() + t * d.x(), o.y() + t * d.y(), n, p.rock_height_m);
    }
}

float TerrainRenderer::Texture(double x, double y, float inv_scale, uint32_t offset) const {
  const float fx = static_cast<float>(x) * inv_scale, fy = static_cast<float>(y) * inv_scale;
  int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  ix -= fx < static_cast<float>(ix);  // floor
  iy -= fy < static_cast<float>(iy);
  const float tx = fx - static_cast<float>(ix), ty = fy - static_cast<float>(iy);
  // Lattice values from a 256 x 256 table (periodic; the octaves use different offsets).
  const uint32_t i = static_cast<uint32_t>(ix) + offset, j = static_cast<uint32_t>(iy) + 3 * offset;
  const uint32_t r0 = (j & 255u) << 8, r1 = ((j + 1) & 255u) << 8, c0 = i & 255u, c1 = (i + 1) & 255u;
  const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const float a = lattice_[r0 | c0], b = lattice_[r0 | c1], c = lattice_[r1 | c0], e = lattice_[r1 | c1];
  return (a + (b - a) * sx) * (1 - sy) + (c + (e - c) * sx) * sy;
}

Rgb8 TerrainRenderer::Shade(double x, double y, const Eigen::Vector3d& n, double rock_height_m) const {
  // Rock weight: 0 on bare ground, 1 once the rock term exceeds 1 cm (smoothstep).
  const float r = std::clamp(static_cast<float>(rock_height_m) * 100.0f, 0.0f, 1.0f);
  const float rock = r * r * (3 - 2 * r);
  const float tex = 0.72f + 0.4f * (0.6f * Texture(x, y, 1 / 0.04f, 0) + 0.4f * Texture(x, y, 1 / 0.011f, 97));
  const float light = static_cast<float>(options_.ambient + (1 - options_.ambient) * std::max(0.0, n.dot(sun_)));
  const float k = tex * light * 255.0f;
  auto byte = [](float v) { return static_cast<uint8_t>(std::clamp(v, 0.0f, 255.0f) + 0.5f); };
  Rgb8 out;
  out.r = byte((0.47f + (0.56f - 0.47f) * rock) * k);  // Brown ground -> grey stone.
  out.g = byte((0.36f + (0.56f - 0.36f) * rock) * k);
  out.b = byte((0.25f + (0.53f - 0.25f) * rock) * k);
  return out;
}

}  // namespace trailpatch
