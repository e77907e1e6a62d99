// Step 7 (paper Sec. III, Stage III): surface normals of the downsampled cloud D from integral
// images (Holzer et al., IROS 2012, the paper's [31]; PCL's IntegralImageNormalEstimation with
// COVARIANCE_MATRIX). N(i) uses a square window of side ~2 r f / Z(i) pixels and N_s(i) one of
// side ~r f / Z(i): both cover a metric square of side ~2r / ~r at the point's depth.
//
// Contract:
//  - IntegralMoments holds full-frame integral images of 1, x, y, z, xx, xy, xz, yy, yz, zz over
//    the VALID points only (a point is valid when x + y + z is finite), in double precision and
//    relative to an origin near the cloud's centroid (so the 4-corner differences do not cancel).
//    Any window's count, mean and covariance then cost O(1).
//  - A window of half sides (hu, hv) around pixel (u, v) is [u - hu, u + hu] x [v - hv, v + hv]
//    (side 2h + 1, centred, so no half-pixel bias), clipped to the image. The paper's "window size
//    2 r f / Z" is read as the side; we use h = round(r f / Z) for N and round(r f / (2 Z)) for
//    N_s, at least min_half_window_px.
//  - The normal is the eigenvector of the smallest eigenvalue of the window covariance, oriented
//    toward the camera (n . p <= 0 for the query point p, camera at the origin); the solver is a
//    closed-form, vectorised one (normal_batch.h), not Eigen's iterative one.
//  - A window with fewer than max(min_valid_points, min_valid_fraction * (2hu+1)(2hv+1)) valid
//    pixels, or a degenerate covariance (points on a line), gives NO normal (ok = false): it is
//    never turned into a zero vector (PCL's DoN does that silently).
// Differences from PCL's IntegralImageNormalEstimation: PCL's window side is its
// normal_smoothing_size everywhere (or + depth / 10 with depth-dependent smoothing), shrunk near
// depth changes by a distance map, and border pixels get NaN; ours is the paper's 2 r f / Z,
// clipped at the border, and needs a minimum valid fraction instead of PCL's count > 0.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>

#include "trailpatch/util/option_table.h"
#include <vector>

#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/sensor/organized_cloud.h"

namespace trailpatch {

struct NormalOptions {
  double radius_m = 0.10;  // [m] r, the patch radius (paper: 10 cm, foot-sized).
  // [px] f of step 7. 0 = take fx (for the u extent) and fy (v) from D's intrinsics: 262.5 for a
  // 525 px Kinect downsampled 2x2, the paper's f = 525 / 2.
  double focal_px = 0.0;
  double min_valid_fraction = 0.25;  // [0, 1] Of the window's pixels that must be valid.
  int min_valid_points = 6;          // And at least this many valid pixels (>= 3).
  int min_half_window_px = 1;        // [px] Smallest half side (3x3 window).
  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<NormalOptions>& Table();  // Names, units, ranges (util/option_table.h).
};

// Count, mean and covariance (divided by count) of the valid points in a window.
struct WindowMoments {
  int count = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        // [m]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // [m^2]
};

class IntegralMoments {
 public:
  IntegralMoments() = default;
  explicit IntegralMoments(const OrganizedCloud& cloud) { Build(cloud); }
  // (Re)builds for `cloud`, reusing the buffer.
  void Build(const OrganizedCloud& cloud);

  int width() const { return width_; }
  int height() const { return height_; }
  // Inclusive pixel rectangle, clipped to the image; count 0 when empty or all invalid.
  WindowMoments Window(int u0, int v0, int u1, int v1) const;
  // Same, raw: valid count and the 6 central second moments (xx xy xz yy yz zz, divided by count).
  int WindowCovariance(int u0, int v0, int u1, int v1, double cov[6]) const;

  // Corners of kBatch windows of half sides (hu, hv) around (u, v), as table offsets [doubles];
  // ok[i] = 0 where the clipped window is empty (its offsets are then 0). Loops over the lanes
  // that the compiler vectorises; the same clipping as WindowCovariance.
  template <int kBatch>
  void CornerOffsets(const int* u, const int* v, const int* hu, const int* hv, int64_t* tl,
                     int64_t* tr, int64_t* bl, int64_t* br, int* ok) const;
  // Four windows at once by their corner offsets (CornerOffsets; all 0 for an empty window):
  // count[k], and the covariance rounded to float in xx[k] .. zz[k] (the identity where the
  // count is 0): bit for bit WindowCovariance lane by lane, but vectorised across the lanes.
  void Covariances4(const int64_t* tl, const int64_t* tr, const int64_t* bl, const int64_t* br,
                    int* count, float* xx, float* xy, float* xz, float* yy, float* yz,
                    float* zz) const;

 private:
  // The clipped window's four table offsets [doubles] (all 0 when it is empty); 1 if non-empty.
  int ClippedOffsets(int u0, int v0, int u1, int v1, int64_t* tl, int64_t* tr, int64_t* bl,
                     int64_t* br) const;
  // Build's sweep: table rows 1..height from row 0 (zero), as four-wide vectors.
  static void IntegrateRows(const Eigen::Vector3f* points, int width, int height,
                            const Eigen::Vector3d& origin, double* table);
  static constexpr int kChannels = 10;  // 1, x, y, z, xx, xy, xz, yy, yz, zz
  int width_ = 0;
  int height_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // [m] Subtracted from every point.
  // (height_ + 1) x (width_ + 1) x kChannels, row/column 0 zero, then 2 doubles of padding (zero)
  // so that Covariances4 may read each entry as three runs of four.
  std::vector<double> table_;
};

struct NormalEstimate {
  bool ok = false;
  // Unit normal toward the camera; NaN when !ok.
  Eigen::Vector3f normal = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  int valid_points = 0;   // Valid pixels in the clipped window.
  int window_pixels = 0;  // (2 hu + 1)(2 hv + 1), before clipping.
  // lambda_min / trace ("surface variation", Pauly et al.), in [0, 1/3]; NaN when !ok.
  float surface_variation = std::numeric_limits<float>::quiet_NaN();
};

// Half sides (hu, hv) [px] of the window for a point at depth z_m: floor(scale r f / z + 1/2)
// (in float), scale 1 for N and 0.5 for N_s, at least min_half_window_px, at most the image size.
Eigen::Vector2i HalfWindowPx(double z_m, double scale, const Intrinsics& intrinsics,
                             const NormalOptions& options);

// max(min_valid_points, ceil(min_valid_fraction * window_pixels)): the valid pixels a window needs.
inline int MinValidPoints(int window_pixels, const NormalOptions& options) {
  const double need = options.min_valid_fraction * window_pixels - 1e-9;
  const int n = static_cast<int>(need);
  return std::max(options.min_valid_points, n + (need > n));  // ceil, need >= 0
}

// The normal of the window of half sides `half` around (u, v); `point` is the cloud's point
// there (for the orientation). Options are not re-checked here (hot path): Check them once.
NormalEstimate EstimateNormal(const IntegralMoments& moments, int u, int v,
                              const Eigen::Vector2i& half, const Eigen::Vector3f& point,
                              const NormalOptions& options);

// Both step-7 normals at one pixel of D: N (window ~2 r f / Z) and N_s (~r f / Z).
struct TwoScaleNormals {
  NormalEstimate coarse;  // N
  NormalEstimate fine;    // N_s
};
TwoScaleNormals EstimateTwoScaleNormals(const IntegralMoments& moments, const OrganizedCloud& cloud,
                                        const Intrinsics& intrinsics, int u, int v,
                                        const NormalOptions& options);

// Inline: the hot loop of step 7 calls these for every window.
inline int IntegralMoments::ClippedOffsets(int u0, int v0, int u1, int v1, int64_t* tl,
                                           int64_t* tr, int64_t* bl, int64_t* br) const {
  u0 = std::max(u0, 0);
  v0 = std::max(v0, 0);
  u1 = std::min(u1, width_ - 1);
  v1 = std::min(v1, height_ - 1);
  const int good = u0 <= u1 && v0 <= v1;
  const int64_t stride = int64_t(width_ + 1) * kChannels;
  const int64_t top = good ? v0 * stride : 0, bottom = good ? (v1 + 1) * stride : 0;
  const int64_t left = good ? int64_t(u0) * kChannels : 0;
  const int64_t right = good ? int64_t(u1 + 1) * kChannels : 0;
  *tl = top + left;
  *tr = top + right;
  *bl = bottom + left;
  *br = bottom + right;
  return good;
}

template <int kBatch>
inline void IntegralMoments::CornerOffsets(const int* u, const int* v, const int* hu,
                                           const int* hv, int64_t* tl, int64_t* tr, int64_t* bl,
                                           int64_t* br, int* ok) const {
  for (int i = 0; i < kBatch; ++i)
    ok[i] = ClippedOffsets(u[i] - hu[i], v[i] - hv[i], u[i] + hu[i], v[i] + hv[i], &tl[i], &tr[i],
                           &bl[i], &br[i]);
}

namespace internal {
// GCC vectors: AVX2 registers in an AVX2 clone, pairs of SSE2 registers otherwise.
typedef double Double4 __attribute__((vector_size(32)));
typedef int64_t Mask4 __attribute__((vector_size(32)));
typedef int Int4 __attribute__((vector_size(16)));
typedef float Float4 __attribute__((vector_size(16)));
// (Pointers rather than vector values in these signatures: by value, their ABI would depend on
// whether AVX is enabled.)
inline void Diff4(const double* tl, const double* tr, const double* bl, const double* br,
                  Double4* s) {  // (br - tr) - (bl - tl)
  Double4 a, b, c, d;
  __builtin_memcpy(&a, tl, sizeof a);
  __builtin_memcpy(&b, tr, sizeof b);
  __builtin_memcpy(&c, bl, sizeof c);
  __builtin_memcpy(&d, br, sizeof d);
  *s = (d - b) - (c - a);
}
// Rows r[0..3] of a 4x4 matrix to its columns c[0..3].
inline void Transpose4(const Double4* r, Double4* c) {
  const Double4 t0 = __builtin_shuffle(r[0], r[1], Mask4{0, 4, 2, 6});
  const Double4 t1 = __builtin_shuffle(r[0], r[1], Mask4{1, 5, 3, 7});
  const Double4 t2 = __builtin_shuffle(r[2], r[3], Mask4{0, 4, 2, 6});
  const Double4 t3 = __builtin_shuffle(r[2], r[3], Mask4{1, 5, 3, 7});
  c[0] = __builtin_shuffle(t0, t2, Mask4{0, 1, 4, 5});
  c[1] = __builtin_shuffle(t1, t3, Mask4{0, 1, 4, 5});
  c[2] = __builtin_shuffle(t0, t2, Mask4{2, 3, 6, 7});
  c[3] = __builtin_shuffle(t1, t3, Mask4{2, 3, 6, 7});
}
}  // namespace internal

// Always inlined, so that it is compiled for the caller's target (MeasureBatch's AVX2 clone).
__attribute__((always_inline)) inline void IntegralMoments::Covariances4(
    const int64_t* tl, const int64_t* tr, const int64_t* bl, const int64_t* br, int* count,
    float* xx, float* xy, float* xz, float* yy, float* yz, float* zz) const {
  using internal::Double4;
  // Each lane's window sums (br - tr) - (bl - tl) as three runs of four channels: 0-3, 4-7 and
  // 8-11 (10 and 11 belong to the next entry, or to the padding, and are dropped).
  Double4 rows[3][4];
  const double* t = table_.data();
  for (int k = 0; k < 4; ++k)
    for (int run = 0; run < 3; ++run)
      internal::Diff4(t + tl[k] + 4 * run, t + tr[k] + 4 * run, t + bl[k] + 4 * run,
                      t + br[k] + 4 * run, &rows[run][k]);
  // Channels across the lanes.
  Double4 ch[12];
  for (int run = 0; run < 3; ++run) internal::Transpose4(rows[run], ch + 4 * run);
  const Double4 &n = ch[0], &sx = ch[1], &sy = ch[2], &sz = ch[3], &sxx = ch[4], &sxy = ch[5],
                &sxz = ch[6], &syy = ch[7], &syz = ch[8], &szz = ch[9];
  // WindowCovariance's arithmetic in each lane.
  const internal::Int4 ni = __builtin_convertvector(n + 0.5, internal::Int4);
  const Double4 nd = __builtin_convertvector(ni, Double4);
  const internal::Mask4 any = nd > 0.0;
  const Double4 one = {1.0, 1.0, 1.0, 1.0}, zero = {0.0, 0.0, 0.0, 0.0};
  const Double4 inv = one / (any ? nd : one);
  const Double4 mx = sx * inv, my = sy * inv, mz = sz * inv;
  for (int k = 0; k < 4; ++k) count[k] = ni[k] > 0 ? ni[k] : 0;
  using internal::Float4;
  const Float4 cxx = __builtin_convertvector(any ? sxx * inv - mx * mx : one, Float4);
  const Float4 cxy = __builtin_convertvector(any ? sxy * inv - mx * my : zero, Float4);
  const Float4 cxz = __builtin_convertvector(any ? sxz * inv - mx * mz : zero, Float4);
  const Float4 cyy = __builtin_convertvector(any ? syy * inv - my * my : one, Float4);
  const Float4 cyz = __builtin_convertvector(any ? syz * inv - my * mz : zero, Float4);
  const Float4 czz = __builtin_convertvector(any ? szz * inv - mz * mz : one, Float4);
  __builtin_memcpy(xx, &cxx, sizeof cxx);
  __builtin_memcpy(xy, &cxy, sizeof cxy);
  __builtin_memcpy(xz, &cxz, sizeof cxz);
  __builtin_memcpy(yy, &cyy, sizeof cyy);
  __builtin_memcpy(yz, &cyz, sizeof cyz);
  __builtin_memcpy(zz, &czz, sizeof czz);
}

inline int IntegralMoments::WindowCovariance(int u0, int v0, int u1, int v1, double cov[6]) const {
  int64_t tl, tr, bl, br;
  if (!ClippedOffsets(u0, v0, u1, v1, &tl, &tr, &bl, &br)) return 0;
  using Entry = Eigen::Array<double, kChannels, 1>;
  const double* t = table_.data();
  const Entry s = (Eigen::Map<const Entry>(t + br) - Eigen::Map<const Entry>(t + tr)) -
                  (Eigen::Map<const Entry>(t + bl) - Eigen::Map<const Entry>(t + tl));
  const int count = static_cast<int>(s[0] + 0.5);
  if (count <= 0) return 0;
  const double inv = 1.0 / count;
  const double mx = s[1] * inv, my = s[2] * inv, mz = s[3] * inv;
  cov[0] = s[4] * inv - mx * mx;
  cov[1] = s[5] * inv - mx * my;
  cov[2] = s[6] * inv - mx * mz;
  cov[3] = s[7] * inv - my * my;
  cov[4] = s[8] * inv - my * mz;
  cov[5] = s[9] * inv - mz * mz;
  return count;
}

}  // namespace trailpatch
