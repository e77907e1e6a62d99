#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "trailpatch/io/study_json.h"
#include "trailpatch/measures/measures.h"
#include "trailpatch/measures/table1.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

Summary FromMoments(double mean, double std) {
  Summary s;
  s.n = 867;
  s.mean = mean;
  s.std = std;
  return s;
}

// Known answer: the "man" rows of the paper's Table I give its thresholds (Sec. III, IV-B).
TEST(Thresholds, PaperTableOneManRowsGiveThePaperThresholds) {
  const Thresholds t = ThresholdsFromSummaries(FromMoments(4.95, 3.45), FromMoments(12.34, 7.54),
                                                    FromMoments(-1.91, 3.89), FromMoments(4.62, 5.02));
  EXPECT_NEAR(t.don_max_deg, 15.3, 0.05);
  EXPECT_NEAR(t.dong_max_deg, 35.0, 0.05);
  EXPECT_NEAR(t.kmin_min, -13.6, 0.05);
  EXPECT_NEAR(t.kmax_max, 19.7, 0.05);
}

MeasureSamples Gaussian(uint64_t seed, size_t n, double shift) {
  Rng rng(seed);
  MeasureSamples s;
  for (size_t i = 0; i < n; ++i) {
    s[Measure::kDon].push_back(std::abs(rng.Normal(4 + shift, 3)));
    s[Measure::kDong].push_back(std::abs(rng.Normal(12 + shift, 7)));
    s[Measure::kKmin].push_back(rng.Normal(-2 + shift, 3));
    s[Measure::kKmax].push_back(rng.Normal(4 + shift, 4));
  }
  return s;
}

TEST(Thresholds, FromSamplesAreMeanPlusThreeSampleSigma) {
  const MeasureSamples man = Gaussian(test::BaseSeed(), 500, 0);
  const ThresholdsResult r = ComputeThresholds(man, {{{"h.json", "sha256:0"}}, ""});
  const Json t = ThresholdsToJson(r);
  const Summary don = Summarize(man[Measure::kDon]);
  EXPECT_DOUBLE_EQ(r.values.don_max_deg, don.mean + 3 * don.std);
  EXPECT_EQ(t["source"], Json::parse(R"({"human": [{"file": "h.json", "content_hash": "sha256:0"}]})"));
  EXPECT_DOUBLE_EQ(t["don_max_deg"].get<double>(), don.mean + 3 * don.std);
  const Summary kmin = Summarize(man[Measure::kKmin]);
  EXPECT_DOUBLE_EQ(t["kmin_min"].get<double>(), kmin.mean - 3 * kmin.std);
  EXPECT_EQ(t["statistics"]["kmax"]["n"], 500);
  size_t counted = 0;
  for (const auto& c : t["statistics"]["dong_deg"]["histogram"]["counts"]) counted += c.get<size_t>();
  EXPECT_EQ(counted, 500u);
}

TEST(Table1, RowsTestsAndDroppedFraction) {
  const MeasureSamples man = Gaussian(test::BaseSeed() + 1, 400, 0);
  const MeasureSamples same = Gaussian(test::BaseSeed() + 2, 4000, 0);
  const MeasureSamples shifted = Gaussian(test::BaseSeed() + 3, 4000, 3);
  DropCounts drops;
  drops.valid = 986;
  drops.rejected_curvature = 10;
  drops.rejected_residual = 4;
  const Table1 table = BuildTable1(man, same, drops, 5);
  const Json t = Table1ToJson(table);
  EXPECT_EQ(table.automatic[static_cast<int>(Measure::kKmin)].n, 4000u);
  EXPECT_NEAR(t["dropped_fraction"].get<double>(), 0.014, 1e-12);
  EXPECT_EQ(t["rows"]["man"]["kmin"]["n"], 400);
  EXPECT_EQ(t["rows"]["auto"]["kmin"]["n"], 4000);
  for (Measure m : kMeasures) {
    EXPECT_GT(t["tests"][MeasureKey(m)]["ks_p_value"].get<double>(), 0.001) << MeasureKey(m);
    EXPECT_NE(t["tests"][MeasureKey(m)]["verdict"].get<std::string>(), "different") << MeasureKey(m);
  }
  const Json d = Table1ToJson(BuildTable1(man, shifted, drops, 5));
  EXPECT_EQ(d["tests"]["kmin"]["verdict"], "different");
  EXPECT_LT(d["tests"]["kmin"]["ks_p_value"].get<double>(), 1e-6);
  const std::string md = Table1Markdown(table);
  EXPECT_NE(md.find("| DoN (deg) |"), std::string::npos) << md;
  EXPECT_NE(md.find("Dropped by the validation checks: 1.4% of 1000"), std::string::npos) << md;
  const std::string csv = Table1Csv(table);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "measure,row,n,min,max,med,avg,std");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  // Deterministic for a seed.
  EXPECT_EQ(DumpJson(Table1ToJson(BuildTable1(man, same, drops, 5))), DumpJson(t));
}

}  // namespace
}  // namespace trailpatch
