#include "trailpatch/synth/kinect_noise.h"

#include <cmath>
#include <limits>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/synth/fast_math.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {


bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

bool KinectNoiseOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!InRange(sigma_a_m, 0, 0.1) || !InRange(sigma_b_per_m, 0, 0.1) || !InRange(sigma_z0_m, 0, 10))
    return fail("noise.sigma_a_m, sigma_b_per_m in [0, 0.1] and sigma_z0_m in [0, 10] expected");
  if (!InRange(focal_px, 1, 1e5) || !InRange(baseline_m, 1e-3, 10) || !InRange(disparity_step_px, 1e-4, 10))
    return fail("noise.focal_px, baseline_m and disparity_step_px must be positive (and sane)");
  if (!InRange(max_incidence_deg, 0, 90)) return fail("noise.max_incidence_deg must be in [0, 90] deg");
  if (!InRange(min_range_m, 0, 100) || !InRange(max_range_m, min_range_m, 100))
    return fail("noise.min_range_m <= max_range_m, in [0, 100] m, expected");
  if (!InRange(random_dropout_rate, 0, 1)) return fail("noise.random_dropout_rate must be in [0, 1]");
  return true;
}

double KinectNoiseOptions::AxialSigma(double z) const {
  const double dz = z - sigma_z0_m;
  return sigma_a_m + sigma_b_per_m * dz * dz;
}

double KinectNoiseOptions::QuantizeDepth(double z) const {
  const double fb = focal_px * baseline_m;
  const double steps = std::floor(fb / (z * disparity_step_px) + 0.5);
  if (steps < 1) return std::numeric_limits<double>::infinity();  // Beyond the last disparity.
  return fb / (steps * disparity_step_px);
}

DepthImage ApplyKinectNoise(const DepthImage& depth, const Image<float>& cos_incidence,
                            const KinectNoiseOptions& o, Rng* rng, NoiseStats* stats) {
  ThrowIfInvalid(o, "");
  if (cos_incidence.width != depth.width || cos_incidence.height != depth.height)
    throw Error("ApplyKinectNoise: cos_incidence and depth sizes differ");
  NoiseStats s;
  DepthImage out(depth.width, depth.height, kInvalidDepth);
  const double cos_max = std::cos(o.max_incidence_deg * kPi / 180);
  // Standard normals by Box-Muller, both of each pair used (one log, one sincos per two pixels).
  double spare = 0;
  bool have_spare = false;
  auto normal = [&]() {
    if (have_spare) {
      have_spare = false;
      return spare;
    }
    double u1 = rng->Uniform();
    while (u1 <= 0.0) u1 = rng->Uniform();
    const double u2 = rng->Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    double sn, cs;
    synth_internal::SinCos(2 * kPi * u2, &sn, &cs);
    spare = r * sn;
    have_spare = true;
    return r * cs;
  };
  // Draws in row-major pixel order: one uniform per pixel with a surface (random dropout), then
  // normals for the pixels that stay. The sequence is a pure function of the frame's depth.
  for (size_t i = 0; i < depth.size(); ++i) {
    const double z = depth.data[i];
    if (!(z > 0)) continue;
    ++s.input_valid;
    if (!o.enabled) {
      out.data[i] = depth.data[i];
      continue;
    }
    const double u_drop = rng->Uniform();
    if (cos_incidence.data[i] < cos_max) {
      ++s.dropped_grazing;
      continue;
    }
    if (z < o.min_range_m || z > o.max_range_m) {
      ++s.dropped_range;
      continue;
    }
    if (u_drop < o.random_dropout_rate) {
      ++s.dropped_random;
      continue;
    }
    double zn = o.axial_noise ? z + o.AxialSigma(z) * normal() : z;
    if (o.quantize_disparity) zn = o.QuantizeDepth(zn);
    if (!(zn > 0) || !std::isfinite(zn)) continue;
    out.data[i] = static_cast<float>(zn);
  }
  if (stats) *stats = s;
  return out;
}

}  // namespace trailpatch
