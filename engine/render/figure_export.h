// A figure's other downloads beside its PNG: the same drawing as SVG (vector, for papers
// and slides) and the data it draws as CSV. No GL here: strings built from the same typed
// charts and map snapshots as the PNGs, laid out by the same areas (chart.h's PlotArea,
// map_renderer.h's LayoutFrame), so an SVG's shapes sit where the PNG's pixels do.
#pragma once

#include <string>

#include "core/status.h"
#include "render/chart.h"
#include "render/map_renderer.h"

namespace lakewatch {

Result<std::string> LineChartSvg(const LineChart& chart, int width, int height);
Result<std::string> BoxChartSvg(const BoxChart& chart, int width, int height);
// The map layer cell by cell (runs of one colour in a row merged into one rectangle), the
// trajectories, starts, current cells and waypoints, the colorbar and the legend.
Result<std::string> FrameSvg(const MapSnapshot& snapshot, const FrameText& text, int width,
                             int height);

// A header row of the x label and each series' label (and "<label> ci95" for a series
// with a band), then a row per point.
Result<std::string> LineChartCsv(const LineChart& chart);
// group,value: one row per value, the groups in order.
std::string BoxChartCsv(const BoxChart& chart);
// row,col,water,value: one row per cell, the value empty on land or for a water-only map.
std::string FrameCsv(const MapSnapshot& snapshot);

// Text for an SVG or a CSV field: SVG's five entities escaped; a CSV field quoted when it
// holds a comma, a quote or a line break.
std::string SvgText(const std::string& text);
std::string CsvField(const std::string& text);

}  // namespace lakewatch
