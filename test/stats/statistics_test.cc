#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "trailpatch/stats/statistics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

TEST(Statistics, SummaryKnownAnswer) {
  // Hand-computed: mean 5, sample variance ((9+1+1+1+0+0+4+16) / 7) = 32/7.
  const Summary s = Summarize({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8u);
  EXPECT_EQ(s.min, 2);
  EXPECT_EQ(s.max, 9);
  EXPECT_EQ(s.median, 4.5);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(32.0 / 7.0));
  EXPECT_EQ(Summarize({3.0}).std, 0.0);
  EXPECT_EQ(Summarize({1, 3, 2}).median, 2.0);
  EXPECT_EQ(Summarize({}).n, 0u);
}

TEST(Statistics, QuantileKnownAnswersLinearInterpolation) {
  // Type 7: h = (n - 1) q. For {1, 2, 3, 4} (in any order) q = 0.9 gives h = 2.7: 3 + 0.7 (4 - 3).
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_EQ(Quantile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_EQ(Quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_EQ(Quantile({7.5}, 0.9), 7.5);
  EXPECT_EQ(Quantile({10, 0, 5}, 0.5), 5.0);  // h = 1 exactly: no interpolation.
  EXPECT_THROW(Quantile({}, 0.5), Error);
  EXPECT_THROW(Quantile({1, NAN}, 0.5), Error);
  EXPECT_THROW(Quantile({1, 2}, 1.5), Error);
}

TEST(Statistics, QuantileAtOneHalfIsTheMedianAndIsMonotone) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> v(1 + trial % 17);
    for (double& x : v) x = rng.Normal(0, 1);
    ASSERT_DOUBLE_EQ(Quantile(v, 0.5), Median(v)) << "seed " << seed << " trial " << trial;
    double last = Quantile(v, 0.0);
    for (double q = 0.05; q <= 1.0; q += 0.05) {
      const double x = Quantile(v, q);
      ASSERT_GE(x, last) << "seed " << seed << " trial " << trial << " q " << q;
      last = x;
    }
  }
}

TEST(Statistics, NanNeverEntersStatistics) {
  EXPECT_THROW(Summarize({1.0, NAN}, "don_deg"), Error);
  EXPECT_THROW(MakeHistogram({1.0, INFINITY}, 0, 2, 4), Error);
}

TEST(Statistics, HistogramBinsAndOutliers) {
  const Histogram h = MakeHistogram({0.0, 0.5, 1.0, 1.99, 2.0, -1, 3}, 0, 2, 2);
  EXPECT_EQ(h.counts, (std::vector<size_t>{2, 3}));  // The last bin is closed at hi.
  EXPECT_EQ(h.below, 1u);
  EXPECT_EQ(h.above, 1u);
}

TEST(Statistics, KolmogorovSmirnovKnownAnswers) {
  // Disjoint samples: D = 1. Identical samples: D = 0, p = 1.
  EXPECT_EQ(KolmogorovSmirnov2({1, 2, 3}, {4, 5, 6}).statistic, 1.0);
  const KsResult same = KolmogorovSmirnov2({1, 2, 3, 4}, {1, 2, 3, 4});
  EXPECT_EQ(same.statistic, 0.0);
  EXPECT_EQ(same.p_value, 1.0);
  // Hand-computed: a = {1,2,3,4}, b = {3,4,5,6}: at x = 2, F_a = 0.5, F_b = 0 -> D = 0.5.
  EXPECT_DOUBLE_EQ(KolmogorovSmirnov2({1, 2, 3, 4}, {3, 4, 5, 6}).statistic, 0.5);
  // Q_KS tabulated: Q(1.36) ~ 0.049 (the 5% critical value), Q(1.63) ~ 0.0098.
  EXPECT_NEAR(KolmogorovQ(1.358), 0.05, 0.001);
  EXPECT_NEAR(KolmogorovQ(1.628), 0.01, 0.0005);
}

TEST(Statistics, KolmogorovSmirnovCalibratedUnderTheNull) {
  // Property: for two samples of the same distribution, p < 0.05 in about 5% of trials.
  Rng rng(test::BaseSeed());
  int rejections = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> a(200), b(300);
    for (auto& x : a) x = rng.Normal();
    for (auto& x : b) x = rng.Normal();
    rejections += KolmogorovSmirnov2(a, b).p_value < 0.05;
  }
  EXPECT_GT(rejections, trials * 0.01);
  EXPECT_LT(rejections, trials * 0.10);
  // And it detects a shift of half a standard deviation.
  std::vector<double> a(200), b(200);
  for (auto& x : a) x = rng.Normal();
  for (auto& x : b) x = rng.Normal(0.5, 1.0);
  EXPECT_LT(KolmogorovSmirnov2(a, b).p_value, 0.01);
}

TEST(Statistics, WassersteinKnownAnswers) {
  EXPECT_DOUBLE_EQ(Wasserstein1({0, 1, 2}, {0, 1, 2}), 0.0);
  EXPECT_DOUBLE_EQ(Wasserstein1({0, 1, 2}, {3, 4, 5}), 3.0);  // A shift by 3.
  EXPECT_DOUBLE_EQ(Wasserstein1({0}, {0, 2}), 1.0);           // Half the mass moves by 2.
}

TEST(Statistics, BootstrapMedianCiCoversAndIsDeterministic) {
  Rng rng(test::BaseSeed() + 1);
  std::vector<double> v(500);
  for (auto& x : v) x = rng.Normal(3.0, 1.0);
  const ConfidenceInterval a = BootstrapMedianCI(v, 2000, 9), b = BootstrapMedianCI(v, 2000, 9);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_LT(a.lo, 3.0);
  EXPECT_GT(a.hi, 3.0);
  EXPECT_LT(a.hi - a.lo, 0.4);  // ~ 2 * 1.96 * 1.2533 / sqrt(500) = 0.22.
}

}  // namespace
}  // namespace trailpatch
