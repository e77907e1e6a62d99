// Fig. 6 histogram figures: sizes, determinism, and that the pixels show the data (bar heights
// and outline rows read back from the image match the fractions within a pixel).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>

#include "fig6_specs.h"
#include "report_test_util.h"
#include "test_util.h"
#include "trailpatch/codec/png_codec.h"
#include "trailpatch/report/figures.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

using test::ArtefactPath;

bool IsManBar(const Rgb8& p) {  // The blue fill (over white or a grid line) or its outline.
  return int(p.b) - int(p.r) > 40 && p.g > 90 && p.r < 200;
}
bool IsAutoLine(const Rgb8& p) { return p == kAutoLine; }
bool InLegend(const HistogramFigureInfo& f, int x, int y) {
  return x >= f.legend_x && x < f.legend_x + f.legend_w && y >= f.legend_y &&
         y < f.legend_y + f.legend_h;
}
int MedianColumn(const HistogramFigureInfo& f, double m) {
  return f.plot_x + int(std::lround((m - f.lo) / (f.hi - f.lo) * f.plot_w));
}

// A column inside bin i, away from both median lines (they cross the bars).
int ProbeColumn(const HistogramFigureInfo& f, int i) {
  const int a = f.BinLeftPx(i), b = f.BinLeftPx(i + 1);
  for (int x = a + 2; x < b - 2; ++x) {
    if (std::abs(x - MedianColumn(f, f.man_median)) > 4 && std::abs(x - MedianColumn(f, f.auto_median)) > 4)
      return x;
  }
  return -1;
}

// Checks every bin not under the legend: the man bar's top row and the auto outline's rows in
// the image equal FractionRowPx(fraction) within a pixel (the outline is 2 px thick).
void ExpectPixelsMatchFractions(const RgbImage& img, const HistogramFigureInfo& f) {
  const int y_bottom = f.plot_y + f.plot_h;
  int checked = 0;
  for (int i = 0; i < f.bins; ++i) {
    const int x = ProbeColumn(f, i);
    if (x < 0) continue;
    bool legend = false;
    int man_top = -1, auto_lo = -1, auto_hi = -1;
    for (int y = f.plot_y; y < y_bottom; ++y) {
      if (InLegend(f, x, y)) {
        legend = true;
        continue;
      }
      if (man_top < 0 && IsManBar(img(x, y))) man_top = y;
      if (IsAutoLine(img(x, y))) {
        if (auto_lo < 0) auto_lo = y;
        auto_hi = y;
      }
    }
    // A bar reaching into the legend box is hidden there; skip such bins.
    if (legend && f.FractionRowPx(std::max(f.man_fraction[i], f.auto_fraction[i])) <=
                      f.legend_y + f.legend_h)
      continue;
    ++checked;
    // A non-empty bar is at least one row tall.
    const int man_expected = std::min(f.FractionRowPx(f.man_fraction[i]), y_bottom - 1);
    const int auto_expected = f.FractionRowPx(f.auto_fraction[i]);
    // Where the auto outline (2 px, drawn on top) crosses the bar's top, the first blue row
    // can be just below it.
    const int man_tol = std::abs(man_expected - auto_expected) <= 2 ? 3 : 1;
    if (f.man_fraction[i] <= 0) {
      EXPECT_EQ(man_top, -1) << "bin " << i << ": no man bar expected";
    } else {
      EXPECT_NEAR(man_top, man_expected, man_tol) << "bin " << i << " man fraction " << f.man_fraction[i];
    }
    if (f.auto_fraction[i] <= 0) {
      EXPECT_EQ(auto_lo, -1) << "bin " << i << ": no auto outline expected";
    } else {
      EXPECT_NEAR(auto_lo, auto_expected, 1) << "bin " << i;
      EXPECT_NEAR(auto_hi, auto_expected, 1) << "bin " << i;
    }
  }
  EXPECT_GE(checked, f.bins / 2);
}

HistogramFigureSpec NormalSpec(uint64_t seed) {
  Rng rng(seed, 6);
  HistogramFigureSpec spec;
  spec.title = "DoN";
  spec.unit = "deg";
  // Shapes like Table I: man DoN ~ 4.95 +- 3.45 (n = 867), auto ~ 3.65 +- 2.85 (100x more).
  for (int i = 0; i < 867; ++i) spec.man.push_back(std::abs(rng.Normal(4.95, 3.45)));
  for (int i = 0; i < 86700; ++i) spec.automatic.push_back(std::abs(rng.Normal(3.65, 2.85)));
  return spec;
}

TEST(HistogramFigure, WritesPngOfTheRequestedSizeDeterministically) {
  const HistogramFigureSpec spec = NormalSpec(test::BaseSeed());
  const std::string a = ArtefactPath("histogram_don.png");
  const std::string b = test::ScratchDir("report_histogram") + "/again.png";
  const HistogramFigureInfo info = WriteHistogramFigure(a, spec);
  WriteHistogramFigure(b, spec);
  std::printf("artefact: %s\n", a.c_str());
  const RgbImage img = ReadPngRgb8(a);
  EXPECT_EQ(img.width, 800);
  EXPECT_EQ(img.height, 500);
  EXPECT_EQ(ReadFileToString(a), ReadFileToString(b)) << "same spec must give the same bytes";
  EXPECT_EQ(info.man_n, 867u);
  EXPECT_EQ(info.auto_n, 86700u);
  // Another size is honoured too.
  HistogramFigureSpec big = spec;
  big.width_px = 1200;
  big.height_px = 700;
  const RgbImage img2 = RenderHistogramFigure(big);
  EXPECT_EQ(img2.width, 1200);
  EXPECT_EQ(img2.height, 700);
}

TEST(HistogramFigure, OneBinSampleMakesOneTallBar) {
  HistogramFigureSpec spec;
  spec.title = "kmax";
  spec.unit = "1/m";
  spec.auto_range = false;
  spec.range_lo = 0;
  spec.range_hi = 30;
  spec.bins = 30;
  spec.man.assign(50, 4.5);          // All in bin 4.
  spec.automatic.assign(5000, 20.5);  // All in bin 20.
  HistogramFigureInfo f;
  const RgbImage img = RenderHistogramFigure(spec, &f);
  WriteFigurePng(ArtefactPath("histogram_one_bin.png"), img);
  ASSERT_EQ(f.bins, 30);
  EXPECT_EQ(f.man_fraction[4], 1.0);
  EXPECT_EQ(f.auto_fraction[20], 1.0);
  const int y_bottom = f.plot_y + f.plot_h;
  const int tall_top = f.FractionRowPx(1.0);
  EXPECT_LT(tall_top, f.plot_y + f.plot_h / 2) << "a fraction of 1 fills most of the height";

  // Bin 4: blue from the baseline up to the top of the bar, white above it.
  const int x4 = ProbeColumn(f, 4);
  ASSERT_GE(x4, 0);
  for (int y = tall_top + 1; y < y_bottom; ++y) ASSERT_TRUE(IsManBar(img(x4, y))) << "row " << y;
  EXPECT_FALSE(IsManBar(img(x4, tall_top - 3)));
  // Every other bin has no blue at all.
  for (int i = 0; i < f.bins; ++i) {
    if (i == 4) continue;
    const int x = ProbeColumn(f, i);
    if (x < 0) continue;
    for (int y = f.plot_y; y < y_bottom; ++y) {
      if (InLegend(f, x, y)) continue;
      ASSERT_FALSE(IsManBar(img(x, y))) << "bin " << i << " row " << y;
    }
  }
  // Bin 20: the auto outline's top at the same height; its verticals at the bin's two edges.
  const int x20 = ProbeColumn(f, 20);
  ASSERT_GE(x20, 0);
  int orange_rows = 0;
  EXPECT_FALSE(InLegend(f, x20, tall_top - 2)) << "the legend leaves room above the tallest bar";
  for (int y = f.plot_y; y < y_bottom; ++y) {
    if (InLegend(f, x20, y) || !IsAutoLine(img(x20, y))) continue;
    ++orange_rows;
    EXPECT_NEAR(y, tall_top, 1);
  }
  EXPECT_GE(orange_rows, 1);
  const int edge_l = f.BinLeftPx(20), edge_r = f.BinLeftPx(21);
  EXPECT_TRUE(IsAutoLine(img(edge_l, (tall_top + y_bottom) / 2)));
  EXPECT_TRUE(IsAutoLine(img(edge_r, (tall_top + y_bottom) / 2)));
  // Both medians drawn dashed in their colours: several separate runs in their columns.
  for (auto [median, colour] : {std::pair{4.5, kManMedian}, std::pair{20.5, kAutoMedian}}) {
    const int x = MedianColumn(f, median);
    int runs = 0, on = 0;
    bool prev = false;
    for (int y = f.plot_y; y < y_bottom; ++y) {
      const bool hit = img(x, y) == colour;
      on += hit;
      runs += hit && !prev;
      prev = hit;
    }
    EXPECT_GE(runs, 8) << "median " << median;
    EXPECT_GT(on, f.plot_h / 4);
    EXPECT_LT(on, f.plot_h * 9 / 10);
  }
  ExpectPixelsMatchFractions(img, f);
}

TEST(HistogramFigure, BarHeightsFollowRandomData) {
  // Property: for random samples, every bar's top and every outline row read from the picture
  // agree with the computed fractions. Seed printed by the test main.
  for (int trial = 0; trial < 5; ++trial) {
    const uint64_t seed = test::BaseSeed() + trial;
    Rng rng(seed, 1);
    HistogramFigureSpec spec;
    spec.title = "trial";
    spec.bins = 10 + int(rng.Below(40));
    for (int i = 0; i < 300 + int(rng.Below(700)); ++i) spec.man.push_back(rng.Normal(-1.9, 3.9));
    for (int i = 0; i < 20000; ++i) spec.automatic.push_back(rng.Normal(-1.1, 1.75));
    HistogramFigureInfo f;
    const RgbImage img = RenderHistogramFigure(spec, &f);
    SCOPED_TRACE("seed " + std::to_string(seed) + " bins " + std::to_string(spec.bins));
    ExpectPixelsMatchFractions(img, f);
  }
}

TEST(HistogramFigure, FractionsAreNormalisedPerSample) {
  HistogramFigureSpec spec = NormalSpec(test::BaseSeed());
  spec.auto_range = false;
  spec.range_lo = 0;
  spec.range_hi = 40;  // Covers both samples entirely.
  HistogramFigureInfo f;
  RenderHistogramFigure(spec, &f);
  EXPECT_EQ(f.man_outside, 0u);
  EXPECT_NEAR(std::accumulate(f.man_fraction.begin(), f.man_fraction.end(), 0.0), 1.0, 1e-12);
  EXPECT_NEAR(std::accumulate(f.auto_fraction.begin(), f.auto_fraction.end(), 0.0), 1.0, 1e-12);
  // With the automatic 1..99% range some values fall outside and are reported, not renormalised.
  spec.auto_range = true;
  RenderHistogramFigure(spec, &f);
  const double man_sum = std::accumulate(f.man_fraction.begin(), f.man_fraction.end(), 0.0);
  EXPECT_GT(f.man_outside + f.auto_outside, 0u);
  EXPECT_NEAR(man_sum, 1.0 - double(f.man_outside) / f.man_n, 1e-12);
}

TEST(HistogramFigure, AutomaticRangeIsTheCommonPercentileRange) {
  HistogramFigureSpec spec;
  for (int i = 0; i < 100; ++i) spec.man.push_back(i);         // P1 = 0.99, P99 = 98.01
  for (int i = 0; i < 100; ++i) spec.automatic.push_back(50 + i);  // P1 = 50.99, P99 = 148.01
  HistogramFigureInfo f;
  RenderHistogramFigure(spec, &f);
  EXPECT_NEAR(f.lo, 0.99, 1e-12);
  EXPECT_NEAR(f.hi, 148.01, 1e-12);
  EXPECT_EQ(f.bins, 30);
  // Median of the whole sample: mean of the middle two.
  EXPECT_DOUBLE_EQ(f.man_median, 49.5);
  // Constant data: a unit-wide range around it, no division by zero.
  spec.man.assign(10, 3.0);
  spec.automatic.assign(10, 3.0);
  RenderHistogramFigure(spec, &f);
  EXPECT_DOUBLE_EQ(f.lo, 2.5);
  EXPECT_DOUBLE_EQ(f.hi, 3.5);
  // Empty samples draw an empty plot.
  spec.man.clear();
  spec.automatic.clear();
  const RgbImage img = RenderHistogramFigure(spec, &f);
  EXPECT_EQ(f.man_n, 0u);
  EXPECT_EQ(img.width, 800);
}

TEST(HistogramFigure, BadInputIsAClearError) {
  HistogramFigureSpec spec;
  spec.title = "DoNG";
  spec.man = {1, 2, NAN};
  try {
    RenderHistogramFigure(spec);
    FAIL() << "NaN must not slip into a histogram";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("man[2]"), std::string::npos) << e.what();
  }
  spec.man = {1, 2, 3};
  spec.bins = 0;
  EXPECT_THROW(RenderHistogramFigure(spec), Error);
  spec.bins = 30;
  spec.auto_range = false;
  spec.range_lo = spec.range_hi = 2;
  EXPECT_THROW(RenderHistogramFigure(spec), Error);
  spec.auto_range = true;
  const std::string dir = test::ScratchDir("report_bad");
  try {
    WriteHistogramFigure(dir + "/figure.jpg", spec);
    FAIL() << "non-PNG name accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("figure.jpg"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteHistogramFigure(dir + "/no/such/dir/figure.png", spec), Error);
}

TEST(HistogramGrid, FourMeasuresInOneImageLikeFig6) {
  Rng rng(test::BaseSeed(), 60);
  std::vector<HistogramFigureSpec> specs = test::PaperShapedFig6Specs(&rng);
  HistogramGridOptions options;
  options.title = "Fig. 6: human-selected (man) vs automatically fit (auto) patches";
  const std::string a = ArtefactPath("histogram_grid.png");
  const std::string b = test::ScratchDir("report_grid") + "/again.png";
  const std::vector<HistogramFigureInfo> infos = WriteHistogramGrid(a, specs, options);
  WriteHistogramGrid(b, specs, options);
  std::printf("artefact: %s\n", a.c_str());
  EXPECT_EQ(ReadFileToString(a), ReadFileToString(b));
  const RgbImage img = ReadPngRgb8(a);
  EXPECT_EQ(img.width, 1600);
  EXPECT_GT(img.height, 1000);
  EXPECT_LT(img.height, 1100);
  ASSERT_EQ(infos.size(), 4u);
  EXPECT_LT(infos[0].plot_x, 800);
  EXPECT_GE(infos[1].plot_x, 800);
  EXPECT_GE(infos[3].plot_y, img.height - 500);
  // Each cell's pixels match its own data (the infos are in grid coordinates).
  for (const HistogramFigureInfo& f : infos) ExpectPixelsMatchFractions(img, f);

  // Cells of different sizes are refused, naming the spec.
  specs[2].width_px = 640;
  try {
    RenderHistogramGrid(specs);
    FAIL() << "mixed cell sizes accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("specs[2]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RenderHistogramGrid({}), Error);
}

}  // namespace
}  // namespace trailpatch
