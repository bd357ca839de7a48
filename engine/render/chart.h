// The paper's chart figures, off-screen: metric evolution over the steps with a
// CI95 band per planner (Fig. 8's companion curves), and box plots per planner of
// RMSE at 100% or of the accumulated reward (Figs. 8, 9, 11). Same context, fonts
// and PNG path as the map frames.
#pragma once

#include <string>
#include <vector>

#include "render/image.h"
#include "render/offscreen_context.h"

namespace lakewatch {

struct ChartSeries {
  std::string label;
  std::vector<double> mean;  // per step
  std::vector<double> ci95;  // half-width of the band, per step (may be empty)
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  std::vector<double> x;  // the x value of each index, increasing; empty: 0, 1, 2, ...
};

struct BoxGroup {
  std::string label;
  std::vector<double> values;
};

struct BoxChart {
  std::string title, y_label;
  std::vector<BoxGroup> groups;
};

// Quartiles by linear interpolation (numpy's default), whiskers at the furthest values
// within 1.5 IQR of the box (matplotlib's default).
struct BoxStats {
  double q1 = 0, median = 0, q3 = 0, low = 0, high = 0;
};
BoxStats ComputeBoxStats(std::vector<double> values);

// The colour of series or group i (a fixed, distinguishable palette).
Rgb SeriesColour(int i);

Result<Image> RenderLineChart(OffscreenContext& context, const LineChart& chart, int width,
                              int height);
Result<Image> RenderBoxChart(OffscreenContext& context, const BoxChart& chart, int width,
                             int height);

}  // namespace lakewatch
