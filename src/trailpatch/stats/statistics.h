// Descriptive statistics, histograms and two-sample comparisons for Table I (paper Section IV-B)
// and beyond: Kolmogorov-Smirnov, Wasserstein-1 and bootstrap confidence intervals of medians.
// Inputs must be finite: Summarize() and friends throw Error on NaN/inf instead of letting it
// slip into a histogram (PCL's DoN turns NaN into 0 silently; we do not). Their JSON is
// io/study_json.h's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>


namespace trailpatch {

// Table I's columns: min, max, med, avg, std (sample standard deviation, n - 1), and n.
struct Summary {
  size_t n = 0;
  double min = 0, max = 0, median = 0, mean = 0, std = 0;
};

// Throws Error naming `what` when a value is not finite. n = 0 gives all zeros; n = 1 std = 0.
Summary Summarize(const std::vector<double>& values, const std::string& what = "values");

// Median of a sample (mean of the middle two for even n). Empty -> 0.
double Median(std::vector<double> values);

// The q-quantile, 0 <= q <= 1, by linear interpolation between order statistics (Hyndman & Fan
// type 7, R's and numpy's default): with x_(0) <= ... <= x_(n-1) and h = (n - 1) q,
// Q(q) = x_(floor h) + (h - floor h) (x_(floor h + 1) - x_(floor h)). Q(0) = min, Q(1) = max,
// Q(0.5) = Median(). Throws Error naming `what` for an empty sample, a non-finite value or q
// outside [0, 1].
double Quantile(std::vector<double> values, double q, const std::string& what = "values");

struct Histogram {
  double lo = 0, hi = 0;        // Range covered by the bins.
  std::vector<size_t> counts;   // counts[i] covers [lo + i w, lo + (i + 1) w), the last bin closed.
  size_t below = 0, above = 0;  // Values outside [lo, hi].
  double bin_width() const { return counts.empty() ? 0 : (hi - lo) / counts.size(); }
};

Histogram MakeHistogram(const std::vector<double>& values, double lo, double hi, size_t bins);

struct KsResult {
  double statistic = 0;  // D = sup |F_a - F_b|.
  double p_value = 1;    // Asymptotic (Kolmogorov distribution with Stephens' small-sample factor).
};
KsResult KolmogorovSmirnov2(std::vector<double> a, std::vector<double> b);

// Kolmogorov's Q_KS(lambda) = 2 sum_{j>=1} (-1)^{j-1} exp(-2 j^2 lambda^2).
double KolmogorovQ(double lambda);

// Earth mover's distance between the two empirical distributions: integral of |F_a - F_b|.
double Wasserstein1(std::vector<double> a, std::vector<double> b);

struct ConfidenceInterval {
  double lo = 0, hi = 0, level = 0.95;
};
// Percentile bootstrap of the median: `resamples` draws with replacement, seeded (deterministic).
ConfidenceInterval BootstrapMedianCI(const std::vector<double>& values, size_t resamples,
                                     uint64_t seed, double level = 0.95);

}  // namespace trailpatch
