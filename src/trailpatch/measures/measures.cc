#include "trailpatch/measures/measures.h"

#include <cmath>


namespace trailpatch {

const char* MeasureKey(Measure m) {
  switch (m) {
    case Measure::kDon: return "don_deg";
    case Measure::kDong: return "dong_deg";
    case Measure::kKmin: return "kmin";
    case Measure::kKmax: return "kmax";
  }
  return "";
}
const char* MeasureLabel(Measure m) {
  switch (m) {
    case Measure::kDon: return "DoN";
    case Measure::kDong: return "DoNG";
    case Measure::kKmin: return "k_min";
    case Measure::kKmax: return "k_max";
  }
  return "";
}
const char* MeasureUnit(Measure m) {
  return (m == Measure::kDon || m == Measure::kDong) ? "deg" : "1/m";
}

void MeasureSamples::Append(const MeasureSamples& o) {
  for (int i = 0; i < 4; ++i) values[i].insert(values[i].end(), o.values[i].begin(), o.values[i].end());
}

Thresholds ThresholdsFromSummaries(const Summary& don, const Summary& dong, const Summary& kmin,
                                   const Summary& kmax, double k) {
  Thresholds t;
  t.don_max_deg = don.mean + k * don.std;
  t.dong_max_deg = dong.mean + k * dong.std;
  t.kmin_min = kmin.mean - k * kmin.std;
  t.kmax_max = kmax.mean + k * kmax.std;
  return t;
}

Comparison Compare(const std::vector<double>& a, const std::vector<double>& b, uint64_t seed,
                   double alpha, double close_effect, size_t resamples) {
  Comparison c;
  if (a.empty() || b.empty()) {
    c.verdict = "not enough data";
    return c;
  }
  c.ks = KolmogorovSmirnov2(a, b);
  c.wasserstein = Wasserstein1(a, b);
  const Summary sa = Summarize(a), sb = Summarize(b);
  const double pooled = std::sqrt(0.5 * (sa.std * sa.std + sb.std * sb.std));
  c.effect_size = pooled > 0 ? c.wasserstein / pooled : 0.0;
  c.median_ci_a = BootstrapMedianCI(a, resamples, seed);
  c.median_ci_b = BootstrapMedianCI(b, resamples, seed + 1);
  if (c.ks.p_value >= alpha)
    c.verdict = "indistinguishable (KS p >= " + std::to_string(alpha).substr(0, 4) + ")";
  else if (c.effect_size < close_effect)
    c.verdict = "different but close (Wasserstein < " + std::to_string(close_effect).substr(0, 4) +
                " pooled std)";
  else
    c.verdict = "different";
  return c;
}

}  // namespace trailpatch
