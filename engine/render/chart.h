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
// Text, axes and whiskers; the grid lines behind the plot.
inline constexpr Rgb kChartInk{30, 30, 30};
inline constexpr Rgb kChartGrid{225, 225, 225};

// Where a chart's plot goes and how values map to pixels (y down), shared by the PNG and
// the SVG of a chart: margins in text sizes, the y range padded by 5% either side.
struct ChartArea {
  double left = 0, top = 0, right = 1, bottom = 1;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  double X(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double Y(double y) const { return bottom - (y - y_min) / (y_max - y_min) * (bottom - top); }
};
ChartArea PlotArea(int width, int height, int text_size, double x_min, double x_max, double y_min,
                   double y_max);
// Text scales with the chart, within readable bounds.
int ChartTextSize(int width, int height);
// A tick's label: 3 significant digits below 1, 2 up to 100, whole numbers above.
std::string TickText(double v);
// The extent of a line chart's data: its steps, its y range with the bands, the x of step t.
struct LineChartExtent {
  size_t steps = 0;
  double lo = 0, hi = 0;
};
Result<LineChartExtent> MeasureLineChart(const LineChart& chart);
double XOf(const LineChart& chart, size_t t);

Result<Image> RenderLineChart(OffscreenContext& context, const LineChart& chart, int width,
                              int height);
Result<Image> RenderBoxChart(OffscreenContext& context, const BoxChart& chart, int width,
                             int height);

}  // namespace lakewatch
