#include "render/chart.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>

#include "render/colormap.h"
#include "render/drawing.h"

namespace lakewatch {

namespace {

void Line(double x0, double y0, double x1, double y1) {
  glBegin(GL_LINES);
  glVertex2d(x0, y0);
  glVertex2d(x1, y1);
  glEnd();
}

ChartArea DrawAxes(const Font& f, int size, int width, int height, const std::string& title,
                   const std::string& x_label, const std::string& y_label, double x_min,
                   double x_max, double y_min, double y_max, bool x_ticks) {
  const ChartArea a = PlotArea(width, height, size, x_min, x_max, y_min, y_max);
  f.Draw(title, std::max(4.0, (width - f.Width(title)) / 2.0), size * 0.5 + f.ascent(), kChartInk);
  for (int k = 0; k <= 4; ++k) {
    const double v = a.y_min + (a.y_max - a.y_min) * k / 4, y = a.Y(v);
    SetColour(kChartGrid);
    Line(a.left, y, a.right, y);
    SetColour(kChartInk);
    Line(a.left - size * 0.3, y, a.left, y);
    const std::string t = TickText(v);
    f.Draw(t, a.left - size * 0.5 - f.Width(t), y + f.ascent() * 0.4, kChartInk);
  }
  if (x_ticks)
    for (int k = 0; k <= 5; ++k) {
      const double v = a.x_min + (a.x_max - a.x_min) * k / 5, x = a.X(v);
      SetColour(kChartInk);
      Line(x, a.bottom, x, a.bottom + size * 0.3);
      const std::string t = TickText(std::round(v));
      f.Draw(t, x - f.Width(t) / 2.0, a.bottom + size * 0.4 + f.ascent(), kChartInk);
    }
  SetColour(kChartInk);
  Line(a.left, a.top, a.left, a.bottom);
  Line(a.left, a.bottom, a.right, a.bottom);
  f.Draw(x_label, (a.left + a.right - f.Width(x_label)) / 2.0, height - size * 1.6, kChartInk);
  f.Draw(y_label, 4.0, size * 2.2, kChartInk);
  return a;
}

// A white frame to draw on, and the font for the chart's size.
Result<const Font*> BeginChart(OffscreenContext& context, int width, int height) {
  Status st = BeginPixelFrame(context, width, height, {255, 255, 255});
  if (!st.ok()) return st;
  return FontForThisThread(ChartTextSize(width, height));
}

}  // namespace

ChartArea PlotArea(int width, int height, int text_size, double x_min, double x_max, double y_min,
                   double y_max) {
  if (!(y_max > y_min)) y_max = y_min + 1.0;
  const double pad = (y_max - y_min) * 0.05;
  ChartArea a;
  a.left = text_size * 5.0;
  a.top = text_size * 3.0;
  a.right = width - text_size * 1.5;
  a.bottom = height - text_size * 4.5;
  a.x_min = x_min;
  a.x_max = x_max > x_min ? x_max : x_min + 1;
  a.y_min = y_min - pad;
  a.y_max = y_max + pad;
  return a;
}

int ChartTextSize(int width, int height) {
  return std::clamp(std::min(width, height) / 30, 10, 22);
}

std::string TickText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf,
                std::abs(v) >= 100 ? "%.0f"
                : std::abs(v) >= 1 ? "%.2g"
                                   : "%.3g",
                v);
  return buf;
}

Result<LineChartExtent> MeasureLineChart(const LineChart& c) {
  if (c.series.empty()) return Status::InvalidArgument("chart: no series");
  LineChartExtent e;
  e.lo = std::numeric_limits<double>::infinity();
  e.hi = -e.lo;
  for (const ChartSeries& s : c.series) {
    e.steps = std::max(e.steps, s.mean.size());
    for (size_t t = 0; t < s.mean.size(); ++t) {
      const double ci = t < s.ci95.size() ? s.ci95[t] : 0.0;
      e.lo = std::min(e.lo, s.mean[t] - ci), e.hi = std::max(e.hi, s.mean[t] + ci);
    }
  }
  if (e.steps == 0) return Status::InvalidArgument("chart: the series are empty");
  if (!c.x.empty() && c.x.size() < e.steps)
    return Status::InvalidArgument("chart: fewer x values than points");
  return e;
}

double XOf(const LineChart& c, size_t t) { return c.x.empty() ? static_cast<double>(t) : c.x[t]; }

Rgb SeriesColour(int i) {
  static const Rgb palette[] = {{31, 119, 180}, {214, 39, 40},  {44, 160, 44}, {148, 103, 189},
                                {255, 127, 14}, {23, 190, 207}, {140, 86, 75}, {127, 127, 127}};
  return palette[((i % 8) + 8) % 8];
}

BoxStats ComputeBoxStats(std::vector<double> v) {
  BoxStats b;
  if (v.empty()) return b;
  std::sort(v.begin(), v.end());
  auto quantile = [&](double q) {
    const double pos = q * (v.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const size_t j = std::min(i + 1, v.size() - 1);
    return v[i] + (v[j] - v[i]) * (pos - i);
  };
  b.q1 = quantile(0.25);
  b.median = quantile(0.5);
  b.q3 = quantile(0.75);
  const double iqr = b.q3 - b.q1;
  b.low = b.q1, b.high = b.q3;
  for (double x : v)
    if (x >= b.q1 - 1.5 * iqr) {
      b.low = x;
      break;
    }
  for (auto it = v.rbegin(); it != v.rend(); ++it)
    if (*it <= b.q3 + 1.5 * iqr) {
      b.high = *it;
      break;
    }
  return b;
}

Result<Image> RenderLineChart(OffscreenContext& context, const LineChart& c, int width,
                              int height) {
  Result<LineChartExtent> extent = MeasureLineChart(c);
  if (!extent.ok()) return extent.status();
  const size_t steps = extent.value().steps;
  const int size = ChartTextSize(width, height);
  Result<const Font*> font = BeginChart(context, width, height);
  if (!font.ok()) return font.status();
  const Font& f = *font.value();
  auto xv = [&](size_t t) { return XOf(c, t); };
  const ChartArea a = DrawAxes(f, size, width, height, c.title, c.x_label, c.y_label, xv(0),
                               xv(steps - 1), extent.value().lo, extent.value().hi, true);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  for (size_t i = 0; i < c.series.size(); ++i) {
    const ChartSeries& s = c.series[i];
    if (s.ci95.size() != s.mean.size()) continue;
    const Rgb col = SeriesColour(static_cast<int>(i));
    glColor4ub(col.r, col.g, col.b, 60);  // the CI95 band, translucent
    glBegin(GL_QUAD_STRIP);
    for (size_t t = 0; t < s.mean.size(); ++t) {
      glVertex2d(a.X(xv(t)), a.Y(s.mean[t] + s.ci95[t]));
      glVertex2d(a.X(xv(t)), a.Y(s.mean[t] - s.ci95[t]));
    }
    glEnd();
  }
  glDisable(GL_BLEND);
  glLineWidth(2.0f);
  for (size_t i = 0; i < c.series.size(); ++i) {
    SetColour(SeriesColour(static_cast<int>(i)));
    glBegin(GL_LINE_STRIP);
    for (size_t t = 0; t < c.series[i].mean.size(); ++t)
      glVertex2d(a.X(xv(t)), a.Y(c.series[i].mean[t]));
    glEnd();
  }
  glLineWidth(1.0f);
  // Legend, top right inside the plot.
  double y = a.top + size * 1.2;
  int widest = 0;
  for (const ChartSeries& s : c.series) widest = std::max(widest, f.Width(s.label));
  for (size_t i = 0; i < c.series.size(); ++i) {
    const double x = a.right - widest - size * 2.2;
    SetColour(SeriesColour(static_cast<int>(i)));
    FillRect(x, y - size * 0.4, x + size * 1.2, y + size * 0.1);
    f.Draw(c.series[i].label, x + size * 1.6, y + f.ascent() * 0.2, kChartInk);
    y += size * 1.4;
  }
  return context.Read();
}

Result<Image> RenderBoxChart(OffscreenContext& context, const BoxChart& c, int width, int height) {
  if (c.groups.empty()) return Status::InvalidArgument("chart: no groups");
  const int size = ChartTextSize(width, height);
  Result<const Font*> font = BeginChart(context, width, height);
  if (!font.ok()) return font.status();
  const Font& f = *font.value();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const BoxGroup& g : c.groups)
    for (double v : g.values) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) return Status::InvalidArgument("chart: the groups are empty");
  const double n = static_cast<double>(c.groups.size());
  const ChartArea a =
      DrawAxes(f, size, width, height, c.title, "", c.y_label, -0.5, n - 0.5, lo, hi, false);
  const double half = (a.right - a.left) / n * 0.3;
  for (size_t i = 0; i < c.groups.size(); ++i) {
    const BoxGroup& g = c.groups[i];
    const double x = a.X(static_cast<double>(i));
    const BoxStats b = ComputeBoxStats(g.values);
    SetColour(SeriesColour(static_cast<int>(i)));
    FillRect(x - half, a.Y(b.q3), x + half, a.Y(b.q1));
    SetColour(kChartInk);
    glLineWidth(2.0f);
    Line(x - half, a.Y(b.median), x + half, a.Y(b.median));
    glLineWidth(1.0f);
    Line(x, a.Y(b.q3), x, a.Y(b.high));
    Line(x, a.Y(b.q1), x, a.Y(b.low));
    Line(x - half / 2, a.Y(b.high), x + half / 2, a.Y(b.high));
    Line(x - half / 2, a.Y(b.low), x + half / 2, a.Y(b.low));
    for (double v : g.values)  // outliers as small squares
      if (v < b.low || v > b.high) FillRect(x - 2, a.Y(v) - 2, x + 2, a.Y(v) + 2);
    f.Draw(g.label, x - f.Width(g.label) / 2.0, a.bottom + size * 0.4 + f.ascent(), kChartInk);
  }
  return context.Read();
}

}  // namespace lakewatch
