#include "trailpatch/stats/statistics.h"

#include <algorithm>
#include <cmath>

#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + m);
  return 0.5 * (lo + hi);
}

double Quantile(std::vector<double> v, double q, const std::string& what) {
  if (v.empty()) throw Error(what + ": quantile of an empty sample");
  if (!(q >= 0 && q <= 1)) throw Error(what + ": quantile " + std::to_string(q) + " outside [0, 1]");
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw Error(what + ": value " + std::to_string(i) + " is not finite (NaN/inf never enters statistics)");
  const double h = (v.size() - 1) * q;
  const size_t lo = static_cast<size_t>(std::floor(h));
  std::nth_element(v.begin(), v.begin() + lo, v.end());
  const double x_lo = v[lo];
  if (lo + 1 >= v.size() || h == lo) return x_lo;
  const double x_hi = *std::min_element(v.begin() + lo + 1, v.end());
  return x_lo + (h - lo) * (x_hi - x_lo);
}

Summary Summarize(const std::vector<double>& values, const std::string& what) {
  Summary s;
  s.n = values.size();
  if (values.empty()) return s;
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw Error(what + ": value " + std::to_string(i) + " is not finite (NaN/inf never enters statistics)");
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  s.median = Median(values);
  // Two-pass mean / variance (numerically stable for the small samples here).
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / values.size();
  if (values.size() > 1) {
    double ss = 0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(ss / (values.size() - 1));
  }
  return s;
}

Histogram MakeHistogram(const std::vector<double>& values, double lo, double hi, size_t bins) {
  if (!(hi > lo) || bins == 0) throw Error("histogram: need hi > lo and at least one bin");
  Histogram h;
  h.lo = lo;
  h.hi = hi;
  h.counts.assign(bins, 0);
  const double w = (hi - lo) / bins;
  for (double v : values) {
    if (!std::isfinite(v)) throw Error("histogram: value is not finite");
    if (v < lo) {
      ++h.below;
    } else if (v > hi) {
      ++h.above;
    } else {
      size_t i = static_cast<size_t>((v - lo) / w);
      h.counts[std::min(i, bins - 1)]++;
    }
  }
  return h;
}

double KolmogorovQ(double lambda) {
  if (lambda < 1e-3) return 1.0;
  double sum = 0, sign = 1;
  for (int j = 1; j <= 100; ++j) {
    const double term = sign * std::exp(-2.0 * j * j * lambda * lambda);
    sum += term;
    if (std::abs(term) < 1e-12 * std::abs(sum)) break;
    sign = -sign;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

KsResult KolmogorovSmirnov2(std::vector<double> a, std::vector<double> b) {
  KsResult r;
  if (a.empty() || b.empty()) return r;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = a.size(), nb = b.size();
  size_t i = 0, j = 0;
  double d = 0;
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] == x) ++i;  // Ties move both CDFs together.
    while (j < b.size() && b[j] == x) ++j;
    d = std::max(d, std::abs(i / na - j / nb));
  }
  r.statistic = d;
  // Numerical Recipes' form: Q_KS([sqrt(ne) + 0.12 + 0.11/sqrt(ne)] D), ne = na nb / (na + nb).
  const double ne = std::sqrt(na * nb / (na + nb));
  r.p_value = KolmogorovQ((ne + 0.12 + 0.11 / ne) * d);
  return r;
}

double Wasserstein1(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return 0.0;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = a.size(), nb = b.size();
  size_t i = 0, j = 0;
  double x = std::min(a[0], b[0]), area = 0;
  while (i < a.size() || j < b.size()) {
    const double next = (j >= b.size() || (i < a.size() && a[i] <= b[j])) ? a[i] : b[j];
    area += std::abs(i / na - j / nb) * (next - x);
    x = next;
    while (i < a.size() && a[i] == x) ++i;
    while (j < b.size() && b[j] == x) ++j;
  }
  return area;
}

ConfidenceInterval BootstrapMedianCI(const std::vector<double>& values, size_t resamples,
                                     uint64_t seed, double level) {
  ConfidenceInterval ci;
  ci.level = level;
  if (values.empty() || resamples == 0) return ci;
  // A resample is a multiset of indices into the sorted sample, so its median is found by
  // counting draws per index and walking the counts: O(n) per resample, no copy or selection.
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  Rng rng(seed, 0xB007);
  std::vector<double> medians(resamples);
  std::vector<uint32_t> counts(n);
  for (size_t k = 0; k < resamples; ++k) {
    std::fill(counts.begin(), counts.end(), 0u);
    for (size_t i = 0; i < n; ++i) counts[rng.Below(n)]++;
    // Order statistics (0-based) lo = (n - 1) / 2 and hi = n / 2; equal for odd n.
    const size_t lo_rank = (n - 1) / 2, hi_rank = n / 2;
    size_t seen = 0, idx = 0;
    double lo = 0, hi = 0;
    bool have_lo = false;
    for (; idx < n; ++idx) {
      seen += counts[idx];
      if (!have_lo && seen > lo_rank) {
        lo = sorted[idx];
        have_lo = true;
      }
      if (seen > hi_rank) {
        hi = sorted[idx];
        break;
      }
    }
    medians[k] = 0.5 * (lo + hi);
  }
  std::sort(medians.begin(), medians.end());
  const double alpha = (1.0 - level) / 2.0;
  auto quantile = [&](double q) {  // Linear interpolation between order statistics.
    const double pos = q * (medians.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, medians.size() - 1);
    return medians[lo] + (pos - lo) * (medians[hi] - medians[lo]);
  };
  ci.lo = quantile(alpha);
  ci.hi = quantile(1.0 - alpha);
  return ci;
}

}  // namespace trailpatch
