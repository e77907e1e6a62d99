#include "trailpatch/report/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "trailpatch/codec/png_codec.h"
#include "trailpatch/stats/statistics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

// The canvas is drawn with channels in R, G, B order (never handed to cv::imwrite, so OpenCV's
// BGR convention does not matter here).
cv::Scalar Colour(const Rgb8& c) { return cv::Scalar(c.r, c.g, c.b); }
const cv::Scalar kBackground(255, 255, 255);
const cv::Scalar kInk(35, 35, 35);          // Text and axes.
const cv::Scalar kGridLine(225, 225, 225);  // Horizontal grid at the y ticks.
const cv::Scalar kLegendBorder(170, 170, 170);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Percentile p in [0, 100] of a sorted, non-empty sample, interpolating between order statistics.
double Percentile(const std::vector<double>& sorted, double p) {
  const double pos = p / 100.0 * double(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double t = pos - double(i);
  return sorted[i] + t * (sorted[i + 1] - sorted[i]);
}

// A 1-2-5 step giving about `target` intervals over `range` (> 0).
double NiceStep(double range, double target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double m = norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10;
  return m * mag;
}

// Tick label with as many decimals as the step needs ("0.05", "10", "-2.5"); never "-0".
std::string TickLabel(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(v) < step * 1e-6) v = 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// "4.17", "-0.873", "82052": three significant digits at least, for legend medians.
std::string ShortNumber(double v) {
  char buf[64];
  const double a = std::abs(v);
  if (a != 0 && (a >= 1e5 || a < 1e-3)) {
    std::snprintf(buf, sizeof buf, "%.2e", v);
  } else {
    const int decimals = a >= 100 ? 1 : a >= 10 ? 2 : a >= 1 ? 2 : 3;
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  }
  return buf;
}

int TextWidth(const std::string& s, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &baseline).width;
}
int TextHeight(double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize("0Xg", kFont, scale, thickness, &baseline).height;
}

void Text(cv::Mat& img, const std::string& s, cv::Point bottom_left, double scale, int thickness,
          const cv::Scalar& colour = kInk) {
  cv::putText(img, s, bottom_left, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Text rotated 90 degrees counter-clockwise (the y-axis label), centred at `centre`. Drawn into a
// white patch and merged with min() so it shows as dark ink over whatever is beneath.
void VerticalText(cv::Mat& img, const std::string& s, cv::Point centre, double scale, int thickness) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, thickness, &baseline);
  cv::Mat patch(size.height + baseline + 4, size.width + 4, img.type(), kBackground);
  Text(patch, s, cv::Point(2, size.height + 2), scale, thickness);
  cv::Mat rotated;
  cv::rotate(patch, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect r(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols, rotated.rows);
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.empty()) return;
  cv::Mat dst = img(r);
  cv::min(dst, rotated(cv::Rect(r.x - (centre.x - rotated.cols / 2),
                                r.y - (centre.y - rotated.rows / 2), r.width, r.height)),
          dst);
}

// A vertical dashed line from y0 (top) to y1 (bottom); `phase` shifts the dashes so two
// coincident medians stay distinguishable.
void DashedVertical(cv::Mat& img, int x, int y0, int y1, const cv::Scalar& colour, int thickness,
                    int dash, int gap, int phase) {
  for (int y = y0 + phase; y < y1; y += dash + gap) {
    const int ya = std::max(y, y0), yb = std::min(y + dash, y1);
    if (yb > ya) cv::line(img, cv::Point(x, ya), cv::Point(x, yb), colour, thickness, cv::LINE_8);
  }
}

// Per-bin fraction of the whole sample (not of the in-range part: values outside the range are
// counted in the legend instead of being silently renormalised away).
std::vector<double> Fractions(const Histogram& h, size_t n) {
  std::vector<double> f(h.counts.size(), 0.0);
  if (n == 0) return f;
  for (size_t i = 0; i < f.size(); ++i) f[i] = double(h.counts[i]) / double(n);
  return f;
}

bool CheckSample(const std::vector<double>& v, const char* name, std::string* why) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      if (why)
        *why = std::string(name) + "[" + std::to_string(i) + "]: value is not finite (" +
               FormatDouble(v[i]) + "); drop NaN/inf before plotting";
      return false;
    }
  }
  return true;
}

// Bin range of the figure (see HistogramFigureSpec::auto_range).
void ChooseRange(const HistogramFigureSpec& spec, double* lo, double* hi) {
  if (!spec.auto_range) {
    *lo = spec.range_lo;
    *hi = spec.range_hi;
    return;
  }
  bool any = false;
  for (const std::vector<double>* s : {&spec.man, &spec.automatic}) {
    if (s->empty()) continue;
    std::vector<double> sorted = *s;
    std::sort(sorted.begin(), sorted.end());
    const double a = Percentile(sorted, spec.percentile_lo);
    const double b = Percentile(sorted, spec.percentile_hi);
    *lo = any ? std::min(*lo, a) : a;
    *hi = any ? std::max(*hi, b) : b;
    any = true;
  }
  if (!any) {
    *lo = 0.0;
    *hi = 1.0;
  } else if (!(*hi - *lo > 1e-12 * std::max(1.0, std::abs(*lo)))) {
    *lo -= 0.5;
    *hi += 0.5;
  }
}

// Draws one figure into `img` (the whole canvas or one grid cell). Pixel coordinates in `info`
// are relative to `img`.
void DrawHistogram(cv::Mat& img, const HistogramFigureSpec& spec, HistogramFigureInfo* info) {
  const int W = img.cols, H = img.rows;
  const double s = std::clamp(std::min(W / 800.0, H / 500.0), 0.6, 3.0);  // Font/margin scale.
  const double tick_scale = 0.5 * s, label_scale = 0.55 * s, title_scale = 0.75 * s;
  const int thin = std::max(1, int(std::lround(s))), bold = std::max(2, int(std::lround(2 * s)));
  img.setTo(kBackground);

  HistogramFigureInfo& fi = *info;
  fi = HistogramFigureInfo();
  ChooseRange(spec, &fi.lo, &fi.hi);
  fi.bins = spec.bins;
  const Histogram hm = MakeHistogram(spec.man, fi.lo, fi.hi, size_t(spec.bins));
  const Histogram ha = MakeHistogram(spec.automatic, fi.lo, fi.hi, size_t(spec.bins));
  fi.man_n = spec.man.size();
  fi.auto_n = spec.automatic.size();
  fi.man_outside = hm.below + hm.above;
  fi.auto_outside = ha.below + ha.above;
  fi.man_fraction = Fractions(hm, fi.man_n);
  fi.auto_fraction = Fractions(ha, fi.auto_n);
  fi.man_median = Median(spec.man);
  fi.auto_median = Median(spec.automatic);

  double max_f = 0;
  for (double f : fi.man_fraction) max_f = std::max(max_f, f);
  for (double f : fi.auto_fraction) max_f = std::max(max_f, f);
  if (max_f <= 0) max_f = 1.0;

  // Legend content: sample, n, median and what lies outside the range.
  auto entry = [](const std::string& label, size_t n, double median, size_t outside) {
    std::string t = label + ": n=" + std::to_string(n);
    if (n > 0) t += ", med " + ShortNumber(median);
    if (outside > 0) t += ", " + std::to_string(outside) + " outside";
    return t;
  };
  const std::string lines[3] = {entry(spec.man_label, fi.man_n, fi.man_median, fi.man_outside),
                                entry(spec.auto_label, fi.auto_n, fi.auto_median, fi.auto_outside),
                                "median (dashed)"};
  const int th = TextHeight(tick_scale, thin);
  const int icon = int(std::lround(22 * s)), pad = int(std::lround(8 * s));
  const int row_h = std::max(icon, th) + int(std::lround(8 * s));
  int text_w = 0;
  for (const std::string& l : lines) text_w = std::max(text_w, TextWidth(l, tick_scale, thin));
  const int box_h = pad + 3 * row_h;
  int box_w = 0, bx = 0;

  // Layout: title on top, y tick labels and the rotated axis label on the left, x tick labels
  // and the x-axis label below; the legend in the upper corner whose bars are lower. The y axis
  // gets 10% headroom over the tallest bar, and more when a bar would reach into the legend
  // (a few passes: the left margin depends on the y tick labels).
  double y_need = max_f * 1.1, y_step = 0;
  for (int pass = 0; pass < 4; ++pass) {
    y_step = NiceStep(y_need, 5);
    fi.y_max = std::ceil(y_need / y_step - 1e-9) * y_step;
    int y_label_w = 0;
    for (double v = 0; v <= fi.y_max + y_step * 1e-6; v += y_step)
      y_label_w = std::max(y_label_w, TextWidth(TickLabel(v, y_step), tick_scale, thin));
    const int left = int(std::lround(14 * s)) + TextHeight(label_scale, thin) + y_label_w +
                     int(std::lround(10 * s));
    const int right = int(std::lround(22 * s));
    const int top = int(std::lround(18 * s)) + TextHeight(title_scale, bold) + int(std::lround(16 * s));
    const int bottom = int(std::lround(14 * s)) + th + int(std::lround(14 * s)) +
                       TextHeight(label_scale, thin) + int(std::lround(12 * s));
    fi.plot_x = left;
    fi.plot_y = top;
    fi.plot_w = std::max(10, W - left - right);
    fi.plot_h = std::max(10, H - top - bottom);
    box_w = std::max(1, std::min(fi.plot_w - 2 * pad, pad + icon + pad + text_w + pad));
    auto covered_height = [&](int x) {  // Tallest bar under a legend placed at column x.
      double m = 0;
      for (int i = 0; i < fi.bins; ++i) {
        if (fi.BinLeftPx(i + 1) <= x || fi.BinLeftPx(i) >= x + box_w) continue;
        m = std::max({m, fi.man_fraction[i], fi.auto_fraction[i]});
      }
      return m;
    };
    const int right_x = fi.plot_x + fi.plot_w - pad - box_w, left_x = fi.plot_x + pad;
    const double covered_l = covered_height(left_x), covered_r = covered_height(right_x);
    bx = covered_l < covered_r ? left_x : right_x;
    const double covered = std::min(covered_l, covered_r);
    const double free_rows = fi.plot_h - (pad + box_h + pad);
    if (free_rows < 0.25 * fi.plot_h) break;  // A tiny plot: let the legend overlap.
    const double needed = covered * fi.plot_h / free_rows;
    if (needed <= fi.y_max * (1 + 1e-9)) break;
    y_need = needed;
  }
  const int x0 = fi.plot_x, y0 = fi.plot_y, x1 = fi.plot_x + fi.plot_w, y1 = fi.plot_y + fi.plot_h;
  auto x_of = [&](double v) {
    return x0 + int(std::lround((v - fi.lo) / (fi.hi - fi.lo) * fi.plot_w));
  };

  // Title and axis labels.
  const std::string title = spec.title.empty() ? std::string("histogram") : spec.title;
  Text(img, title, cv::Point((W - TextWidth(title, title_scale, bold)) / 2,
                             int(std::lround(18 * s)) + TextHeight(title_scale, bold)),
       title_scale, bold);
  const std::string x_label = spec.unit.empty() ? title : title + " [" + spec.unit + "]";
  Text(img, x_label, cv::Point(x0 + (fi.plot_w - TextWidth(x_label, label_scale, thin)) / 2,
                               H - int(std::lround(12 * s))),
       label_scale, thin);
  VerticalText(img, "fraction of sample per bin",
               cv::Point(int(std::lround(8 * s)) + TextHeight(label_scale, thin) / 2, (y0 + y1) / 2),
               label_scale, thin);

  // Y grid and ticks.
  for (double v = 0; v <= fi.y_max + y_step * 1e-6; v += y_step) {
    const int y = fi.FractionRowPx(v);
    if (v > 0) cv::line(img, cv::Point(x0 + 1, y), cv::Point(x1, y), kGridLine, 1, cv::LINE_8);
    cv::line(img, cv::Point(x0 - int(5 * s), y), cv::Point(x0, y), kInk, thin, cv::LINE_8);
    const std::string l = TickLabel(v, y_step);
    Text(img, l, cv::Point(x0 - int(8 * s) - TextWidth(l, tick_scale, thin), y + th / 2),
         tick_scale, thin);
  }

  // X ticks: a 1-2-5 step whose labels do not collide.
  double x_step = NiceStep(fi.hi - fi.lo, 8);
  for (int guard = 0; guard < 8; ++guard) {
    int widest = 0;
    for (double v = std::ceil(fi.lo / x_step - 1e-9) * x_step; v <= fi.hi + x_step * 1e-9; v += x_step)
      widest = std::max(widest, TextWidth(TickLabel(v, x_step), tick_scale, thin));
    const double spacing_px = x_step / (fi.hi - fi.lo) * fi.plot_w;
    if (spacing_px >= widest + 12 * s) break;
    x_step = NiceStep(fi.hi - fi.lo, (fi.hi - fi.lo) / x_step / 2.0);
  }
  for (double v = std::ceil(fi.lo / x_step - 1e-9) * x_step; v <= fi.hi + x_step * 1e-9; v += x_step) {
    const int x = x_of(v);
    cv::line(img, cv::Point(x, y1), cv::Point(x, y1 + int(5 * s)), kInk, thin, cv::LINE_8);
    const std::string l = TickLabel(v, x_step);
    Text(img, l, cv::Point(x - TextWidth(l, tick_scale, thin) / 2, y1 + int(std::lround(14 * s)) + th),
         tick_scale, thin);
  }

  // Man: translucent filled bars (alpha-blended over the background and the grid) with a crisp
  // outline, one pixel column of gap between bars.
  for (int i = 0; i < fi.bins; ++i) {
    const double f = fi.man_fraction[i];
    if (f <= 0) continue;
    const int bx0 = fi.BinLeftPx(i), bx1 = fi.BinLeftPx(i + 1) - 1;
    const int by = std::min(fi.FractionRowPx(f), y1 - 1);
    if (bx1 <= bx0) continue;
    cv::Rect r(bx0, by, bx1 - bx0, y1 - by);
    cv::Mat roi = img(r);
    cv::addWeighted(roi, 1.0 - kManFillAlpha, cv::Mat(roi.size(), roi.type(), Colour(kManFill)),
                    kManFillAlpha, 0.0, roi);
    cv::rectangle(img, r, Colour(kManFill), 1, cv::LINE_8);
  }

  // Auto: a step outline over the same bins (tops of non-empty bins, verticals where the height
  // changes), so it stays readable over the man bars.
  for (int i = 0; i <= fi.bins; ++i) {
    const double f_prev = i > 0 ? fi.auto_fraction[i - 1] : 0.0;
    const double f_here = i < fi.bins ? fi.auto_fraction[i] : 0.0;
    const int x = std::min(fi.BinLeftPx(i), x1 - 1);
    if (f_prev != f_here)
      cv::line(img, cv::Point(x, fi.FractionRowPx(f_prev)), cv::Point(x, fi.FractionRowPx(f_here)),
               Colour(kAutoLine), bold, cv::LINE_8);
    if (i < fi.bins && f_here > 0)
      cv::line(img, cv::Point(x, fi.FractionRowPx(f_here)),
               cv::Point(std::min(fi.BinLeftPx(i + 1), x1 - 1), fi.FractionRowPx(f_here)),
               Colour(kAutoLine), bold, cv::LINE_8);
  }

  // Medians of the whole samples as dashed verticals (when inside the drawn range).
  const int dash = int(std::lround(9 * s)), gap = int(std::lround(6 * s));
  if (fi.man_n > 0 && fi.man_median >= fi.lo && fi.man_median <= fi.hi)
    DashedVertical(img, std::min(x_of(fi.man_median), x1 - 1), y0, y1, Colour(kManMedian), bold,
                   dash, gap, 0);
  if (fi.auto_n > 0 && fi.auto_median >= fi.lo && fi.auto_median <= fi.hi)
    DashedVertical(img, std::min(x_of(fi.auto_median), x1 - 1), y0, y1, Colour(kAutoMedian), bold,
                   dash, gap, (dash + gap) / 2);

  // Axes last, over the bars' feet.
  cv::line(img, cv::Point(x0, y1), cv::Point(x1, y1), kInk, thin, cv::LINE_8);
  cv::line(img, cv::Point(x0, y0), cv::Point(x0, y1), kInk, thin, cv::LINE_8);

  // Legend (content and place chosen with the layout above).
  const int by = y0 + pad;
  {
    cv::Rect r(bx, by, box_w, box_h);
    r &= cv::Rect(0, 0, W, H);
    fi.legend_x = r.x;
    fi.legend_y = r.y;
    fi.legend_w = r.width;
    fi.legend_h = r.height;
    cv::Mat roi = img(r);
    // Mostly opaque so bars behind stay faintly visible but never hide the text.
    cv::addWeighted(roi, 0.12, cv::Mat(roi.size(), roi.type(), kBackground), 0.88, 0.0, roi);
    cv::rectangle(img, r, kLegendBorder, 1, cv::LINE_8);
  }
  for (int k = 0; k < 3; ++k) {
    const int ry = by + pad + k * row_h;
    const cv::Rect ir(bx + pad, ry, icon, std::min(icon, row_h - 4));
    if (k == 0) {
      cv::Mat roi = img(ir);
      cv::addWeighted(roi, 1.0 - kManFillAlpha, cv::Mat(roi.size(), roi.type(), Colour(kManFill)),
                      kManFillAlpha, 0.0, roi);
      cv::rectangle(img, ir, Colour(kManFill), 1, cv::LINE_8);
    } else if (k == 1) {
      cv::rectangle(img, ir, Colour(kAutoLine), bold, cv::LINE_8);
    } else {
      DashedVertical(img, ir.x + ir.width / 3, ir.y, ir.y + ir.height, Colour(kManMedian), bold,
                     std::max(3, ir.height / 4), std::max(2, ir.height / 6), 0);
      DashedVertical(img, ir.x + 2 * ir.width / 3, ir.y, ir.y + ir.height, Colour(kAutoMedian), bold,
                     std::max(3, ir.height / 4), std::max(2, ir.height / 6), 0);
    }
    Text(img, lines[k], cv::Point(ir.x + icon + pad, ry + ir.height / 2 + th / 2), tick_scale, thin);
  }
}

RgbImage ToRgbImage(const cv::Mat& m) {
  RgbImage out(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v)
    std::memcpy(&out(0, v), m.ptr<uint8_t>(v), size_t(m.cols) * 3);
  return out;
}

void CheckOrThrow(const HistogramFigureSpec& spec, const std::string& where) {
  std::string why;
  if (!spec.Check(&why)) ThrowError(where, 0, "", "histogram figure '" + spec.title + "': " + why);
}

}  // namespace

static_assert(sizeof(Rgb8) == 3, "RgbImage rows are copied as packed RGB bytes");

bool HistogramFigureSpec::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (bins < 1 || bins > 1000) return fail("bins: expected 1..1000, got " + std::to_string(bins));
  if (width_px < 320 || width_px > 4000)
    return fail("width_px: expected 320..4000, got " + std::to_string(width_px));
  if (height_px < 240 || height_px > 4000)
    return fail("height_px: expected 240..4000, got " + std::to_string(height_px));
  if (auto_range) {
    if (!(percentile_lo >= 0 && percentile_lo < percentile_hi && percentile_hi <= 100))
      return fail("percentile_lo/percentile_hi: expected 0 <= lo < hi <= 100, got " +
                  FormatDouble(percentile_lo) + ", " + FormatDouble(percentile_hi));
  } else if (!(std::isfinite(range_lo) && std::isfinite(range_hi) && range_lo < range_hi)) {
    return fail("range_lo/range_hi: expected finite lo < hi, got " + FormatDouble(range_lo) + ", " +
                FormatDouble(range_hi));
  }
  return CheckSample(man, "man", why) && CheckSample(automatic, "automatic", why);
}

int HistogramFigureInfo::FractionRowPx(double f) const {
  if (!(y_max > 0)) return plot_y + plot_h;
  return plot_y + plot_h - static_cast<int>(std::lround(std::clamp(f / y_max, 0.0, 1.0) * plot_h));
}

bool HistogramGridOptions::Check(std::string* why) const {
  if (columns < 1 || columns > 8) {
    if (why) *why = "columns: expected 1..8, got " + std::to_string(columns);
    return false;
  }
  return true;
}

RgbImage RenderHistogramFigure(const HistogramFigureSpec& spec, HistogramFigureInfo* info) {
  CheckOrThrow(spec, "");
  cv::Mat img(spec.height_px, spec.width_px, CV_8UC3, kBackground);
  HistogramFigureInfo local;
  DrawHistogram(img, spec, info ? info : &local);
  return ToRgbImage(img);
}

HistogramFigureInfo WriteHistogramFigure(const std::string& png_path, const HistogramFigureSpec& spec) {
  CheckOrThrow(spec, png_path);
  HistogramFigureInfo info;
  const RgbImage img = RenderHistogramFigure(spec, &info);
  WriteFigurePng(png_path, img);
  return info;
}

RgbImage RenderHistogramGrid(const std::vector<HistogramFigureSpec>& specs,
                             const HistogramGridOptions& options,
                             std::vector<HistogramFigureInfo>* infos) {
  std::string why;
  if (!options.Check(&why)) ThrowError("", 0, "histogram grid", why);
  if (specs.empty()) ThrowError("", 0, "histogram grid", "specs: expected at least one figure");
  for (size_t k = 0; k < specs.size(); ++k) {
    if (!specs[k].Check(&why)) ThrowError("", 0, "specs[" + std::to_string(k) + "]", why);
    if (specs[k].width_px != specs[0].width_px || specs[k].height_px != specs[0].height_px)
      ThrowError("", 0, "specs[" + std::to_string(k) + "]",
                 "width_px x height_px: expected the same cell size as specs[0] (" +
                     std::to_string(specs[0].width_px) + "x" + std::to_string(specs[0].height_px) +
                     "), got " + std::to_string(specs[k].width_px) + "x" +
                     std::to_string(specs[k].height_px));
  }
  const int cw = specs[0].width_px, ch = specs[0].height_px;
  const int cols = std::min<int>(options.columns, int(specs.size()));
  const int rows = int((specs.size() + cols - 1) / cols);
  const double s = std::clamp(std::min(cw / 800.0, ch / 500.0), 0.6, 3.0);
  const int title_h = options.title.empty() ? 0 : int(std::lround(48 * s));
  cv::Mat img(title_h + rows * ch, cols * cw, CV_8UC3, kBackground);
  if (!options.title.empty()) {
    const double scale = 0.85 * s;
    const int thick = std::max(2, int(std::lround(2 * s)));
    Text(img, options.title,
         cv::Point((img.cols - TextWidth(options.title, scale, thick)) / 2,
                   (title_h + TextHeight(scale, thick)) / 2),
         scale, thick);
  }
  if (infos) infos->assign(specs.size(), HistogramFigureInfo());
  for (size_t k = 0; k < specs.size(); ++k) {
    const int cx = int(k % cols) * cw, cy = title_h + int(k / cols) * ch;
    cv::Mat cell = img(cv::Rect(cx, cy, cw, ch));
    HistogramFigureInfo info;
    DrawHistogram(cell, specs[k], &info);
    info.plot_x += cx;
    info.plot_y += cy;
    info.legend_x += cx;
    info.legend_y += cy;
    if (infos) (*infos)[k] = info;
  }
  // Thin separators between cells.
  for (int c = 1; c < cols; ++c)
    cv::line(img, cv::Point(c * cw, title_h), cv::Point(c * cw, img.rows - 1), kGridLine, 1);
  for (int r = 1; r < rows; ++r)
    cv::line(img, cv::Point(0, title_h + r * ch), cv::Point(img.cols - 1, title_h + r * ch),
             kGridLine, 1);
  return ToRgbImage(img);
}

std::vector<HistogramFigureInfo> WriteHistogramGrid(const std::string& png_path,
                                                    const std::vector<HistogramFigureSpec>& specs,
                                                    const HistogramGridOptions& options) {
  std::vector<HistogramFigureInfo> infos;
  RgbImage img;
  try {
    img = RenderHistogramGrid(specs, options, &infos);
  } catch (const Error& e) {
    ThrowError(png_path, e.what());
  }
  WriteFigurePng(png_path, img);
  return infos;
}

void WriteFigurePng(const std::string& png_path, const RgbImage& image) {
  if (!EndsWith(png_path, ".png")) ThrowError(png_path, "figure path: expected a name ending in .png");
  if (image.empty()) ThrowError(png_path, "figure image is empty");
  // Fixed encoder settings: Up filter and zlib level 6 suit flat line art, and the bytes depend
  // only on the pixels.
  PngEncodeOptions options;
  options.filter = PngFilter::kUp;
  options.zlib_level = 6;
  WritePngRgb8(png_path, image, options);
}

}  // namespace trailpatch
