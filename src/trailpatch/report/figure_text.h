// Number formatting and text drawing of the report figures (internal to the report module).
// The canvas is drawn with channels in R, G, B order.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace trailpatch {
namespace report_internal {

const cv::Scalar kBackground(255, 255, 255);
const cv::Scalar kInk(35, 35, 35);  // Text and axes.
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Percentile p in [0, 100] of a sorted, non-empty sample, interpolating between order statistics.
double Percentile(const std::vector<double>& sorted, double p);

// A 1-2-5 step giving about `target` intervals over `range` (> 0).
double NiceStep(double range, double target);

// Tick label with as many decimals as the step needs ("0.05", "10", "-2.5"); never "-0".
std::string TickLabel(double v, double step);

// "4.17", "-0.873", "82052": three significant digits at least, for legend medians.
std::string ShortNumber(double v);

int TextWidth(const std::string& s, double scale, int thickness);
int TextHeight(double scale, int thickness);

void Text(cv::Mat& img, const std::string& s, cv::Point bottom_left, double scale, int thickness,
          const cv::Scalar& colour = kInk);

// Text rotated 90 degrees counter-clockwise (the y-axis label), centred at `centre`. Drawn into a
// white patch and merged with min() so it shows as dark ink over whatever is beneath.
void VerticalText(cv::Mat& img, const std::string& s, cv::Point centre, double scale, int thickness);

// A vertical dashed line from y0 (top) to y1 (bottom); `phase` shifts the dashes so two
// coincident medians stay distinguishable.
void DashedVertical(cv::Mat& img, int x, int y0, int y1, const cv::Scalar& colour, int thickness,
                    int dash, int gap, int phase);

}  // namespace report_internal
}  // namespace trailpatch
