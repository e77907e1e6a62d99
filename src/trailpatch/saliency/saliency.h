// Stages II and III of the automatic pipeline (paper Sec. III, steps 5-9) on the downsampled
// cloud D:
//  Step 5  fixation point f = l_d g + l_f ([1 0 0]^T x g), g the unit gravity (down) in the camera
//          frame. [1 0 0] is the camera's right axis, so [1 0 0] x g is horizontal (orthogonal to
//          g) and points forward: for a camera pitched 45 deg down, g = (0, .707, .707) and
//          [1 0 0] x g = (0, -.707, .707), i.e. ahead along the ground (optical frame: y down,
//          z forward). f is l_d below and l_f ahead of the camera, "two steps ahead".
//  Step 6  seeds S = the valid points of D within R of f (DtFP saliency).
//  Step 7  normals N (window ~2 r f / Z) and N_s (~r f / Z) at every seed (normals.h).
//  Step 8  remove seeds with N . N_s < cos(phi_d) (DoN saliency).
//  Step 9  remove seeds with -N . g < cos(phi_g) (DoNG saliency).
// A seed whose window is too sparse for N or N_s is removed at step 7 and counted as such (it
// has no DoN to test), never given a zero normal. Every step-6 seed is kept in the result with
// its measurements and the step that removed it, for the pipeline's output and statistics.
// Everything here is a pure function of its inputs: frames can be processed in parallel.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "trailpatch/patch/thresholds.h"
#include "trailpatch/saliency/normals.h"
#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/sensor/organized_cloud.h"

namespace trailpatch {

struct FixationOptions {
  double l_d_m = 1.0;         // [m] Down from the camera to f (the camera's height as carried).
  double l_f_m = 1.2;         // [m] Forward to f (two human steps minus the body-camera offset).
  double roi_radius_m = 0.7;  // [m] R: seeds are the points within R of f.
  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<FixationOptions>& Table();  // Names, units, ranges (util/option_table.h).
};

// Step 5. gravity_in_cam must be a finite unit vector (|g| within 1e-3 of 1), else Error.
Eigen::Vector3d FixationPoint(const Eigen::Vector3d& gravity_in_cam,
                              const FixationOptions& options);

struct SaliencyOptions {
  FixationOptions fixation;  // Stage II.
  NormalOptions normals;     // Step 7.
  // [deg] phi_d, phi_g: the human-selected patches' mean + 3 sigma (paper Sec. IV-B).
  double don_max_deg = Thresholds().don_max_deg;    // Step 8: keep N . N_s >= cos(phi_d).
  double dong_max_deg = Thresholds().dong_max_deg;  // Step 9: keep -N . g >= cos(phi_g).
  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<SaliencyOptions>& Table();  // Names, units, ranges (util/option_table.h).
};

// Which step removed a seed (or an evaluated pixel).
enum class SeedFate : uint8_t {
  kKept,        // Passed steps 6-9.
  kNoPoint,     // The pixel of D has no valid point (EvaluatePixel only).
  kOutsideRoi,  // Farther than R from f (step 6; EvaluatePixel only, seeds are inside).
  kNoNormal,    // Step 7: N or N_s could not be estimated (window too sparse / degenerate).
  kDon,         // Step 8.
  kDong,        // Step 9.
};
// "kept", "no_point", "outside_roi", "no_normal", "don", "dong".
const char* ToString(SeedFate fate);

struct Seed {
  static constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  // [px] In D; FullResolutionPixel(pixel, factor) (downsample.h) is where it lies in C.
  Eigen::Vector2i pixel = Eigen::Vector2i::Zero();
  Eigen::Vector3f point = Eigen::Vector3f::Constant(kNaN);         // [m] D's point, camera frame.
  float fixation_distance_m = kNaN;                                // [m] |point - f| (DtFP).
  Eigen::Vector3f normal = Eigen::Vector3f::Constant(kNaN);        // N, unit, toward the camera.
  Eigen::Vector3f normal_small = Eigen::Vector3f::Constant(kNaN);  // N_s.
  float don_deg = kNaN;   // [deg] angle(N, N_s); NaN without both normals.
  float dong_deg = kNaN;  // [deg] angle(N, -g); NaN without N.
  SeedFate fate = SeedFate::kKept;
};

// How many seeds each step removed (for the pipeline's output). roi_seeds = no_normal +
// removed_don + removed_dong + kept.
struct SaliencyCounts {
  int valid_points = 0;  // Valid points of D.
  int roi_seeds = 0;     // Step 6: |S| after the DtFP test.
  int no_normal = 0;     // Step 7.
  int removed_don = 0;   // Step 8.
  int removed_dong = 0;  // Step 9.
  int kept = 0;          // |S| entering stage IV.
};

struct SaliencyResult {
  Eigen::Vector3d fixation_point = Eigen::Vector3d::Zero();  // [m] f, camera frame.
  std::vector<Seed> seeds;  // All step-6 seeds in raster order of D, each with its fate.
  std::vector<int> kept;    // Indices into seeds of the kept ones (ascending).
  SaliencyCounts counts;
};

// Stages II-III. `down_cloud` is D with its intrinsics (Preprocess() output). Builds the
// integral images itself; the overload taking them lets a caller reuse them (EvaluatePixel).
// Throws Error for bad options, bad gravity or a cloud whose size differs from the intrinsics'.
SaliencyResult ComputeSaliency(const OrganizedCloud& down_cloud, const Intrinsics& down_intrinsics,
                               const Eigen::Vector3d& gravity_in_cam,
                               const SaliencyOptions& options = {});
SaliencyResult ComputeSaliency(const OrganizedCloud& down_cloud, const Intrinsics& down_intrinsics,
                               const IntegralMoments& moments,
                               const Eigen::Vector3d& gravity_in_cam,
                               const SaliencyOptions& options);
// Same, into *out, reusing its buffers (for per-frame loops; the seeds of a frame are megabytes).
// *out is overwritten in full.
void ComputeSaliency(const OrganizedCloud& down_cloud, const Intrinsics& down_intrinsics,
                     const IntegralMoments& moments, const Eigen::Vector3d& gravity_in_cam,
                     const SaliencyOptions& options, SaliencyResult* out);

// Steps 5-9 at one pixel (u, v) of D, whether or not it is a seed: for the human-selected
// footholds (the annotated full-resolution pixel maps to D by DownsampledPixel()). The fate
// applies the tests in the paper's order (point, ROI, normals, DoN, DoNG); every measure that
// can be computed is filled in even when an earlier test fails.
Seed EvaluatePixel(const OrganizedCloud& down_cloud, const Intrinsics& down_intrinsics,
                   const IntegralMoments& moments, const Eigen::Vector3d& gravity_in_cam, int u,
                   int v, const SaliencyOptions& options = {});

}  // namespace trailpatch
