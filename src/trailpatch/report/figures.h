// Fig. 6 of Kanoulas & Vona (ICRA 2014, Sec. IV-B): histograms of DoN, DoNG, kmin and kmax for
// the human-selected ("man") and the automatically fit ("auto") patches, drawn here overlaid in
// one plot per measure so the two distributions can be compared directly.
//
// The two samples differ in size by about 100x (867 man vs 82052 auto patches in the paper), so
// each is drawn as the fraction of its own sample per bin: man as translucent filled bars, auto
// as a step outline, each with its median as a vertical dashed line in a darker shade. Bins and
// the range are common to both samples. Drawing is OpenCV (kept inside figures.cc); the PNG is
// written atomically and its bytes depend only on the spec (no time stamps, no randomness).
#pragma once

#include <string>
#include <vector>

#include "trailpatch/codec/image.h"

namespace trailpatch {

struct HistogramFigureSpec {
  std::string title;                 // Measure name, e.g. "DoN", "kmin".
  std::string unit;                  // Unit label of the x axis, e.g. "deg", "1/m"; may be empty.
  std::vector<double> man;           // Human-selected sample (must be finite).
  std::vector<double> automatic;     // Automatically fit sample (must be finite).
  std::string man_label = "man";     // Legend text of each sample.
  std::string auto_label = "auto";
  // Bin range [x units]. When auto_range is true it is the common range
  // [min(P_lo(man), P_lo(auto)), max(P_hi(man), P_hi(auto))] of both samples' percentiles
  // (linear interpolation between order statistics), widened by 0.5 either side when degenerate.
  bool auto_range = true;
  double range_lo = 0.0;             // [x units] Used when auto_range is false; < range_hi.
  double range_hi = 1.0;             // [x units]
  double percentile_lo = 1.0;        // [%] Lower percentile for auto_range, in [0, percentile_hi).
  double percentile_hi = 99.0;       // [%] Upper percentile for auto_range, in (percentile_lo, 100].
  int bins = 30;                     // Number of equal-width bins, 1..1000.
  int width_px = 800;                // [px] Image size, 320..4000 x 240..4000.
  int height_px = 500;               // [px]

  // All fields in range and every value finite; `why` names the field ("man[12]") when false.
  bool Check(std::string* why = nullptr) const;
};

// What was drawn, as data: the report can print the bins beside the picture and tests can find
// a bin's pixel columns without knowing the layout.
struct HistogramFigureInfo {
  double lo = 0, hi = 0;                // [x units] Bin range used.
  int bins = 0;
  // Fraction of the whole sample in each bin: sums to 1 minus the fraction outside [lo, hi].
  std::vector<double> man_fraction, auto_fraction;
  size_t man_n = 0, auto_n = 0;         // Sample sizes.
  size_t man_outside = 0, auto_outside = 0;  // Values below lo or above hi (not in any bar).
  double man_median = 0, auto_median = 0;    // [x units] Of the whole samples (0 when empty).
  double y_max = 0;                     // Fraction at the top of the y axis.
  // Plot area in image pixels (x right, y down): bin i spans columns
  // [plot_x + i * plot_w / bins, plot_x + (i + 1) * plot_w / bins), fraction 0 is row
  // plot_y + plot_h and y_max is row plot_y.
  int plot_x = 0, plot_y = 0, plot_w = 0, plot_h = 0;
  // Legend box in image pixels (drawn over the upper corner of the plot whose bars are lower).
  int legend_x = 0, legend_y = 0, legend_w = 0, legend_h = 0;

  // Image column of the left edge of bin i (i == bins gives the right edge of the last bin).
  int BinLeftPx(int i) const { return plot_x + static_cast<int>(int64_t(i) * plot_w / bins); }
  // Image row of a fraction f in [0, y_max].
  int FractionRowPx(double f) const;
};

// Colours of the figure (RGB), so tests and the HTML legend agree with the picture.
constexpr Rgb8 kManFill{31, 119, 180};     // Blue, drawn at kManFillAlpha over the background.
constexpr double kManFillAlpha = 0.45;
constexpr Rgb8 kAutoLine{230, 97, 1};      // Orange step outline.
constexpr Rgb8 kManMedian{16, 60, 120};    // Darker blue dashed line.
constexpr Rgb8 kAutoMedian{150, 55, 0};    // Darker orange dashed line.

// Draws one histogram figure. Throws Error naming the spec field when Check() fails.
RgbImage RenderHistogramFigure(const HistogramFigureSpec& spec, HistogramFigureInfo* info = nullptr);

// Renders and writes `png_path` (must end in ".png") atomically. Throws Error naming the file or
// the field on failure.
HistogramFigureInfo WriteHistogramFigure(const std::string& png_path, const HistogramFigureSpec& spec);

struct HistogramGridOptions {
  int columns = 2;      // Cells per row (Fig. 6: 2x2 for DoN, DoNG, kmin, kmax), 1..8.
  std::string title;    // Optional line above the grid (empty: none).

  bool Check(std::string* why = nullptr) const;
};

// Several figures in one image, row-major, `columns` per row; every spec must have the same
// width_px and height_px (the cell size). The info of cell k has its plot rectangle in the grid
// image's pixels. Throws Error naming "specs[k].field" on a bad spec.
RgbImage RenderHistogramGrid(const std::vector<HistogramFigureSpec>& specs,
                             const HistogramGridOptions& options = {},
                             std::vector<HistogramFigureInfo>* infos = nullptr);
std::vector<HistogramFigureInfo> WriteHistogramGrid(const std::string& png_path,
                                                    const std::vector<HistogramFigureSpec>& specs,
                                                    const HistogramGridOptions& options = {});

// Writes an RgbImage as an 8-bit PNG atomically with fixed encoder settings (same pixels, same
// bytes). Shared by the scene writer.
void WriteFigurePng(const std::string& png_path, const RgbImage& image);

}  // namespace trailpatch
