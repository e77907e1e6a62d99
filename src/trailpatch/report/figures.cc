#include "trailpatch/report/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "trailpatch/codec/png_codec.h"
#include "trailpatch/report/figure_text.h"
#include "trailpatch/stats/statistics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

using report_internal::DashedVertical;
using report_internal::kBackground;
using report_internal::kInk;
using report_internal::NiceStep;
using report_internal::Percentile;
using report_internal::ShortNumber;
using report_internal::Text;
using report_internal::TextHeight;
using report_internal::TextWidth;
using report_internal::TickLabel;
using report_internal::VerticalText;

// The canvas is drawn with channels in R, G, B order (never handed to cv::imwrite, so OpenCV's
// BGR convention does not matter here).
cv::Scalar Colour(const Rgb8& c) { return cv::Scalar(c.r, c.g, c.b); }
const cv::Scalar kGridLine(225, 225, 225);  // Horizontal grid at the y ticks.
const cv::Scalar kLegendBorder(170, 170, 170);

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

// Sizes of one figure's text and marks, from its canvas size.
struct FigureStyle {
  explicit FigureStyle(int W, int H)
      : s(std::clamp(std::min(W / 800.0, H / 500.0), 0.6, 3.0)),
        tick_scale(0.5 * s),
        label_scale(0.55 * s),
        title_scale(0.75 * s),
        thin(std::max(1, int(std::lround(s)))),
        bold(std::max(2, int(std::lround(2 * s)))),
        th(TextHeight(tick_scale, thin)),
        icon(int(std::lround(22 * s))),
        pad(int(std::lround(8 * s))),
        row_h(std::max(icon, th) + int(std::lround(8 * s))) {}
  double s;  // Font/margin scale.
  double tick_scale, label_scale, title_scale;
  int thin, bold;
  int th;         // Tick text height.
  int icon, pad;  // Legend icon size and padding.
  int row_h;      // Legend row height.
};

// The histograms, fractions and medians of both samples (everything but the layout).
void FillSamples(const HistogramFigureSpec& spec, HistogramFigureInfo* fi) {
  ChooseRange(spec, &fi->lo, &fi->hi);
  fi->bins = spec.bins;
  const Histogram hm = MakeHistogram(spec.man, fi->lo, fi->hi, size_t(spec.bins));
  const Histogram ha = MakeHistogram(spec.automatic, fi->lo, fi->hi, size_t(spec.bins));
  fi->man_n = spec.man.size();
  fi->auto_n = spec.automatic.size();
  fi->man_outside = hm.below + hm.above;
  fi->auto_outside = ha.below + ha.above;
  fi->man_fraction = Fractions(hm, fi->man_n);
  fi->auto_fraction = Fractions(ha, fi->auto_n);
  fi->man_median = Median(spec.man);
  fi->auto_median = Median(spec.automatic);
}

// Where the legend box goes (its size and left column); the row is the plot's top + pad.
struct LegendBox {
  int w = 0, h = 0, x = 0;
};

// Layout: title on top, y tick labels and the rotated axis label on the left, x tick labels
// and the x-axis label below; the legend in the upper corner whose bars are lower. The y axis
// gets 10% headroom over the tallest bar, and more when a bar would reach into the legend
// (a few passes: the left margin depends on the y tick labels). Sets fi's plot box and y_max;
// returns the y tick step.
double LayOut(const FigureStyle& st, int W, int H, int legend_text_w, HistogramFigureInfo* info, LegendBox* box) {
  HistogramFigureInfo& fi = *info;
  const double s = st.s;
  const int pad = st.pad;
  double max_f = 0;
  for (double f : fi.man_fraction) max_f = std::max(max_f, f);
  for (double f : fi.auto_fraction) max_f = std::max(max_f, f);
  if (max_f <= 0) max_f = 1.0;
  box->h = pad + 3 * st.row_h;
  double y_need = max_f * 1.1, y_step = 0;
  for (int pass = 0; pass < 4; ++pass) {
    y_step = NiceStep(y_need, 5);
    fi.y_max = std::ceil(y_need / y_step - 1e-9) * y_step;
    int y_label_w = 0;
    for (double v = 0; v <= fi.y_max + y_step * 1e-6; v += y_step)
      y_label_w = std::max(y_label_w, TextWidth(TickLabel(v, y_step), st.tick_scale, st.thin));
    const int left = int(std::lround(14 * s)) + TextHeight(st.label_scale, st.thin) + y_label_w +
                     int(std::lround(10 * s));
    const int right = int(std::lround(22 * s));
    const int top = int(std::lround(18 * s)) + TextHeight(st.title_scale, st.bold) + int(std::lround(16 * s));
    const int bottom = int(std::lround(14 * s)) + st.th + int(std::lround(14 * s)) +
                       TextHeight(st.label_scale, st.thin) + int(std::lround(12 * s));
    fi.plot_x = left;
    fi.plot_y = top;
    fi.plot_w = std::max(10, W - left - right);
    fi.plot_h = std::max(10, H - top - bottom);
    box->w = std::max(1, std::min(fi.plot_w - 2 * pad, pad + st.icon + pad + legend_text_w + pad));
    auto covered_height = [&](int x) {  // Tallest bar under a legend placed at column x.
      double m = 0;
      for (int i = 0; i < fi.bins; ++i) {
        if (fi.BinLeftPx(i + 1) <= x || fi.BinLeftPx(i) >= x + box->w) continue;
        m = std::max({m, fi.man_fraction[i], fi.auto_fraction[i]});
      }
      return m;
    };
    const int right_x = fi.plot_x + fi.plot_w - pad - box->w, left_x = fi.plot_x + pad;
    const double covered_l = covered_height(left_x), covered_r = covered_height(right_x);
    box->x = covered_l < covered_r ? left_x : right_x;
    const double covered = std::min(covered_l, covered_r);
    const double free_rows = fi.plot_h - (pad + box->h + pad);
    if (free_rows < 0.25 * fi.plot_h) break;  // A tiny plot: let the legend overlap.
    const double needed = covered * fi.plot_h / free_rows;
    if (needed <= fi.y_max * (1 + 1e-9)) break;
    y_need = needed;
  }
  return y_step;
}

// Column of value v on the x axis.
int XOf(const HistogramFigureInfo& fi, double v) {
  return fi.plot_x + int(std::lround((v - fi.lo) / (fi.hi - fi.lo) * fi.plot_w));
}

// Title, axis labels, the y grid with its ticks and the x ticks (a 1-2-5 step whose labels do
// not collide).
void DrawFrame(cv::Mat& img, const HistogramFigureSpec& spec, const HistogramFigureInfo& fi, const FigureStyle& st,
               double y_step) {
  const int W = img.cols, H = img.rows;
  const double s = st.s;
  const int thin = st.thin, th = st.th;
  const int x0 = fi.plot_x, y0 = fi.plot_y, x1 = fi.plot_x + fi.plot_w, y1 = fi.plot_y + fi.plot_h;
  const std::string title = spec.title.empty() ? std::string("histogram") : spec.title;
  Text(img, title, cv::Point((W - TextWidth(title, st.title_scale, st.bold)) / 2,
                             int(std::lround(18 * s)) + TextHeight(st.title_scale, st.bold)),
       st.title_scale, st.bold);
  const std::string x_label = spec.unit.empty() ? title : title + " [" + spec.unit + "]";
  Text(img, x_label, cv::Point(x0 + (fi.plot_w - TextWidth(x_label, st.label_scale, thin)) / 2,
                               H - int(std::lround(12 * s))),
       st.label_scale, thin);
  VerticalText(img, "fraction of sample per bin",
               cv::Point(int(std::lround(8 * s)) + TextHeight(st.label_scale, thin) / 2, (y0 + y1) / 2),
               st.label_scale, thin);

  for (double v = 0; v <= fi.y_max + y_step * 1e-6; v += y_step) {
    const int y = fi.FractionRowPx(v);
    if (v > 0) cv::line(img, cv::Point(x0 + 1, y), cv::Point(x1, y), kGridLine, 1, cv::LINE_8);
    cv::line(img, cv::Point(x0 - int(5 * s), y), cv::Point(x0, y), kInk, thin, cv::LINE_8);
    const std::string l = TickLabel(v, y_step);
    Text(img, l, cv::Point(x0 - int(8 * s) - TextWidth(l, st.tick_scale, thin), y + th / 2),
         st.tick_scale, thin);
  }

  double x_step = NiceStep(fi.hi - fi.lo, 8);
  for (int guard = 0; guard < 8; ++guard) {
    int widest = 0;
    for (double v = std::ceil(fi.lo / x_step - 1e-9) * x_step; v <= fi.hi + x_step * 1e-9; v += x_step)
      widest = std::max(widest, TextWidth(TickLabel(v, x_step), st.tick_scale, thin));
    const double spacing_px = x_step / (fi.hi - fi.lo) * fi.plot_w;
    if (spacing_px >= widest + 12 * s) break;
    x_step = NiceStep(fi.hi - fi.lo, (fi.hi - fi.lo) / x_step / 2.0);
  }
  for (double v = std::ceil(fi.lo / x_step - 1e-9) * x_step; v <= fi.hi + x_step * 1e-9; v += x_step) {
    const int x = XOf(fi, v);
    cv::line(img, cv::Point(x, y1), cv::Point(x, y1 + int(5 * s)), kInk, thin, cv::LINE_8);
    const std::string l = TickLabel(v, x_step);
    Text(img, l, cv::Point(x - TextWidth(l, st.tick_scale, thin) / 2, y1 + int(std::lround(14 * s)) + th),
         st.tick_scale, thin);
  }
}

// A translucent man-coloured fill (alpha-blended over what is beneath) with a crisp outline.
void ManFill(cv::Mat& img, const cv::Rect& r) {
  cv::Mat roi = img(r);
  cv::addWeighted(roi, 1.0 - kManFillAlpha, cv::Mat(roi.size(), roi.type(), Colour(kManFill)),
                  kManFillAlpha, 0.0, roi);
  cv::rectangle(img, r, Colour(kManFill), 1, cv::LINE_8);
}

// Man: filled bars, one pixel column of gap between them. Auto: a step outline over the same
// bins (tops of non-empty bins, verticals where the height changes), so it stays readable over
// the man bars. Then the medians of the whole samples as dashed verticals (when inside the
// drawn range) and the axes last, over the bars' feet.
void DrawBars(cv::Mat& img, const HistogramFigureInfo& fi, const FigureStyle& st) {
  const int bold = st.bold;
  const int x0 = fi.plot_x, y0 = fi.plot_y, x1 = fi.plot_x + fi.plot_w, y1 = fi.plot_y + fi.plot_h;
  for (int i = 0; i < fi.bins; ++i) {
    const double f = fi.man_fraction[i];
    if (f <= 0) continue;
    const int bx0 = fi.BinLeftPx(i), bx1 = fi.BinLeftPx(i + 1) - 1;
    const int by = std::min(fi.FractionRowPx(f), y1 - 1);
    if (bx1 <= bx0) continue;
    ManFill(img, cv::Rect(bx0, by, bx1 - bx0, y1 - by));
  }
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
  const int dash = int(std::lround(9 * st.s)), gap = int(std::lround(6 * st.s));
  if (fi.man_n > 0 && fi.man_median >= fi.lo && fi.man_median <= fi.hi)
    DashedVertical(img, std::min(XOf(fi, fi.man_median), x1 - 1), y0, y1, Colour(kManMedian), bold,
                   dash, gap, 0);
  if (fi.auto_n > 0 && fi.auto_median >= fi.lo && fi.auto_median <= fi.hi)
    DashedVertical(img, std::min(XOf(fi, fi.auto_median), x1 - 1), y0, y1, Colour(kAutoMedian), bold,
                   dash, gap, (dash + gap) / 2);
  cv::line(img, cv::Point(x0, y1), cv::Point(x1, y1), kInk, st.thin, cv::LINE_8);
  cv::line(img, cv::Point(x0, y0), cv::Point(x0, y1), kInk, st.thin, cv::LINE_8);
}

// The legend (content and place chosen with the layout): a box mostly opaque, so bars behind
// stay faintly visible but never hide the text, and one row per line with its icon.
void DrawLegendBox(cv::Mat& img, const std::string (&lines)[3], const LegendBox& box, const FigureStyle& st,
                   HistogramFigureInfo* fi) {
  const int pad = st.pad, icon = st.icon, row_h = st.row_h, bold = st.bold;
  const int bx = box.x, by = fi->plot_y + pad;
  {
    cv::Rect r(bx, by, box.w, box.h);
    r &= cv::Rect(0, 0, img.cols, img.rows);
    fi->legend_x = r.x;
    fi->legend_y = r.y;
    fi->legend_w = r.width;
    fi->legend_h = r.height;
    cv::Mat roi = img(r);
    cv::addWeighted(roi, 0.12, cv::Mat(roi.size(), roi.type(), kBackground), 0.88, 0.0, roi);
    cv::rectangle(img, r, kLegendBorder, 1, cv::LINE_8);
  }
  for (int k = 0; k < 3; ++k) {
    const int ry = by + pad + k * row_h;
    const cv::Rect ir(bx + pad, ry, icon, std::min(icon, row_h - 4));
    if (k == 0) {
      ManFill(img, ir);
    } else if (k == 1) {
      cv::rectangle(img, ir, Colour(kAutoLine), bold, cv::LINE_8);
    } else {
      DashedVertical(img, ir.x + ir.width / 3, ir.y, ir.y + ir.height, Colour(kManMedian), bold,
                     std::max(3, ir.height / 4), std::max(2, ir.height / 6), 0);
      DashedVertical(img, ir.x + 2 * ir.width / 3, ir.y, ir.y + ir.height, Colour(kAutoMedian), bold,
                     std::max(3, ir.height / 4), std::max(2, ir.height / 6), 0);
    }
    Text(img, lines[k], cv::Point(ir.x + icon + pad, ry + ir.height / 2 + st.th / 2), st.tick_scale, st.thin);
  }
}

// Draws one figure into `img` (the whole canvas or one grid cell). Pixel coordinates in `info`
// are relative to `img`.
void DrawHistogram(cv::Mat& img, const HistogramFigureSpec& spec, HistogramFigureInfo* info) {
  const FigureStyle st(img.cols, img.rows);
  img.setTo(kBackground);
  HistogramFigureInfo& fi = *info;
  fi = HistogramFigureInfo();
  FillSamples(spec, &fi);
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
  int text_w = 0;
  for (const std::string& l : lines) text_w = std::max(text_w, TextWidth(l, st.tick_scale, st.thin));
  LegendBox box;
  const double y_step = LayOut(st, img.cols, img.rows, text_w, &fi, &box);
  DrawFrame(img, spec, fi, st, y_step);
  DrawBars(img, fi, st);
  DrawLegendBox(img, lines, box, st, &fi);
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
