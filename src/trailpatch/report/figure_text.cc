#include "trailpatch/report/figure_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace trailpatch {
namespace report_internal {

double Percentile(const std::vector<double>& sorted, double p) {
  const double pos = p / 100.0 * double(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double t = pos - double(i);
  return sorted[i] + t * (sorted[i + 1] - sorted[i]);
}

double NiceStep(double range, double target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double m = norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10;
  return m * mag;
}

std::string TickLabel(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(v) < step * 1e-6) v = 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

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
          const cv::Scalar& colour) {
  cv::putText(img, s, bottom_left, kFont, scale, colour, thickness, cv::LINE_AA);
}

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

void DashedVertical(cv::Mat& img, int x, int y0, int y1, const cv::Scalar& colour, int thickness,
                    int dash, int gap, int phase) {
  for (int y = y0 + phase; y < y1; y += dash + gap) {
    const int ya = std::max(y, y0), yb = std::min(y + dash, y1);
    if (yb > ya) cv::line(img, cv::Point(x, ya), cv::Point(x, yb), colour, thickness, cv::LINE_8);
  }
}

}  // namespace report_internal
}  // namespace trailpatch
