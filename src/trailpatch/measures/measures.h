// The four patch measures of Table I and Fig. 6 (paper Sec. IV-B) gathered from `human` and
// `auto` outputs (io/study_json.h reads them from H.json and P.json), the 3-sigma thresholds
// derived from them, and the comparison of the two.
//
// Which patches count:
//   man   every footstep whose fit produced a patch (valid or rejected by steps 13-15: the
//         paper's human rows include curvatures beyond its own limits); fits that failed are
//         listed by the `human` command and left out here.
//   auto  the validated patches (status "valid") only: what the system outputs.
// DoN is the angle between the two integral-image normals (step 7) at the patch's pixel; DoNG is,
// for man, the angle between the fitted patch normal and -g (Sec. IV-B), for auto the step-9
// measure at the seed, which the saliency test bounds (footnote 10: "all values for auto are
// defined to fall within" the thresholds).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "trailpatch/patch/status.h"
#include "trailpatch/patch/thresholds.h"
#include "trailpatch/stats/statistics.h"

namespace trailpatch {

enum class Measure { kDon, kDong, kKmin, kKmax };
constexpr std::array<Measure, 4> kMeasures = {Measure::kDon, Measure::kDong, Measure::kKmin,
                                              Measure::kKmax};
const char* MeasureKey(Measure m);    // "don_deg", "dong_deg", "kmin", "kmax"
const char* MeasureLabel(Measure m);  // "DoN", "DoNG", "k_min", "k_max"
const char* MeasureUnit(Measure m);   // "deg", "deg", "1/m", "1/m"

struct MeasureSamples {
  std::array<std::vector<double>, 4> values;  // Indexed by Measure.
  std::vector<double>& operator[](Measure m) { return values[static_cast<int>(m)]; }
  const std::vector<double>& operator[](Measure m) const { return values[static_cast<int>(m)]; }
  void Append(const MeasureSamples& o);
};

// Dropped patches by reason over all validated ones (the paper: 1.4%, steps 13-14).
using DropCounts = StatusCounts;

// Sec. IV-B: phi_d = mean + 3 sigma of DoN, phi_g = mean + 3 sigma of DoNG,
// kappa_min = mean - 3 sigma of kmin, kappa_max = mean + 3 sigma of kmax.
Thresholds ThresholdsFromSummaries(const Summary& don, const Summary& dong, const Summary& kmin,
                                   const Summary& kmax, double sigmas = 3.0);

// Per-measure comparison of two samples (beyond the paper).
struct Comparison {
  KsResult ks;
  double wasserstein = 0;
  double effect_size = 0;  // Wasserstein / pooled standard deviation.
  ConfidenceInterval median_ci_a, median_ci_b;
  std::string verdict;
};
// `seed` drives the bootstrap. Verdict: "indistinguishable" when KS p >= alpha; "different but
// close" when the effect size < close_effect; "different" otherwise.
constexpr double kVerdictAlpha = 0.05;        // KS significance level.
constexpr double kVerdictCloseEffect = 0.25;  // [pooled std] "close" below this Wasserstein.
constexpr size_t kBootstrapResamples = 2000;  // Of each median CI.
Comparison Compare(const std::vector<double>& a, const std::vector<double>& b, uint64_t seed,
                   double alpha = kVerdictAlpha, double close_effect = kVerdictCloseEffect,
                   size_t resamples = kBootstrapResamples);

}  // namespace trailpatch
