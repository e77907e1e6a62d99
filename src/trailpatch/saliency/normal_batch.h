// Internal to the saliency module (and its tests): the vectorised core of step 7.
//
// Stages II-III must handle ~40k seeds x 2 windows in ~2 ms, i.e. a few dozen cycles per normal,
// so the smallest-eigenvector solve runs on kNormalBatch windows at once in float, written as
// branch-free loops over structure-of-arrays lanes that the compiler vectorises (the library is
// built with -fno-math-errno -fno-trapping-math so sqrt and selects vectorise, and with
// -ffp-contract=off; on x86-64 an AVX2 clone is picked at load time when the CPU has it). Every
// lane runs the same instructions, so a single window (EstimateNormal) put through a batch gets
// exactly the bits it gets inside ComputeSaliency.
//
// Method (per lane): scale the covariance to entries in [-1, 1]; find the smallest root l1 of
// the characteristic cubic det(A - l I) = c0 - c1 l + c2 l^2 - l^3 by kRootIterations Halley
// steps from 0 (cubic convergence: the relative error after k steps is ~ (l1 / l2)^(3^k - 1),
// 1.5e-8 after 3 steps for l1 / l2 = 0.5, i.e. below float precision for any window flatter
// than a hemisphere; test/saliency/normals_test.cc checks 32k random spectra against Eigen);
// the eigenvector is the largest of the three cross products of rows of (A - l1 I). float is
// enough: the covariance is computed in double, and the direction's error is
// ~ eps * l3 / (l2 - l1).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "trailpatch/saliency/normals.h"

namespace trailpatch::internal {

// 32 lanes: four AVX2 vectors, whose Halley iterations (a chain of divides) overlap; with 16 the
// solve waited on that chain's latency (4.4 against 3.4 ns per window, BM_NormalSolvePerWindow).
constexpr int kNormalBatch = 32;

// HalfWindowPx and MinValidPoints with their constants precomputed, for kNormalBatch lanes at once
// (the hot loop needs both twice per seed; HalfWindowPx itself goes through Half(), so the two
// always agree).
class WindowSizer {
 public:
  WindowSizer(const Intrinsics& k, const NormalOptions& o)
      : ru_(static_cast<float>(o.radius_m * (o.focal_px > 0 ? o.focal_px : k.fx))),
        rv_(static_cast<float>(o.radius_m * (o.focal_px > 0 ? o.focal_px : k.fy))),
        cap_(static_cast<float>(std::max(k.width, k.height))),
        min_(static_cast<float>(o.min_half_window_px)),
        options_(o) {}
  // floor(scale r f / z + 1/2) per axis in float, clamped to [min_half_window_px, max(w, h)].
  Eigen::Vector2i Half(float z, float scale) const {
    int hu, hv;
    Lane(z, scale, &hu, &hv);
    return {hu, hv};
  }
  // The same for kNormalBatch lanes (a loop the compiler vectorises).
  void Halves(const float* z, const float* scale, int* hu, int* hv) const {
    // Lane()'s arithmetic over local arrays (members in locals, conversions last), so the
    // compiler vectorises it.
    const float ru = ru_, rv = rv_, cap = cap_, mn = min_;
    float a[kNormalBatch], b[kNormalBatch];
    for (int i = 0; i < kNormalBatch; ++i) {
      const bool ok = z[i] > 0.0f;
      const float inv = scale[i] / (ok ? z[i] : 1.0f);
      a[i] = Axis(ok, inv, ru, cap, mn);
      b[i] = Axis(ok, inv, rv, cap, mn);
    }
    for (int i = 0; i < kNormalBatch; ++i) {
      hu[i] = static_cast<int>(a[i]);
      hv[i] = static_cast<int>(b[i]);
    }
  }
  // MinValidPoints of the lanes' windows (its arithmetic, lane by lane, vectorisable).
  void Needed(const int* hu, const int* hv, int* needed) const {
    const double fraction = options_.min_valid_fraction;
    const int least = options_.min_valid_points;
    for (int i = 0; i < kNormalBatch; ++i) {
      const double need = fraction * ((2 * hu[i] + 1) * (2 * hv[i] + 1)) - 1e-9;
      const int n = static_cast<int>(need);
      needed[i] = std::max(least, n + (need > n));
    }
  }

 private:
  // One axis before the conversion to int: r f scale / z + 1/2 (cap without a depth), clamped to
  // [min, cap] (NaN and inf give cap).
  static float Axis(bool ok, float inv, float r, float cap, float min) {
    float x = ok ? r * inv + 0.5f : cap;
    x = x <= cap ? x : cap;
    return std::max(x, min);
  }
  void Lane(float z, float scale, int* hu, int* hv) const {
    const bool ok = z > 0.0f;
    const float inv = scale / (ok ? z : 1.0f);
    *hu = static_cast<int>(Axis(ok, inv, ru_, cap_, min_));
    *hv = static_cast<int>(Axis(ok, inv, rv_, cap_, min_));
  }
  float ru_, rv_, cap_, min_;
  NormalOptions options_;
};

constexpr int kRootIterations = 3;

struct NormalBatch {
  // In: window covariances [m^2] and query points [m] (orientation). Fill every lane: lanes
  // without data should hold a harmless matrix (the identity) and are then simply ignored.
  float cxx[kNormalBatch], cxy[kNormalBatch], cxz[kNormalBatch];
  float cyy[kNormalBatch], cyz[kNormalBatch], czz[kNormalBatch];
  float px[kNormalBatch], py[kNormalBatch], pz[kNormalBatch];
  // Out: unit normals toward the camera (n . p <= 0), lambda_min / trace, and whether the
  // smallest eigenvalue is simple (|cross| > 1e-5 on the unit scale; else no normal).
  float nx[kNormalBatch], ny[kNormalBatch], nz[kNormalBatch];
  float variation[kNormalBatch];
  int ok[kNormalBatch];
};

// Solves all kNormalBatch lanes.
void SolveNormalBatch(NormalBatch* b);

// Every lane = the identity at (0, 0, 1) (a harmless filler).
inline void FillIdentity(NormalBatch* b) {
  for (int i = 0; i < kNormalBatch; ++i) {
    b->cxx[i] = b->cyy[i] = b->czz[i] = 1.0f;
    b->cxy[i] = b->cxz[i] = b->cyz[i] = 0.0f;
    b->px[i] = b->py[i] = 0.0f;
    b->pz[i] = 1.0f;
  }
}
// Lane i = covariance (xx xy xz yy yz zz) at point p.
template <typename Point>
inline void SetLane(NormalBatch* b, int i, const double cov[6], const Point& p) {
  b->cxx[i] = static_cast<float>(cov[0]);
  b->cxy[i] = static_cast<float>(cov[1]);
  b->cxz[i] = static_cast<float>(cov[2]);
  b->cyy[i] = static_cast<float>(cov[3]);
  b->cyz[i] = static_cast<float>(cov[4]);
  b->czz[i] = static_cast<float>(cov[5]);
  b->px[i] = p.x();
  b->py[i] = p.y();
  b->pz[i] = p.z();
}

// acos(x) [rad] for x in [-1, 1] (clamped), |error| <= ~2e-7 rad (float rounding; the
// polynomial itself is Abramowitz & Stegun 4.4.46, |error| <= 2e-8). Branch-free, vectorisable.
inline float AcosFast(float x) {
  const float ax = std::min(std::abs(x), 1.0f);
  float p = -0.0012624911f;
  p = p * ax + 0.0066700901f;
  p = p * ax - 0.0170881256f;
  p = p * ax + 0.0308918810f;
  p = p * ax - 0.0501743046f;
  p = p * ax + 0.0889789874f;
  p = p * ax - 0.2145988016f;
  p = p * ax + 1.5707963050f;
  const float a = std::sqrt(1.0f - ax) * p;  // acos(|x|)
  const float pi_minus = 3.14159265358979f - a;
  return x < 0 ? pi_minus : a;
}

}  // namespace trailpatch::internal
