// Step 3 (paper Sec. III, Stage I): discontinuity-preserving bilateral filter of the depth.
//
// The paper cites Paris & Durand (ECCV 2006) and used PCL's FastBilateralFilter, which is their
// bilateral-grid approximation applied to z: splat every pixel into the nearest cell of a coarse
// 3D grid (u / sigma_s, v / sigma_s, (z - z_min) / sigma_r), blur the grid with the binomial
// kernel [1 4 6 4 1] / 16 along each axis (PCL: [1 2 1] / 4 twice, the same kernel; its standard
// deviation is one cell, so the spatial / range kernels have std sigma_s / sigma_r), then slice
// it with trilinear interpolation at each pixel's own (u, v, z) and divide value by weight.
//
// Differences from PCL, on purpose (test/saliency/bilateral_test.cc shows both):
//  - Invalid pixels (NaN, +-inf, z <= 0) neither contribute nor receive a value: they stay NaN.
//    PCL overwrites their z with the frame's maximum depth, splats that fake depth into the grid
//    and returns a finite z there (the point moves from "no data" to the far end of the range).
//  - Only z is filtered; the caller back-projects the filtered depth with the intrinsics, so x and
//    y stay on each pixel's ray (PCL keeps the old x, y beside the new z).
//  - The grid is zero-padded beyond its ends. PCL's blur never writes its end cells while its
//    last splat cell can be the one before them, so its kernel is truncated next to the right /
//    bottom image edge and the far end of the depth range (differences < ~1 mm there).
// Otherwise the arithmetic is PCL's, so elsewhere the two agree to float rounding (< 1e-5 m).
//
// Cost: O(pixels + grid cells); the grid has ((W-1)/sigma_s + 5)((H-1)/sigma_s + 5)
// (range/sigma_r + 5) cells. Pure function, thread-safe.
#pragma once

#include <string>

#include "trailpatch/codec/image.h"
#include "trailpatch/util/option_table.h"

namespace trailpatch {

struct BilateralOptions {
  // The paper gives no values; its implementation used PCL's FastBilateralFilter, whose defaults
  // these are. sigma_r = 5 cm keeps steps of >= 10 cm (2 sigma_r) apart: across such a step the
  // range weight is <= exp(-2) = 0.14, so rock edges stay edges.
  double sigma_s_px = 15.0;  // [px of the input image] Spatial standard deviation (grid cell side).
  double sigma_r_m = 0.05;   // [m] Range (depth) standard deviation (grid cell depth).
  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<BilateralOptions>& Table();  // Names, units, ranges (util/option_table.h).
};

// Largest bilateral grid we agree to allocate (cells; 8 bytes each, twice). A depth range of
// 65 m (the uint16-millimetre maximum) at the defaults needs ~2.2 M cells; only corrupt depth or
// absurd options reach this.
constexpr long kMaxBilateralGridCells = 1L << 24;

// Filters `depth` (metres, NaN invalid). Same size as the input; invalid pixels come out NaN.
// Throws Error for bad options or when the grid would exceed kMaxBilateralGridCells.
DepthImage BilateralFilterDepth(const DepthImage& depth, const BilateralOptions& options = {});
// Same, writing into *out (reuses its buffer; out must not alias depth).
void BilateralFilterDepth(const DepthImage& depth, const BilateralOptions& options,
                          DepthImage* out);

}  // namespace trailpatch
