// Kinect v1 depth noise on a noise-free rendered depth image, applied per pixel in row-major
// order with one Rng per frame (Rng(seed, frame index)), so frames can be noised in parallel and
// the result does not depend on the thread count. Gaussians come from Box-Muller on the Rng's
// uniforms, both values of each pair used.
//
// For a pixel with true optical depth z and incidence angle theta (ray vs surface normal):
//  1. Dropout (no return) when theta > max_incidence_deg (grazing: the speckle pattern is lost),
//     when z is outside [min_range_m, max_range_m], or at random with random_dropout_rate.
//  2. Axial noise along the pixel's ray (the pixel stays, its depth changes):
//       z' = z + sigma_z(z) N(0, 1),  sigma_z(z) = a + b (z - z0)^2,
//     a = 0.0012 m, b = 0.0019 1/m, z0 = 0.4 m (Nguyen, Izadi & Lovell, 3DIMPVT 2012, Eq. 6;
//     the angle-dependent term is left out).
//  3. Disparity quantisation: the Kinect measures disparity d = f B / z in 1/8 px steps
//     (f = 580 px IR focal length, B = 0.075 m projector baseline):
//       z'' = f B / (step round(f B / (z' step)))
//     i.e. depth steps of dz ~= step z^2 / (f B) = 2.87e-3 z^2 m.
// Depths written to PNG are then rounded to millimetres by CanonicalWriter::Quantize.
#pragma once

#include <string>

#include "trailpatch/codec/image.h"
#include "trailpatch/util/random.h"

namespace trailpatch {

struct KinectNoiseOptions {
  bool enabled = true;                 // false: depth passes through unchanged (exact truth).
  bool axial_noise = true;             // Step 2.
  double sigma_a_m = 0.0012;           // [m]   a of sigma_z.
  double sigma_b_per_m = 0.0019;       // [1/m] b of sigma_z.
  double sigma_z0_m = 0.4;             // [m]   z0 of sigma_z.
  bool quantize_disparity = true;      // Step 3.
  double focal_px = 580.0;             // [px] IR camera focal length of the disparity model.
  double baseline_m = 0.075;           // [m]  Projector-camera baseline.
  double disparity_step_px = 0.125;    // [px] Disparity resolution.
  double max_incidence_deg = 78.0;     // [deg] Grazing dropout threshold.
  double min_range_m = 0.5;            // [m] No return closer (optical z).
  double max_range_m = 4.0;            // [m] No return further.
  double random_dropout_rate = 0.002;  // Fraction of the remaining pixels dropped at random.

  bool Check(std::string* why = nullptr) const;
  // sigma_z(z) [m] of step 2.
  double AxialSigma(double z_m) const;
  // Step 3 alone: the depth the disparity lattice reports for depth z [m].
  double QuantizeDepth(double z_m) const;
};

struct NoiseStats {
  size_t input_valid = 0;       // Pixels with a rendered depth.
  size_t dropped_grazing = 0;
  size_t dropped_range = 0;
  size_t dropped_random = 0;
};

// `cos_incidence` as RenderedFrame::cos_incidence. Returns the noisy depth (NaN = no return).
DepthImage ApplyKinectNoise(const DepthImage& depth_m, const Image<float>& cos_incidence,
                            const KinectNoiseOptions& options, Rng* rng, NoiseStats* stats = nullptr);

}  // namespace trailpatch
