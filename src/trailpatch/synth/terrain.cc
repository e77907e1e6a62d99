// Terrain construction (the evaluation tables of every term) and evaluation: height, gradient,
// Hessian, the differential-geometric truth (terrain.h's header comment has the formulas) and
// the ray intersection.
#include "trailpatch/synth/terrain.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

#include "trailpatch/synth/fast_math.h"
#include "trailpatch/synth/terrain_internal.h"
#include "trailpatch/util/error.h"

namespace trailpatch {

using synth_internal::kRockHessFactor;
using synth_internal::kRockSlopeFactor;
using synth_internal::kSlopeCellM;
using synth_internal::kPhiMax;
using synth_internal::kStepReach;
using synth_internal::RockExtent;

// ---------------------------------------------------------------------------------------------
// Terrain: construction. Each step precomputes one term's evaluation tables and adds its share
// of the global slope bound, in the order plane + waves + spline (= slope_base_), profile,
// steps, rocks (the bound's value depends on the order of the additions).

namespace {

// The uniform cubic B-spline basis matrix: B_a(t) = sum_m M[a][m] t^m.
constexpr double kBSplineBasis[4][4] = {{1.0 / 6, -3.0 / 6, 3.0 / 6, -1.0 / 6},
                                        {4.0 / 6, 0.0, -6.0 / 6, 3.0 / 6},
                                        {1.0 / 6, 3.0 / 6, 3.0 / 6, -3.0 / 6},
                                        {0.0, 0.0, 0.0, 1.0 / 6}};

}  // namespace

Terrain::Terrain(TerrainDefinition definition) : def_(std::move(definition)) {
  ThrowIfInvalid(def_, "terrain definition");
  InitWaves();
  slope_bound_ += std::hypot(def_.grade_x, def_.grade_y);
  InitSpline();
  slope_base_ = slope_bound_;  // Plane + waves + spline: the same everywhere.
  InitProfile();
  InitSteps();
  InitRocks();
}

void Terrain::InitWaves() {
  for (const GroundWave& w : def_.waves) {
    const double k = 2 * kPi / w.wavelength_m;
    wave_k_.push_back(k);
    wave_cx_.push_back(std::cos(w.direction_rad));
    wave_cy_.push_back(std::sin(w.direction_rad));
    wave_hess_bound_ += std::abs(w.amplitude_m) * k * k;
    slope_bound_ += std::abs(w.amplitude_m) * k;
  }
}

void Terrain::InitSpline() {
  if (def_.spline.nx == 0) return;
  // Power form of each cell, P = M^T C M with the uniform cubic B-spline basis matrix M, so an
  // evaluation is a 2D Horner scheme (exact algebra; the result differs from the basis-sum form
  // only by rounding).
  const auto& M = kBSplineBasis;
  const GroundSpline& g = def_.spline;
  spline_inv_spacing_ = 1.0 / g.spacing_m;
  auto control = [&](int i, int j) {
    return g.heights_m[size_t(std::clamp(j, 0, g.ny - 1)) * g.nx + size_t(std::clamp(i, 0, g.nx - 1))];
  };
  spline_cells_.assign(16 * size_t(g.nx + 4) * size_t(g.ny + 4), 0.0);
  for (int cj = -2; cj <= g.ny + 1; ++cj)
    for (int ci = -2; ci <= g.nx + 1; ++ci) {
      double* P = &spline_cells_[16 * (size_t(cj + 2) * (g.nx + 4) + size_t(ci + 2))];
      for (int n = 0; n < 4; ++n)
        for (int m = 0; m < 4; ++m) {
          double sum = 0;
          for (int b = 0; b < 4; ++b)
            for (int a = 0; a < 4; ++a) sum += M[a][m] * M[b][n] * control(ci - 1 + a, cj - 1 + b);
          P[4 * n + m] = sum;
        }
    }
  double cmax = 0;
  for (double c : def_.spline.heights_m) cmax = std::max(cmax, std::abs(c));
  const double sp = def_.spline.spacing_m;
  slope_bound_ += 2.13 * cmax / sp;
  wave_hess_bound_ += 6.25 * cmax / (sp * sp);
}

void Terrain::InitProfile() {
  if (def_.profile.empty()) return;
  // Power form of each profile cell (as the lattice's, in one dimension: Z and G coefficients
  // of t^0..t^3) and the difference bounds of the header comment over the clamped controls.
  const auto& M = kBSplineBasis;
  const TrailProfile& pr = def_.profile;
  const int n = static_cast<int>(pr.heights_m.size());
  profile_inv_spacing_ = 1.0 / pr.spacing_m;
  profile_inv_reach_ = 1.0 / pr.cross_reach_m;
  auto z = [&](int i) { return pr.heights_m[size_t(std::clamp(i, 0, n - 1))]; };
  auto g = [&](int i) { return pr.cross_slopes[size_t(std::clamp(i, 0, n - 1))]; };
  profile_cells_.assign(8 * size_t(n + 4), 0.0);
  for (int ci = -2; ci <= n + 1; ++ci) {
    double* P = &profile_cells_[8 * size_t(ci + 2)];
    for (int m = 0; m < 4; ++m)
      for (int a = 0; a < 4; ++a) {
        P[m] += M[a][m] * z(ci - 1 + a);
        P[4 + m] += M[a][m] * g(ci - 1 + a);
      }
  }
  for (int i = -2; i <= n + 1; ++i) {
    profile_dz1_ = std::max(profile_dz1_, std::abs(z(i + 1) - z(i)));
    profile_dg1_ = std::max(profile_dg1_, std::abs(g(i + 1) - g(i)));
    profile_dz2_ = std::max(profile_dz2_, std::abs(z(i + 1) - 2 * z(i) + z(i - 1)));
    profile_dg2_ = std::max(profile_dg2_, std::abs(g(i + 1) - 2 * g(i) + g(i - 1)));
    profile_gmax_ = std::max(profile_gmax_, std::abs(g(i)));
  }
  const double sp = pr.spacing_m;
  profile_dz1_ /= sp;
  profile_dg1_ /= sp;
  profile_dz2_ /= sp * sp;
  profile_dg2_ /= sp * sp;
  // Rounding of the power form and of the sums (values are O(|Z|), far below these margins).
  const double slack = 1e-12 * (1 + profile_dz1_ + profile_dg1_ + profile_gmax_);
  slope_bound_ += std::hypot(profile_dz1_ + profile_dg1_ * kPhiMax * pr.cross_reach_m, profile_gmax_) + slack;
}

void Terrain::InitSteps() {
  step_rise_before_.assign(def_.steps.size() + 1, 0.0);
  double step_slope = 0;
  for (size_t j = 0; j < def_.steps.size(); ++j) {
    const StepEdge& s = def_.steps[j];
    step_rise_before_[j + 1] = step_rise_before_[j] + s.rise_m;
    step_max_width_ = std::max(step_max_width_, s.width_m);
    step_slope = std::max(step_slope, std::abs(s.rise_m) / (2 * s.width_m));
  }
  // Edges are >= 10 widths apart, so the sech^2 tails of the others add < 1% (2 sech^2(5) ~ 7e-4).
  slope_bound_ += 1.01 * step_slope;
}

void Terrain::InitRocks() {
  if (def_.rocks.empty()) return;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  rock_ex_.resize(def_.rocks.size());
  rock_ey_.resize(def_.rocks.size());
  for (size_t i = 0; i < def_.rocks.size(); ++i) {
    const Rock& r = def_.rocks[i];
    RockExtent(r, &rock_ex_[i], &rock_ey_[i]);
    x0 = std::min(x0, r.x_m - rock_ex_[i]);
    x1 = std::max(x1, r.x_m + rock_ex_[i]);
    y0 = std::min(y0, r.y_m - rock_ey_[i]);
    y1 = std::max(y1, r.y_m + rock_ey_[i]);
    rocks_.push_back({r.x_m, r.y_m, std::cos(r.orientation_rad), std::sin(r.orientation_rad),
                      1.0 / (r.radius_major_m * r.radius_major_m),
                      1.0 / (r.radius_minor_m * r.radius_minor_m), r.height_m});
    rock_hess_.push_back(kRockHessFactor * std::abs(r.height_m) / (r.radius_minor_m * r.radius_minor_m));
  }
  cell_x0_ = x0;
  cell_y0_ = y0;
  ncx_ = static_cast<int>(std::floor((x1 - x0) / kRockCellM)) + 1;
  ncy_ = static_cast<int>(std::floor((y1 - y0) / kRockCellM)) + 1;
  BuildRockHash();
  slope_bound_ += RockSlopeShare(x1 - x0, y1 - y0);
}

void Terrain::RockCells(size_t i, double cell_m, int ncx, int ncy, int* ix0, int* ix1, int* iy0,
                        int* iy1) const {
  const Rock& r = def_.rocks[i];
  *ix0 = std::max(0, static_cast<int>(std::floor((r.x_m - rock_ex_[i] - cell_x0_) / cell_m)));
  *ix1 = std::min(ncx - 1, static_cast<int>(std::floor((r.x_m + rock_ex_[i] - cell_x0_) / cell_m)));
  *iy0 = std::max(0, static_cast<int>(std::floor((r.y_m - rock_ey_[i] - cell_y0_) / cell_m)));
  *iy1 = std::min(ncy - 1, static_cast<int>(std::floor((r.y_m + rock_ey_[i] - cell_y0_) / cell_m)));
}

void Terrain::BuildRockHash() {
  // Compressed rows: count the rocks of every cell, prefix-sum the counts, then fill.
  const size_t ncell = static_cast<size_t>(ncx_) * ncy_;
  std::vector<uint32_t> count(ncell + 1, 0);
  for (size_t i = 0; i < rocks_.size(); ++i) {
    int ix0, ix1, iy0, iy1;
    RockCells(i, kRockCellM, ncx_, ncy_, &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) ++count[size_t(iy) * ncx_ + ix + 1];
  }
  for (size_t c = 0; c < ncell; ++c) count[c + 1] += count[c];
  cell_start_ = count;
  cell_rocks_.resize(cell_start_.back());
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < rocks_.size(); ++i) {  // In index order: lists stay sorted.
    int ix0, ix1, iy0, iy1;
    RockCells(i, kRockCellM, ncx_, ncy_, &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) cell_rocks_[fill[size_t(iy) * ncx_ + ix]++] = static_cast<uint32_t>(i);
  }
}

double Terrain::RockSlopeShare(double span_x_m, double span_y_m) const {
  // The rocks' share of the global slope bound: the largest sum of 1.7174 |H| / b over the rocks
  // whose bounding box meets one cell of a 15 cm grid (the hash's cell size before it was
  // halved: the bound, which only tests compare with, keeps its value).
  const int nsx = static_cast<int>(std::floor(span_x_m / kSlopeCellM)) + 1;
  const int nsy = static_cast<int>(std::floor(span_y_m / kSlopeCellM)) + 1;
  std::vector<double> cell_slope(size_t(nsx) * nsy, 0.0);
  for (size_t i = 0; i < rocks_.size(); ++i) {
    const Rock& r = def_.rocks[i];
    int sx0, sx1, sy0, sy1;
    RockCells(i, kSlopeCellM, nsx, nsy, &sx0, &sx1, &sy0, &sy1);
    const double h = std::abs(r.height_m), b = r.radius_minor_m;
    for (int iy = sy0; iy <= sy1; ++iy)
      for (int ix = sx0; ix <= sx1; ++ix) cell_slope[size_t(iy) * nsx + ix] += kRockSlopeFactor * h / b;
  }
  return *std::max_element(cell_slope.begin(), cell_slope.end());
}


// ---------------------------------------------------------------------------------------------
// Terrain: evaluation.

void Terrain::Rocks(double x, double y, TerrainPoint* out, bool hessian) const {
  if (rocks_.empty()) return;
  const double fx = (x - cell_x0_) / kRockCellM, fy = (y - cell_y0_) / kRockCellM;
  if (!(fx >= 0 && fy >= 0 && fx < ncx_ && fy < ncy_)) return;
  const size_t c = size_t(static_cast<int>(fy)) * ncx_ + static_cast<int>(fx);
  for (uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
    const RockEval& r = rocks_[cell_rocks_[k]];
    const double dx = x - r.x, dy = y - r.y;
    const double u = r.c * dx + r.s * dy, v = -r.s * dx + r.c * dy;
    const double q = u * u * r.inv_a2 + v * v * r.inv_b2;
    if (q >= 1.0) continue;
    const double w = 1.0 - q, w2 = w * w;
    out->height_m += r.h * w2 * w;
    out->rock_height_m += r.h * w2 * w;
    // grad q = 2 R^T D (u, v).
    const double du = 2 * u * r.inv_a2, dv = 2 * v * r.inv_b2;
    const double qx = r.c * du - r.s * dv, qy = r.s * du + r.c * dv;
    const double gscale = -3 * r.h * w2;
    out->gradient.x() += gscale * qx;
    out->gradient.y() += gscale * qy;
    if (hessian) {
      // Hess q = 2 R^T D R.
      const double qxx = 2 * (r.c * r.c * r.inv_a2 + r.s * r.s * r.inv_b2);
      const double qxy = 2 * r.c * r.s * (r.inv_a2 - r.inv_b2);
      const double qyy = 2 * (r.s * r.s * r.inv_a2 + r.c * r.c * r.inv_b2);
      const double a = 6 * r.h * w;
      out->hessian(0, 0) += a * qx * qx + gscale * qxx;
      out->hessian(0, 1) += a * qx * qy + gscale * qxy;
      out->hessian(1, 1) += a * qy * qy + gscale * qyy;
    }
  }
}

void Terrain::Spline(double x, double y, TerrainPoint* out, bool hessian) const {
  const GroundSpline& g = def_.spline;
  if (g.nx == 0) return;
  // Cell (i, j) = floor of the lattice coordinates, (tu, tv) in [0, 1)^2 inside it. Cells are
  // clamped to [-2, n + 1]: beyond, all four controls of a cell are border values and the
  // surface is flat there either way.
  const double inv = spline_inv_spacing_;
  const double u = std::clamp((x - g.x0_m) * inv, -2.0, g.nx + 1.5);
  const double v = std::clamp((y - g.y0_m) * inv, -2.0, g.ny + 1.5);
  const double fu = std::floor(u), fv = std::floor(v);
  const double tu = u - fu, tv = v - fv;
  const size_t cell = size_t(static_cast<int>(fv) + 2) * (g.nx + 4) + size_t(static_cast<int>(fu) + 2);
  const double* P = &spline_cells_[16 * cell];  // P[4 n + m]: coefficient of tu^m tv^n.
  double A[4], Au[4], Auu[4];
  for (int n = 0; n < 4; ++n) {
    const double* q = P + 4 * n;
    A[n] = ((q[3] * tu + q[2]) * tu + q[1]) * tu + q[0];
    Au[n] = (3 * q[3] * tu + 2 * q[2]) * tu + q[1];
    Auu[n] = 6 * q[3] * tu + 2 * q[2];
  }
  out->height_m += ((A[3] * tv + A[2]) * tv + A[1]) * tv + A[0];
  out->gradient.x() += (((Au[3] * tv + Au[2]) * tv + Au[1]) * tv + Au[0]) * inv;
  out->gradient.y() += ((3 * A[3] * tv + 2 * A[2]) * tv + A[1]) * inv;
  if (hessian) {
    const double ii = inv * inv;
    out->hessian(0, 0) += (((Auu[3] * tv + Auu[2]) * tv + Auu[1]) * tv + Auu[0]) * ii;
    out->hessian(0, 1) += ((3 * Au[3] * tv + 2 * Au[2]) * tv + Au[1]) * ii;
    out->hessian(1, 1) += (6 * A[3] * tv + 2 * A[2]) * ii;
  }
}

void Terrain::Profile(double x, double y, TerrainPoint* out, bool hessian) const {
  const TrailProfile& pr = def_.profile;
  if (pr.heights_m.empty()) return;
  // Cell and parameter as in Spline() (clamped beyond the ends, where the profile is level).
  const int n = static_cast<int>(pr.heights_m.size());
  const double inv = profile_inv_spacing_;
  const double u = std::clamp((x - pr.x0_m) * inv, -2.0, n + 1.5);
  const double fu = std::floor(u), t = u - fu;
  const double* P = &profile_cells_[8 * size_t(static_cast<int>(fu) + 2)];
  const double Z = ((P[3] * t + P[2]) * t + P[1]) * t + P[0];
  const double Zt = ((3 * P[3] * t + 2 * P[2]) * t + P[1]) * inv;
  const double G = ((P[7] * t + P[6]) * t + P[5]) * t + P[4];
  const double Gt = ((3 * P[7] * t + 2 * P[6]) * t + P[5]) * inv;
  // phi (header comment), evaluated at y clamped to [-Y, Y], where phi' and phi'' vanish.
  const double Y = pr.cross_reach_m, iY = profile_inv_reach_;
  const double yc = std::clamp(y, -Y, Y), u2 = yc * yc * iY * iY, w = 1.0 - u2;
  const double phi = yc * (1.0 - u2 * (2.0 / 3 - u2 * 0.2)), dphi = w * w;
  out->height_m += Z + G * phi;
  out->gradient.x() += Zt + Gt * phi;
  out->gradient.y() += G * dphi;
  if (hessian) {
    const double ii = inv * inv;
    const double Ztt = (6 * P[3] * t + 2 * P[2]) * ii, Gtt = (6 * P[7] * t + 2 * P[6]) * ii;
    out->hessian(0, 0) += Ztt + Gtt * phi;
    out->hessian(0, 1) += Gt * dphi;
    out->hessian(1, 1) += G * (-4 * yc * iY * iY * w);
  }
}

void Terrain::Evaluate(double x, double y, TerrainPoint* out, bool hessian) const {
  out->height_m = def_.base_height_m + def_.grade_x * x + def_.grade_y * y;
  out->gradient = Eigen::Vector2d(def_.grade_x, def_.grade_y);
  out->hessian.setZero();
  out->rock_height_m = 0;
  for (size_t i = 0; i < wave_k_.size(); ++i) {
    const GroundWave& w = def_.waves[i];
    const double k = wave_k_[i];
    const double arg = k * (wave_cx_[i] * x + wave_cy_[i] * y) + w.phase_rad;
    double s, c;
    synth_internal::SinCos(arg, &s, &c);
    out->height_m += w.amplitude_m * s;
    const double g = w.amplitude_m * k * c;
    out->gradient.x() += g * wave_cx_[i];
    out->gradient.y() += g * wave_cy_[i];
    if (hessian) {
      const double hh = -w.amplitude_m * k * k * s;
      out->hessian(0, 0) += hh * wave_cx_[i] * wave_cx_[i];
      out->hessian(0, 1) += hh * wave_cx_[i] * wave_cy_[i];
      out->hessian(1, 1) += hh * wave_cy_[i] * wave_cy_[i];
    }
  }
  Spline(x, y, out, hessian);
  Profile(x, y, out, hessian);
  if (!def_.steps.empty()) {
    const auto& st = def_.steps;
    const double reach = kStepReach * step_max_width_;
    const size_t j0 = std::lower_bound(st.begin(), st.end(), x - reach,
                                       [](const StepEdge& e, double v) { return e.x_m < v; }) -
                      st.begin();
    out->height_m += step_rise_before_[j0];
    for (size_t j = j0; j < st.size() && st[j].x_m <= x + reach; ++j) {
      const double z = (x - st[j].x_m) / st[j].width_m;
      const double t = std::tanh(z), sech2 = 1 - t * t;
      out->height_m += 0.5 * st[j].rise_m * (1 + t);
      out->gradient.x() += 0.5 * st[j].rise_m / st[j].width_m * sech2;
      if (hessian) out->hessian(0, 0) -= st[j].rise_m / (st[j].width_m * st[j].width_m) * sech2 * t;
    }
  }
  Rocks(x, y, out, hessian);
  out->hessian(1, 0) = out->hessian(0, 1);
}

double Terrain::Height(double x, double y) const {
  TerrainPoint p;
  Evaluate(x, y, &p, false);
  return p.height_m;
}

double Terrain::BaseHeight(double x, double y) const {
  TerrainPoint p;
  Evaluate(x, y, &p, false);
  return p.height_m - p.rock_height_m;
}

void PrincipalCurvatures(const Eigen::Vector2d& g, const Eigen::Matrix2d& H, double* kmin,
                         double* kmax, Eigen::Vector3d* dir_kmin, Eigen::Vector3d* dir_kmax) {
  const double W2 = 1 + g.squaredNorm(), W = std::sqrt(W2);
  const Eigen::Matrix2d S = (Eigen::Matrix2d::Identity() - g * g.transpose() / W2) * H / W;
  const double half_tr = 0.5 * S.trace(), det = S.determinant();
  const double disc = std::sqrt(std::max(0.0, half_tr * half_tr - det));
  *kmin = half_tr - disc;
  *kmax = half_tr + disc;
  if (!dir_kmin && !dir_kmax) return;
  // Eigenvector of S for kmin: orthogonal to both rows of S - kmin I; take the better one.
  const Eigen::Vector2d a(S(0, 1), *kmin - S(0, 0)), b(*kmin - S(1, 1), S(1, 0));
  Eigen::Vector2d v = a.squaredNorm() >= b.squaredNorm() ? a : b;
  if (v.squaredNorm() < 1e-24 * (1 + S.squaredNorm())) v = Eigen::Vector2d(1, 0);  // Umbilic.
  const Eigen::Vector3d t = Eigen::Vector3d(v.x(), v.y(), g.dot(v)).normalized();
  const Eigen::Vector3d n = Eigen::Vector3d(-g.x(), -g.y(), 1).normalized();
  if (dir_kmin) *dir_kmin = t;
  // Principal directions are orthogonal in the tangent plane.
  if (dir_kmax) *dir_kmax = n.cross(t).normalized();
}

SurfaceTruth Terrain::Truth(double x, double y) const {
  TerrainPoint p;
  Evaluate(x, y, &p, true);
  SurfaceTruth t;
  t.point = Eigen::Vector3d(x, y, p.height_m);
  t.normal = Eigen::Vector3d(-p.gradient.x(), -p.gradient.y(), 1).normalized();
  PrincipalCurvatures(p.gradient, p.hessian, &t.kmin, &t.kmax, &t.dir_kmin, &t.dir_kmax);
  t.slope_deg = std::acos(std::min(1.0, t.normal.z())) * 180 / kPi;
  return t;
}

// Kept beside Evaluate() so that its calls inline (the renderer's hard pixels run it).
bool Terrain::IntersectRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                           double t_max, double* t_hit, double tol_m) const {
  TerrainPoint p;
  auto f = [&](double t, double* df) {
    Evaluate(o.x() + t * d.x(), o.y() + t * d.y(), &p, false);
    if (df) *df = d.z() - p.gradient.x() * d.x() - p.gradient.y() * d.y();
    return o.z() + t * d.z() - p.height_m;
  };
  const double dxy = std::hypot(d.x(), d.y());
  // Sphere tracing with a slope bound L valid over a window of the ray: inside the window f
  // (the ray's height above h) falls at most at rate L |d_xy| - d_z, so a step of f / rate
  // cannot cross the surface. Windows are kWindowM long (in t; short, so that one steep feature
  // such as a step edge only slows the march near it); L is recomputed per window.
  constexpr double kWindowM = 0.02;
  // Features shorter than this along the ray may be stepped over (documented in the header).
  constexpr double kMinStep = 1e-5;
  double t = t_min, ft = f(t, nullptr);
  if (ft < 0) return false;  // Origin below the surface.
  double window_end = t, rate = 0;
  double t_lo = t, t_hi = 0, f_hi = 0;
  bool bracket = false;
  for (long it = 0; it < 10000000 && !bracket; ++it) {
    if (ft <= tol_m) {
      *t_hit = t;
      return true;
    }
    if (t >= t_max) return false;
    if (t >= window_end) {
      window_end = std::min(t + kWindowM, t_max);
      const double xa = o.x() + t * d.x(), xb = o.x() + window_end * d.x();
      const double ya = o.y() + t * d.y(), yb = o.y() + window_end * d.y();
      rate = SlopeBound(std::min(xa, xb), std::max(xa, xb), std::min(ya, yb), std::max(ya, yb)) * dxy - d.z();
    }
    // Never beyond the window, where L is not known (rate <= 0: the ray cannot meet h in it).
    const double tn = rate > 0 ? std::min(t + std::max(ft / rate, kMinStep), window_end) : window_end;
    const double fn = f(tn, nullptr);
    if (fn <= 0) {
      t_lo = t;
      t_hi = tn;
      f_hi = fn;
      bracket = true;
    } else {
      t = tn;
      ft = fn;
    }
  }
  if (!bracket) return false;
  // f(t_lo) > 0 >= f(t_hi): safeguarded Newton (bisection when the step leaves the bracket).
  double tc = t_hi, df = 0, fc = f_hi;
  f(tc, &df);
  for (int it = 0; it < 200; ++it) {
    if (std::abs(fc) <= tol_m || t_hi - t_lo < 1e-13) break;
    double tn = (df < 0) ? tc - fc / df : 0.5 * (t_lo + t_hi);
    if (!(tn > t_lo && tn < t_hi)) tn = 0.5 * (t_lo + t_hi);
    tc = tn;
    fc = f(tc, &df);
    if (fc > 0) t_lo = tc; else t_hi = tc;
  }
  *t_hit = tc;
  return true;
}

}  // namespace trailpatch
