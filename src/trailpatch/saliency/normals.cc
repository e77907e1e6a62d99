#include "trailpatch/saliency/normals.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "trailpatch/saliency/normal_batch.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

inline bool ValidPoint(const Eigen::Vector3f& p) { return std::isfinite(p.x() + p.y() + p.z()); }

}  // namespace

const OptionTableOf<NormalOptions>& NormalOptions::Table() {
  using O = NormalOptions;
  static const auto t =
      OptionTableOf<O>("normals")
          .Real("radius_m", &O::radius_m, Range::LeftOpen(0, 10), "m")
          .Real("focal_px", &O::focal_px, Range::AtLeast(0), "px (0 = from the intrinsics)")
          .Real("min_valid_fraction", &O::min_valid_fraction, Range::Closed(0, 1))
          .Int("min_valid_points", &O::min_valid_points, Range::AtLeast(3))
          .Int("min_half_window_px", &O::min_half_window_px, Range::Closed(1, 1000), "px");
  return t;
}

bool NormalOptions::Check(std::string* why) const { return Table().Check(*this, why); }

void IntegralMoments::Build(const OrganizedCloud& cloud) {
  if (cloud.width < 0 || cloud.height < 0 ||
      cloud.points.size() != size_t(cloud.width) * size_t(cloud.height))
    ThrowError("", 0, "cloud", "point count does not match width x height");
  width_ = cloud.width;
  height_ = cloud.height;
  const size_t stride = size_t(width_ + 1) * kChannels;
  table_.resize(size_t(height_ + 1) * stride + 2);
  std::fill(table_.begin(), table_.begin() + stride, 0.0);
  table_.end()[-1] = table_.end()[-2] = 0.0;

  // Origin: mean of a sparse lattice of valid points. Any point near the data would do; it only
  // keeps the sums small so that window differences keep their digits.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (int v = 0; v < height_; v += 8)
    for (int u = 0; u < width_; u += 8) {
      const Eigen::Vector3f& p = cloud.at(u, v);
      if (ValidPoint(p)) {
        sum += p.cast<double>();
        ++n;
      }
    }
  origin_ = n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();

  IntegrateRows(cloud.points.data(), width_, height_, origin_, table_.data());
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))  // As SolveNormalBatch: same results.
#endif
void IntegralMoments::IntegrateRows(const Eigen::Vector3f* points, int width, int height,
                                    const Eigen::Vector3d& origin, double* table) {
  using internal::Double4;
  const double ox = origin.x(), oy = origin.y(), oz = origin.z();
  const size_t stride = size_t(width + 1) * kChannels;
  const Double4 zero = {0.0, 0.0, 0.0, 0.0};
  for (int v = 0; v < height; ++v) {
    const double* prev = table + size_t(v) * stride;
    double* cur = table + size_t(v + 1) * stride;
    std::fill(cur, cur + kChannels, 0.0);
    const Eigen::Vector3f* row = points + size_t(v) * width;
    // The row's running sums of channels 0-3, 4-7 and 8-9 (lanes 2 and 3 of the last stay 0).
    Double4 ra = zero, rb = zero, rc = zero;
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3f& p = row[u];
      if (ValidPoint(p)) {
        const double x = double(p.x()) - ox, y = double(p.y()) - oy, z = double(p.z()) - oz;
        ra += Double4{1.0, x, y, z};
        rb += Double4{x * x, x * y, x * z, y * y};
        rc += Double4{y * z, z * z, 0.0, 0.0};
      }
      // The entry is the one above plus the row's sums. Its last run of four also writes the
      // next entry's channels 0 and 1 (the row above's, plus 0): the next entry, the next row's
      // column 0 or the table's padding, all written after or zero.
      const double* a = prev + size_t(u + 1) * kChannels;
      double* c = cur + size_t(u + 1) * kChannels;
      Double4 a0, a1, a2;
      __builtin_memcpy(&a0, a, sizeof a0);
      __builtin_memcpy(&a1, a + 4, sizeof a1);
      __builtin_memcpy(&a2, a + 8, sizeof a2);
      a0 += ra;
      a1 += rb;
      a2 += rc;
      __builtin_memcpy(c, &a0, sizeof a0);
      __builtin_memcpy(c + 4, &a1, sizeof a1);
      __builtin_memcpy(c + 8, &a2, sizeof a2);
    }
  }
}

WindowMoments IntegralMoments::Window(int u0, int v0, int u1, int v1) const {
  WindowMoments w;
  double cov[6] = {};
  w.count = WindowCovariance(u0, v0, u1, v1, cov);
  if (w.count == 0) return w;
  // The mean needs the first-order sums again (WindowCovariance keeps the hot path lean).
  int64_t tl, tr, bl, br;
  ClippedOffsets(u0, v0, u1, v1, &tl, &tr, &bl, &br);
  const double* t = table_.data();
  for (int k = 1; k <= 3; ++k)
    w.mean[k - 1] = ((t[br + k] - t[tr + k]) - (t[bl + k] - t[tl + k])) / w.count + origin_[k - 1];
  w.covariance << cov[0], cov[1], cov[2], cov[1], cov[3], cov[4], cov[2], cov[4], cov[5];
  return w;
}

namespace internal {

// AVX2 where the CPU has it (chosen at load time), SSE2 otherwise; no FMA contraction
// (-ffp-contract=off), so both give bit-identical results.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void SolveNormalBatch(NormalBatch* b) {
  // Branch-free on purpose: every value is computed in every lane and then selected, so each
  // loop vectorises (see normal_batch.h). The root iteration is outside the lane loop so the lanes'
  // division chains overlap instead of waiting on each other.
  constexpr int n = kNormalBatch;
  float a00[n], a01[n], a02[n], a11[n], a12[n], a22[n], c0[n], c1[n], c2[n], l[n];
  int finite[n];
  for (int i = 0; i < n; ++i) {
    const float m = std::max(std::max(std::max(std::abs(b->cxx[i]), std::abs(b->cxy[i])),
                                      std::max(std::abs(b->cxz[i]), std::abs(b->cyy[i]))),
                             std::max(std::abs(b->cyz[i]), std::abs(b->czz[i])));
    // m > 0 and finite (NaN fails both comparisons).
    finite[i] = (m > 1e-30f) & (m < 3e38f);
    const float s = 1.0f / std::max(std::min(m, 3e38f), 1e-30f);
    a00[i] = b->cxx[i] * s;
    a01[i] = b->cxy[i] * s;
    a02[i] = b->cxz[i] * s;
    a11[i] = b->cyy[i] * s;
    a12[i] = b->cyz[i] * s;
    a22[i] = b->czz[i] * s;
    c2[i] = a00[i] + a11[i] + a22[i];
    c1[i] = a00[i] * a11[i] + a00[i] * a22[i] + a11[i] * a22[i] - a01[i] * a01[i] -
            a02[i] * a02[i] - a12[i] * a12[i];
    c0[i] = a00[i] * (a11[i] * a22[i] - a12[i] * a12[i]) -
            a01[i] * (a01[i] * a22[i] - a12[i] * a02[i]) +
            a02[i] * (a01[i] * a12[i] - a11[i] * a02[i]);
    l[i] = 0.0f;
  }
  // Halley's method (cubic convergence) from 0; see normal_batch.h.
  for (int it = 0; it < kRootIterations; ++it)
    for (int i = 0; i < n; ++i) {
      const float x = l[i];
      const float q = c0[i] - x * (c1[i] - x * (c2[i] - x));
      const float dq = -c1[i] + x * (2.0f * c2[i] - 3.0f * x);
      const float ddq = 2.0f * c2[i] - 6.0f * x;
      const float den = 2.0f * dq * dq - q * ddq;
      const float next = x - 2.0f * q * dq / std::max(den, 1e-30f);
      l[i] = (dq < 0.0f) & (den > 0.0f) ? next : x;  // Else at a multiple root: stay.
    }
  for (int i = 0; i < n; ++i) {
    // Null vector of M = A - l I: the largest cross product of two of its rows
    // r0 = (m00, a01, a02), r1 = (a01, m11, a12), r2 = (a02, a12, m22).
    const float m00 = a00[i] - l[i], m11 = a11[i] - l[i], m22 = a22[i] - l[i];
    const float e01 = a01[i], e02 = a02[i], e12 = a12[i];
    const float x01x = e01 * e12 - e02 * m11, x01y = e02 * e01 - m00 * e12,
                x01z = m00 * m11 - e01 * e01;
    const float x02x = e01 * m22 - e02 * e12, x02y = e02 * e02 - m00 * m22,
                x02z = m00 * e12 - e01 * e02;
    const float x12x = m11 * m22 - e12 * e12, x12y = e12 * e02 - e01 * m22,
                x12z = e01 * e12 - m11 * e02;
    const float n01 = x01x * x01x + x01y * x01y + x01z * x01z;
    const float n02 = x02x * x02x + x02y * x02y + x02z * x02z;
    const float n12 = x12x * x12x + x12y * x12y + x12z * x12z;
    const bool use02 = n02 > n01;
    float bx = use02 ? x02x : x01x, by = use02 ? x02y : x01y, bz = use02 ? x02z : x01z;
    float bn = use02 ? n02 : n01;
    const bool use12 = n12 > bn;
    bx = use12 ? x12x : bx;
    by = use12 ? x12y : by;
    bz = use12 ? x12z : bz;
    bn = use12 ? n12 : bn;
    const float inv = 1.0f / std::sqrt(std::max(bn, 1e-30f));
    bx *= inv;
    by *= inv;
    bz *= inv;
    // Toward the camera at the origin.
    const float flip = bx * b->px[i] + by * b->py[i] + bz * b->pz[i] > 0.0f ? -1.0f : 1.0f;
    b->nx[i] = bx * flip;
    b->ny[i] = by * flip;
    b->nz[i] = bz * flip;
    b->variation[i] = std::max(l[i], 0.0f) / std::max(c2[i], 1e-30f);
    // |cross| ~ (l2 - l1)(l3 - l1) on the unit scale: below 1e-5 the smallest eigenvalue is not
    // simple to float precision (collinear or isotropic points) and the direction is noise.
    b->ok[i] = finite[i] & (bn > 1e-10f);
  }
}

}  // namespace internal

Eigen::Vector2i HalfWindowPx(double z_m, double scale, const Intrinsics& intrinsics,
                             const NormalOptions& options) {
  return internal::WindowSizer(intrinsics, options)
      .Half(static_cast<float>(z_m), static_cast<float>(scale));
}

NormalEstimate EstimateNormal(const IntegralMoments& moments, int u, int v,
                              const Eigen::Vector2i& half, const Eigen::Vector3f& point,
                              const NormalOptions& options) {
  NormalEstimate e;
  e.window_pixels = (2 * half.x() + 1) * (2 * half.y() + 1);
  double cov[6] = {};
  e.valid_points =
      moments.WindowCovariance(u - half.x(), v - half.y(), u + half.x(), v + half.y(), cov);
  if (e.valid_points < MinValidPoints(e.window_pixels, options)) return e;
  internal::NormalBatch b;
  internal::FillIdentity(&b);
  internal::SetLane(&b, 0, cov, point);  // Lane 0 of a batch: the same arithmetic as step 7's.
  internal::SolveNormalBatch(&b);
  if (!b.ok[0]) return e;
  e.ok = true;
  e.normal = Eigen::Vector3f(b.nx[0], b.ny[0], b.nz[0]);
  e.surface_variation = b.variation[0];
  return e;
}

TwoScaleNormals EstimateTwoScaleNormals(const IntegralMoments& moments, const OrganizedCloud& cloud,
                                        const Intrinsics& intrinsics, int u, int v,
                                        const NormalOptions& options) {
  TwoScaleNormals t;
  if (u < 0 || v < 0 || u >= cloud.width || v >= cloud.height) return t;
  const Eigen::Vector3f& p = cloud.at(u, v);
  if (!ValidPoint(p)) return t;
  t.coarse =
      EstimateNormal(moments, u, v, HalfWindowPx(p.z(), 1.0, intrinsics, options), p, options);
  t.fine = EstimateNormal(moments, u, v, HalfWindowPx(p.z(), 0.5, intrinsics, options), p, options);
  return t;
}

}  // namespace trailpatch
