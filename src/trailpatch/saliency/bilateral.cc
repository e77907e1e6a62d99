#include "trailpatch/saliency/bilateral.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

constexpr int kPad = 2;  // Empty cells around the data (PCL's padding_xy / padding_z).

inline bool ValidDepth(float z) { return z > 0.0f && z < std::numeric_limits<float>::infinity(); }

// out = [1 4 6 4 1] / 16 blur of `in` along one axis, with zeros beyond the ends. The grid is
// `lines` runs of `n` slices along the axis, slices `slice_stride` floats apart, each slice `len`
// contiguous floats; runs start `line_stride` floats apart. Inner loops run over the contiguous
// floats so they vectorise.
void Blur5(const float* in, float* out, int lines, long line_stride, int n, long slice_stride,
           long len) {
  constexpr float k0 = 6.0f / 16.0f, k1 = 4.0f / 16.0f, k2 = 1.0f / 16.0f;
  for (int l = 0; l < lines; ++l) {
    const float* src = in + l * line_stride;
    float* dst = out + l * line_stride;
    for (int i = 0; i < n; ++i) {
      const float* c = src + i * slice_stride;
      float* o = dst + i * slice_stride;
      // Neighbour slices, or nullptr beyond the ends (zero padding).
      const float* m2 = i >= 2 ? c - 2 * slice_stride : nullptr;
      const float* m1 = i >= 1 ? c - slice_stride : nullptr;
      const float* p1 = i + 1 < n ? c + slice_stride : nullptr;
      const float* p2 = i + 2 < n ? c + 2 * slice_stride : nullptr;
      if (m2 && m1 && p1 && p2) {
        for (long j = 0; j < len; ++j)
          o[j] = k0 * c[j] + k1 * (m1[j] + p1[j]) + k2 * (m2[j] + p2[j]);
      } else {
        for (long j = 0; j < len; ++j) {
          float s = k0 * c[j];
          if (m1) s += k1 * m1[j];
          if (p1) s += k1 * p1[j];
          if (m2) s += k2 * m2[j];
          if (p2) s += k2 * p2[j];
          o[j] = s;
        }
      }
    }
  }
}

// The same blur along contiguous runs of `n` cells of `cell` floats each (the z axis): one flat
// loop per run, taps `cell` floats apart.
void Blur5Contiguous(const float* in, float* out, int lines, int n, int cell) {
  constexpr float k0 = 6.0f / 16.0f, k1 = 4.0f / 16.0f, k2 = 1.0f / 16.0f;
  const long len = long(n) * cell, c1 = cell, c2 = 2L * cell;
  for (int l = 0; l < lines; ++l) {
    const float* s = in + l * len;
    float* o = out + l * len;
    auto at = [&](long j) { return j >= 0 && j < len ? s[j] : 0.0f; };
    const long head = std::min(c2, len), tail = std::max(head, len - c2);
    for (long j = 0; j < head; ++j)
      o[j] = k0 * s[j] + k1 * (at(j - c1) + at(j + c1)) + k2 * (at(j - c2) + at(j + c2));
    for (long j = head; j < tail; ++j)
      o[j] = k0 * s[j] + k1 * (s[j - c1] + s[j + c1]) + k2 * (s[j - c2] + s[j + c2]);
    for (long j = tail; j < len; ++j)
      o[j] = k0 * s[j] + k1 * (at(j - c1) + at(j + c1)) + k2 * (at(j - c2) + at(j + c2));
  }
}

// Range of the valid depths. Valid depths are positive finite floats, whose bit patterns order like
// the numbers: an integer min / max, which vectorises (AVX2 has the 32-bit min / max SSE2 lacks).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void ValidDepthBitRange(const float* z, size_t n, int32_t* lo, int32_t* hi) {
  int32_t bmin = std::numeric_limits<int32_t>::max(), bmax = -1;
  for (size_t i = 0; i < n; ++i) {
    int32_t bits;
    std::memcpy(&bits, z + i, sizeof bits);
    // bits in [1, 0x7F7FFFFF] <=> 0 < z < inf (NaN, inf, 0 and negatives fall outside).
    const bool ok = static_cast<uint32_t>(bits - 1) < 0x7F7FFFFFu;
    const int32_t a = ok ? bits : std::numeric_limits<int32_t>::max(), b = ok ? bits : -1;
    bmin = bmin < a ? bmin : a;
    bmax = bmax > b ? bmax : b;
  }
  *lo = bmin;
  *hi = bmax;
}

}  // namespace

const OptionTableOf<BilateralOptions>& BilateralOptions::Table() {
  using O = BilateralOptions;
  static const auto t = OptionTableOf<O>("bilateral")
                            .Real("sigma_s_px", &O::sigma_s_px, Range::Closed(1, 1000), "px")
                            .Real("sigma_r_m", &O::sigma_r_m, Range::Closed(1e-4, 100), "m");
  return t;
}

bool BilateralOptions::Check(std::string* why) const { return Table().Check(*this, why); }

DepthImage BilateralFilterDepth(const DepthImage& depth, const BilateralOptions& options) {
  DepthImage out;
  BilateralFilterDepth(depth, options, &out);
  return out;
}

namespace {

// The bilateral grid of one image (PCL's FastBilateralFilter layout and arithmetic) and the
// per-column, per-row tables the splat and the slice share.
struct BilateralGrid {
  float zmin = 0, zmax = 0;  // [m] Range of the valid depths.
  float sigma_s = 1, inv_r = 1;
  long gx = 0, gy = 0, gz = 0;  // Cells along x, y, z (with the padding).
  // Layout [iy][ix][iz][value, weight]: z is contiguous so the slice reads (iz, iz + 1) of one
  // column as four adjacent floats.
  // Floats per cell (a compile-time constant: the index arithmetic and the z blur are built
  // around it), per column, per grid row.
  static constexpr long zs = 2;
  long xs = 0, ys = 0;
  std::vector<float> grid, tmp;
  // Per-column splat index and slice coordinate (the u part of PCL's arithmetic).
  std::vector<int> splat_x, slice_x;
  std::vector<float> alpha_x;
  // Each row's smallest and largest valid depth (row_lo > row_hi: no valid pixel).
  std::vector<float> row_lo, row_hi;

  // Depth cell of a valid z: nearest for the splat, the lower trilinear corner for the slice.
  long SplatZ(float z) const { return static_cast<long>((z - zmin) * inv_r + 0.5f) + kPad; }
  long SliceZ(float z) const { return static_cast<long>((z - zmin) * inv_r + kPad); }
};

// Sizes the grid (as PCL: index = round(coordinate / sigma) + padding) from the valid depth
// range and fills the column tables. False when no pixel is valid (the output stays all NaN).
// Throws Error when the grid would be too large.
inline bool SetUpGrid(const DepthImage& depth, const BilateralOptions& options, BilateralGrid* g) {
  const int W = depth.width, H = depth.height;
  int32_t bmin, bmax;
  ValidDepthBitRange(depth.data.data(), depth.data.size(), &bmin, &bmax);
  if (bmax < 0) return false;  // No valid pixel: all NaN.
  std::memcpy(&g->zmin, &bmin, sizeof g->zmin);
  std::memcpy(&g->zmax, &bmax, sizeof g->zmax);
  const float zmin = g->zmin, zmax = g->zmax;

  g->sigma_s = static_cast<float>(options.sigma_s_px);
  const float sigma_r = static_cast<float>(options.sigma_r_m);
  g->inv_r = 1.0f / sigma_r;
  g->gx = static_cast<long>(static_cast<float>(W - 1) / g->sigma_s) + 1 + 2 * kPad;
  g->gy = static_cast<long>(static_cast<float>(H - 1) / g->sigma_s) + 1 + 2 * kPad;
  const double range_cells = std::floor(double(zmax - zmin) / options.sigma_r_m);
  if (range_cells * double(g->gx * g->gy) > double(kMaxBilateralGridCells))
    ThrowError("", 0, "bilateral.sigma_r_m",
               "depth range " + std::to_string(zmin) + ".." + std::to_string(zmax) +
                   " m needs a bilateral grid of more than " +
                   std::to_string(kMaxBilateralGridCells) +
                   " cells: raise sigma_r_m or check the depth values");
  g->gz = static_cast<long>(range_cells) + 1 + 2 * kPad;
  g->xs = g->gz * g->zs;
  g->ys = g->gx * g->xs;
  g->grid.assign(size_t(g->gy * g->ys), 0.0f);
  g->tmp.resize(g->grid.size());

  g->splat_x.resize(W);
  g->slice_x.resize(W);
  g->alpha_x.resize(W);
  for (int u = 0; u < W; ++u) {
    g->splat_x[u] = static_cast<int>(static_cast<float>(u) / g->sigma_s + 0.5f) + kPad;
    const float x = static_cast<float>(u) / g->sigma_s + kPad;
    g->slice_x[u] = static_cast<int>(x);
    g->alpha_x[u] = x - static_cast<float>(g->slice_x[u]);
  }
  const float inf = std::numeric_limits<float>::infinity();
  g->row_lo.assign(H, inf);
  g->row_hi.assign(H, -inf);
  return true;
}

constexpr int kParts = 4;  // Also the SSE2 lane count of the splat loop (lane k -> copy k).

// Splats one image row into the kParts private copies `parts` (pixel u into copy u % kParts)
// and returns the row's smallest and largest valid depth in *lo, *hi.
inline void SplatRow(const float* row, int W, const BilateralGrid& g, float* parts, float* lo_out,
                     float* hi_out) {
  // Everything the loops read, in locals: the SSE stores below may alias any memory, and would
  // make the compiler reload what it reaches through g.
  const long xs = g.xs, ys = g.ys, zs = g.zs;
  const int* splat_x = g.splat_x.data();
  const float zmin = g.zmin, inv_r = g.inv_r;
  const float inf = std::numeric_limits<float>::infinity();
  int u = 0;
  float lo = inf, hi = -inf;
#if defined(__SSE2__)
  // Four pixels at a time: their cells in lanes (invalid pixels: a flag), then the adds.
  const __m128 vzmin = _mm_set1_ps(zmin), vinv = _mm_set1_ps(inv_r), vhalf = _mm_set1_ps(0.5f);
  const __m128 vzero = _mm_setzero_ps();
  const __m128 vinf = _mm_set1_ps(inf), vninf = _mm_set1_ps(-inf);
  __m128 vlo = vinf, vhi = vninf;
  for (; u + kParts <= W; u += kParts) {
    const __m128 z = _mm_loadu_ps(row + u);
    // NaN compares false: invalid lanes are out of the mask.
    const __m128 zc = _mm_and_ps(_mm_cmpgt_ps(z, vzero), _mm_cmplt_ps(z, vinf));
    const int ok = _mm_movemask_ps(zc);
    if (!ok) continue;
    vlo = _mm_min_ps(vlo, _mm_or_ps(_mm_and_ps(zc, z), _mm_andnot_ps(zc, vinf)));
    vhi = _mm_max_ps(vhi, _mm_or_ps(_mm_and_ps(zc, z), _mm_andnot_ps(zc, vninf)));
    // Invalid lanes get cell 0 and are skipped below.
    const __m128i iz = _mm_cvttps_epi32(
        _mm_and_ps(zc, _mm_add_ps(_mm_mul_ps(_mm_sub_ps(z, vzmin), vinv), vhalf)));
    alignas(16) int32_t izs[4];
    alignas(16) float zs4[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(izs), iz);
    _mm_store_ps(zs4, z);
    for (int k = 0; k < kParts; ++k) {
      if (!(ok >> k & 1)) continue;
      float* c = parts + k * ys + splat_x[u + k] * xs + (izs[k] + kPad) * zs;
      c[0] += zs4[k];
      c[1] += 1.0f;
    }
  }
  alignas(16) float a[4], b[4];
  _mm_store_ps(a, vlo);
  _mm_store_ps(b, vhi);
  for (int k = 0; k < 4; ++k) {
    lo = std::min(lo, a[k]);
    hi = std::max(hi, b[k]);
  }
#endif
  for (; u < W; ++u) {
    const float z = row[u];
    if (!ValidDepth(z)) continue;
    lo = std::min(lo, z);
    hi = std::max(hi, z);
    const long iz = static_cast<long>((z - zmin) * inv_r + 0.5f) + kPad;  // g.SplatZ(z).
    float* c = parts + (u % kParts) * ys + splat_x[u] * xs + iz * zs;
    c[0] += z;
    c[1] += 1.0f;
  }
  *lo_out = lo;
  *hi_out = hi;
}

// Adds the copies into grid row iy, over depth cells [izlo, izhi], in a fixed order, and clears
// them for the next group.
inline void MergeParts(long iy, long izlo, long izhi, float* parts, BilateralGrid* g) {
  const long xs = g->xs, ys = g->ys, zs = g->zs;
  float* grow = g->grid.data() + iy * ys;
  const long len = (izhi - izlo + 1) * zs;
  for (long ix = 0; ix < g->gx; ++ix) {
    const long off = ix * xs + izlo * zs;
    float* p0 = parts + off;
    float* p1 = p0 + ys;
    float* p2 = p1 + ys;
    float* p3 = p2 + ys;
    float* o = grow + off;
    for (long j = 0; j < len; ++j) {
      o[j] += ((p0[j] + p1[j]) + (p2[j] + p3[j]));
      p0[j] = p1[j] = p2[j] = p3[j] = 0.0f;
    }
  }
}

// Splat (nearest cell). Invalid pixels are left out: they carry no information. The image rows
// that splat into one grid row (about sigma_s of them) are summed first into kParts private
// copies of that grid row, pixel u into copy u % kParts: neighbouring pixels mostly share a
// cell, and adding them into one place would chain every add through a store and a load. The
// copies are then added into the grid in a fixed order, over the depth cells the rows reach.
// Each row's smallest and largest valid depth come out of the same pass: iz(z) is monotonic in
// z, so they bound the depth cells a row reaches, for the merge here and for the slice below.
inline void Splat(const DepthImage& depth, BilateralGrid* g) {
  const int W = depth.width, H = depth.height;
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> parts(size_t(kParts * g->ys), 0.0f);
  for (int v0 = 0; v0 < H;) {
    const long iy = static_cast<long>(static_cast<float>(v0) / g->sigma_s + 0.5f) + kPad;
    int v1 = v0 + 1;
    while (v1 < H && static_cast<long>(static_cast<float>(v1) / g->sigma_s + 0.5f) + kPad == iy) ++v1;
    float rmin = inf, rmax = -inf;
    for (int v = v0; v < v1; ++v) {
      SplatRow(&depth.data[size_t(v) * W], W, *g, parts.data(), &g->row_lo[v], &g->row_hi[v]);
      rmin = std::min(rmin, g->row_lo[v]);
      rmax = std::max(rmax, g->row_hi[v]);
    }
    // No valid pixel in these rows: nothing was added.
    if (rmin <= rmax) MergeParts(iy, g->SplatZ(rmin), g->SplatZ(rmax), parts.data(), g);
    v0 = v1;
  }
}

// Slice of one image row: trilinear interpolation at the pixel's own (u, v, z), then value /
// weight. The pixel's nearest cell is one of the eight corners and holds its own weight after the
// blur, so the weight is > 0 at every valid pixel. The y interpolation is the same for a whole
// image row, so it is done once per row into a slab over (x, z), restricted to the row's depth
// cells [izlo, izhi + 1]: slab[ix][iz - izlo][value, weight].
inline void SliceRow(const float* row, int v, int W, const BilateralGrid& g, const float* grid,
                     std::vector<float>* slab_buf, float* dst) {
  const long xs = g.xs, ys = g.ys, zs = g.zs;
  const long izlo = g.SliceZ(g.row_lo[v]), izhi = g.SliceZ(g.row_hi[v]);
  const float y = static_cast<float>(v) / g.sigma_s + kPad;
  const long iy = static_cast<long>(y);
  const float ay = y - static_cast<float>(iy);
  const long sz = izhi + 2 - izlo, sxs = sz * zs;
  slab_buf->resize(size_t(g.gx * sxs));
  float* slab = slab_buf->data();
  for (long ix = 0; ix < g.gx; ++ix) {
    const float* a = grid + iy * ys + ix * xs + izlo * zs;
    const float* b = a + ys;
    float* o = slab + ix * sxs;
    for (long j = 0; j < sxs; ++j) o[j] = (1 - ay) * a[j] + ay * b[j];
  }
  // What the loops read, in locals (the SSE stores may alias any memory: see SplatRow).
  const float zmin = g.zmin, inv_r = g.inv_r;
  const float* alpha_x = g.alpha_x.data();
  const int* slice_x = g.slice_x.data();
  int u = 0;
#if defined(__SSE2__)
  // Four pixels at a time: the same operations in the same order as the scalar loop below
  // (so the same bits), with the eight cell loads transposed into lanes.
  const __m128 vzmin = _mm_set1_ps(zmin), vinv = _mm_set1_ps(inv_r), vpad = _mm_set1_ps(kPad);
  const __m128 vone = _mm_set1_ps(1.0f), vzero = _mm_setzero_ps();
  const __m128 vinf = _mm_set1_ps(std::numeric_limits<float>::infinity());
  const __m128 vlo = _mm_set1_ps(static_cast<float>(izlo)), vnan = _mm_set1_ps(kInvalidDepth);
  for (; u + 4 <= W; u += 4) {
    const __m128 zin = _mm_loadu_ps(row + u);
    const __m128 valid = _mm_and_ps(_mm_cmpgt_ps(zin, vzero), _mm_cmplt_ps(zin, vinf));
    __m128 z = _mm_add_ps(_mm_mul_ps(_mm_sub_ps(zin, vzmin), vinv), vpad);
    z = _mm_or_ps(_mm_and_ps(valid, z), _mm_andnot_ps(valid, vlo));  // Invalid: a safe cell.
    const __m128i iz = _mm_cvttps_epi32(z);
    const __m128 az = _mm_sub_ps(z, _mm_cvtepi32_ps(iz));
    const __m128 ax = _mm_loadu_ps(alpha_x + u);
    alignas(16) int32_t izs[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(izs), iz);
    __m128 a[4], b[4];
    for (int k = 0; k < 4; ++k) {
      const float* c0 = slab + slice_x[u + k] * sxs + (izs[k] - izlo) * zs;
      a[k] = _mm_loadu_ps(c0);        // ix:     value, weight at iz; value, weight at iz + 1
      b[k] = _mm_loadu_ps(c0 + sxs);  // ix + 1
    }
    _MM_TRANSPOSE4_PS(a[0], a[1], a[2], a[3]);  // a[0] = value at iz of the 4 pixels, ...
    _MM_TRANSPOSE4_PS(b[0], b[1], b[2], b[3]);
    const __m128 wx0 = _mm_sub_ps(vone, ax), wz0 = _mm_sub_ps(vone, az);
    __m128 q[4];
    for (int k = 0; k < 4; ++k) q[k] = _mm_add_ps(_mm_mul_ps(wx0, a[k]), _mm_mul_ps(ax, b[k]));
    const __m128 value = _mm_add_ps(_mm_mul_ps(wz0, q[0]), _mm_mul_ps(az, q[2]));
    const __m128 weight = _mm_add_ps(_mm_mul_ps(wz0, q[1]), _mm_mul_ps(az, q[3]));
    const __m128 res = _mm_div_ps(value, weight);
    _mm_storeu_ps(dst + u, _mm_or_ps(_mm_and_ps(valid, res), _mm_andnot_ps(valid, vnan)));
  }
#endif
  for (; u < W; ++u) {
    const float zin = row[u];
    if (!ValidDepth(zin)) continue;  // Stays NaN.
    const float z = (zin - zmin) * inv_r + kPad;
    const long iz = static_cast<long>(z);
    const float az = z - static_cast<float>(iz);
    const float ax = alpha_x[u];
    const float* c0 = slab + slice_x[u] * sxs + (iz - izlo) * zs;  // ix: iz, iz + 1
    const float* c1 = c0 + sxs;                                    // ix + 1
    float q[4];
    for (int k = 0; k < 4; ++k) q[k] = (1 - ax) * c0[k] + ax * c1[k];
    const float value = (1 - az) * q[0] + az * q[2];
    const float weight = (1 - az) * q[1] + az * q[3];
    dst[u] = value / weight;
  }
}

}  // namespace

void BilateralFilterDepth(const DepthImage& depth, const BilateralOptions& options,
                          DepthImage* out) {
  ThrowIfInvalid(options, "BilateralOptions");
  if (depth.width < 0 || depth.height < 0 ||
      depth.data.size() != size_t(depth.width) * size_t(depth.height))
    ThrowError("", 0, "depth", "image size does not match its width x height");
  const int W = depth.width, H = depth.height;
  out->width = W;
  out->height = H;
  out->data.assign(depth.data.size(), kInvalidDepth);
  if (depth.empty()) return;
  BilateralGrid g;
  if (!SetUpGrid(depth, options, &g)) return;
  Splat(depth, &g);

  // Blur along z, x, y (Gaussian of std one cell in each: sigma_r, sigma_s, sigma_s).
  Blur5Contiguous(g.grid.data(), g.tmp.data(), int(g.gy * g.gx), int(g.gz), int(g.zs));
  Blur5(g.tmp.data(), g.grid.data(), int(g.gy), g.ys, int(g.gx), g.xs, g.xs);
  Blur5(g.grid.data(), g.tmp.data(), 1, 0, int(g.gy), g.ys, g.ys);

  std::vector<float> slab;
  for (int v = 0; v < H; ++v) {
    // The row's depth cells: iz(z) is monotonic in z, so they are iz(min z) .. iz(max z).
    if (!(g.row_lo[v] <= g.row_hi[v])) continue;  // No valid pixel in this row.
    SliceRow(&depth.data[size_t(v) * W], v, W, g, g.tmp.data(), &slab, &out->data[size_t(v) * W]);
  }
}
}  // namespace trailpatch
