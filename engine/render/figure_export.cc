#include "render/figure_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "render/colormap.h"

namespace lakewatch {

namespace {

std::string Hex(const Rgb& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

// A pixel coordinate: two decimals are finer than any screen.
std::string Px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// A value in a CSV: enough digits to read back the double drawn.
std::string Value(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// The SVG document: white background, text in the frames' sans-serif.
class Svg {
 public:
  Svg(int width, int height, int text_size) {
    out_ << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\""
         << height << "\" viewBox=\"0 0 " << width << ' ' << height << "\" font-family=\""
         << "DejaVu Sans, sans-serif\" font-size=\"" << text_size << "\">\n"
         << "<rect width=\"" << width << "\" height=\"" << height << "\" fill=\"#ffffff\"/>\n";
  }
  void Rect(double x0, double y0, double x1, double y1, const Rgb& fill) {
    out_ << "<rect x=\"" << Px(x0) << "\" y=\"" << Px(y0) << "\" width=\"" << Px(x1 - x0)
         << "\" height=\"" << Px(y1 - y0) << "\" fill=\"" << Hex(fill) << "\"/>\n";
  }
  void Line(double x0, double y0, double x1, double y1, const Rgb& stroke, double width = 1) {
    out_ << "<line x1=\"" << Px(x0) << "\" y1=\"" << Px(y0) << "\" x2=\"" << Px(x1) << "\" y2=\""
         << Px(y1) << "\" stroke=\"" << Hex(stroke) << "\" stroke-width=\"" << Px(width)
         << "\"/>\n";
  }
  // points: "x,y x,y ..."; closed: a filled polygon, else a stroked polyline.
  void Poly(const std::string& points, const Rgb& colour, double width, bool closed,
            double opacity = 1.0) {
    if (closed)
      out_ << "<polygon points=\"" << points << "\" fill=\"" << Hex(colour) << "\" fill-opacity=\""
           << Px(opacity) << "\"/>\n";
    else
      out_ << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\"" << Hex(colour)
           << "\" stroke-width=\"" << Px(width)
           << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
  }
  void Circle(double x, double y, double r, const Rgb& fill, bool ring = false, double width = 1) {
    out_ << "<circle cx=\"" << Px(x) << "\" cy=\"" << Px(y) << "\" r=\"" << Px(r) << "\" "
         << (ring ? "fill=\"none\" stroke=\"" + Hex(fill) + "\" stroke-width=\"" + Px(width) + "\""
                  : "fill=\"" + Hex(fill) + "\"")
         << "/>\n";
  }
  // anchor: start, middle or end.
  // size: a font size of its own (0: the document's).
  void Text(double x, double y, const std::string& text, const char* anchor = "start",
            int size = 0) {
    out_ << "<text x=\"" << Px(x) << "\" y=\"" << Px(y) << "\" text-anchor=\"" << anchor;
    if (size > 0) out_ << "\" font-size=\"" << size;
    out_ << "\" fill=\"" << Hex(kChartInk) << "\">" << SvgText(text) << "</text>\n";
  }
  void Raw(const std::string& element) { out_ << element << '\n'; }
  std::string Close() {
    out_ << "</svg>\n";
    return out_.str();
  }

 private:
  std::ostringstream out_;
};

std::string Point(double x, double y) { return Px(x) + "," + Px(y) + " "; }

// The axes of a chart, as chart.cc draws them: a grid line and label per y tick, x ticks
// (line charts), the two axis lines, the title and the axis labels.
void Axes(Svg& svg, const ChartArea& a, int size, int width, int height, const std::string& title,
          const std::string& x_label, const std::string& y_label, bool x_ticks) {
  svg.Text(width / 2.0, size * 1.4, title, "middle");
  for (int k = 0; k <= 4; ++k) {
    const double v = a.y_min + (a.y_max - a.y_min) * k / 4, y = a.Y(v);
    svg.Line(a.left, y, a.right, y, kChartGrid);
    svg.Line(a.left - size * 0.3, y, a.left, y, kChartInk);
    svg.Text(a.left - size * 0.5, y + size * 0.35, TickText(v), "end");
  }
  if (x_ticks)
    for (int k = 0; k <= 5; ++k) {
      const double v = a.x_min + (a.x_max - a.x_min) * k / 5, x = a.X(v);
      svg.Line(x, a.bottom, x, a.bottom + size * 0.3, kChartInk);
      svg.Text(x, a.bottom + size * 1.4, TickText(std::round(v)), "middle");
    }
  svg.Line(a.left, a.top, a.left, a.bottom, kChartInk);
  svg.Line(a.left, a.bottom, a.right, a.bottom, kChartInk);
  svg.Text((a.left + a.right) / 2.0, height - size * 1.2, x_label, "middle");
  svg.Text(4.0, size * 2.2, y_label);
}

Status CheckSize(int width, int height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    return Status::InvalidArgument("figure: " + std::to_string(width) + "x" +
                                   std::to_string(height) +
                                   " is not a size to draw (16 to 8192 pixels a side)");
  return Status::Ok();
}

}  // namespace

std::string SvgText(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

Result<std::string> LineChartSvg(const LineChart& c, int width, int height) {
  LW_RETURN_IF_ERROR(CheckSize(width, height));
  Result<LineChartExtent> extent = MeasureLineChart(c);
  if (!extent.ok()) return extent.status();
  const size_t steps = extent.value().steps;
  const int size = ChartTextSize(width, height);
  const ChartArea a = PlotArea(width, height, size, XOf(c, 0), XOf(c, steps - 1), extent.value().lo,
                               extent.value().hi);
  Svg svg(width, height, size);
  Axes(svg, a, size, width, height, c.title, c.x_label, c.y_label, true);
  for (size_t i = 0; i < c.series.size(); ++i) {  // the CI95 bands under the lines
    const ChartSeries& s = c.series[i];
    if (s.ci95.size() != s.mean.size() || s.mean.empty()) continue;
    std::string points;
    for (size_t t = 0; t < s.mean.size(); ++t)
      points += Point(a.X(XOf(c, t)), a.Y(s.mean[t] + s.ci95[t]));
    for (size_t t = s.mean.size(); t-- > 0;)
      points += Point(a.X(XOf(c, t)), a.Y(s.mean[t] - s.ci95[t]));
    svg.Poly(points, SeriesColour(static_cast<int>(i)), 0, true, 60.0 / 255.0);
  }
  for (size_t i = 0; i < c.series.size(); ++i) {
    std::string points;
    for (size_t t = 0; t < c.series[i].mean.size(); ++t)
      points += Point(a.X(XOf(c, t)), a.Y(c.series[i].mean[t]));
    svg.Poly(points, SeriesColour(static_cast<int>(i)), 2.0, false);
  }
  // The legend, top right inside the plot (labels end-anchored: no font metrics here).
  double y = a.top + size * 1.2;
  for (size_t i = 0; i < c.series.size(); ++i) {
    svg.Rect(a.right - size * 1.6, y - size * 0.4, a.right - size * 0.4, y + size * 0.1,
             SeriesColour(static_cast<int>(i)));
    svg.Text(a.right - size * 2.0, y + size * 0.2, c.series[i].label, "end");
    y += size * 1.4;
  }
  return svg.Close();
}

Result<std::string> BoxChartSvg(const BoxChart& c, int width, int height) {
  LW_RETURN_IF_ERROR(CheckSize(width, height));
  if (c.groups.empty()) return Status::InvalidArgument("chart: no groups");
  double lo = INFINITY, hi = -INFINITY;
  for (const BoxGroup& g : c.groups)
    for (double v : g.values) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) return Status::InvalidArgument("chart: the groups are empty");
  const int size = ChartTextSize(width, height);
  const double n = static_cast<double>(c.groups.size());
  const ChartArea a = PlotArea(width, height, size, -0.5, n - 0.5, lo, hi);
  Svg svg(width, height, size);
  Axes(svg, a, size, width, height, c.title, "", c.y_label, false);
  const double half = (a.right - a.left) / n * 0.3;
  for (size_t i = 0; i < c.groups.size(); ++i) {
    const BoxGroup& g = c.groups[i];
    const double x = a.X(static_cast<double>(i));
    const BoxStats b = ComputeBoxStats(g.values);
    svg.Rect(x - half, a.Y(b.q3), x + half, a.Y(b.q1), SeriesColour(static_cast<int>(i)));
    svg.Line(x - half, a.Y(b.median), x + half, a.Y(b.median), kChartInk, 2);
    svg.Line(x, a.Y(b.q3), x, a.Y(b.high), kChartInk);
    svg.Line(x, a.Y(b.q1), x, a.Y(b.low), kChartInk);
    svg.Line(x - half / 2, a.Y(b.high), x + half / 2, a.Y(b.high), kChartInk);
    svg.Line(x - half / 2, a.Y(b.low), x + half / 2, a.Y(b.low), kChartInk);
    for (double v : g.values)  // outliers as small squares
      if (v < b.low || v > b.high) svg.Rect(x - 2, a.Y(v) - 2, x + 2, a.Y(v) + 2, kChartInk);
    svg.Text(x, a.bottom + size * 1.4, g.label, "middle");
  }
  return svg.Close();
}

Result<std::string> FrameSvg(const MapSnapshot& s, const FrameText& text, int width, int height) {
  LW_RETURN_IF_ERROR(CheckSize(width, height));
  if (s.rows <= 0 || s.cols <= 0 || s.water.size() != static_cast<size_t>(s.rows) * s.cols)
    return Status::InvalidArgument("render: the snapshot has no grid");
  if (!s.values.empty() && s.values.size() != s.water.size())
    return Status::InvalidArgument("render: the layer does not match the grid");
  const int size = FrameTextSize(text, width, height);
  const FrameLayout f = LayoutFrame(s, text, width, height);
  const MapLayout& l = f.map;
  Svg svg(width, height, size);
  auto colour = [&](size_t i) {
    return !s.water[i] ? kLandColour : (*s.colormap)(s.values.empty() ? 0.0 : s.values[i]);
  };
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols;) {  // one rectangle per run of one colour
      const size_t i = static_cast<size_t>(r) * s.cols + c;
      const Rgb fill = colour(i);
      int end = c + 1;
      while (end < s.cols && colour(i + (end - c)) == fill) ++end;
      svg.Rect(l.left + c * l.cell, l.top + r * l.cell, l.left + end * l.cell,
               l.top + (r + 1) * l.cell, fill);
      c = end;
    }
  const std::vector<int> rank = SdRanks(s);
  const int agents = static_cast<int>(s.trajectories.size());
  const double line = std::max(1.5, l.cell * 0.25);
  for (size_t a = 0; a < s.trajectories.size(); ++a) {
    const std::vector<Cell>& path = s.trajectories[a];
    if (path.empty()) continue;
    const Rgb ink = AgentColour(rank[a], agents);
    std::string points;
    for (const Cell& c : path) points += Point(l.x(c.col), l.y(c.row));
    svg.Poly(points, ink, line, false);
    const double h = l.cell * 0.45;  // start: a square; current cell: a disc
    svg.Rect(l.x(path.front().col) - h, l.y(path.front().row) - h, l.x(path.front().col) + h,
             l.y(path.front().row) + h, ink);
    svg.Circle(l.x(path.back().col), l.y(path.back().row), 0.6 * l.cell, ink);
    if (a < s.waypoints.size() && s.waypoints[a]) {  // the next waypoint: a line and a ring
      const Cell& w = *s.waypoints[a];
      svg.Line(l.x(path.back().col), l.y(path.back().row), l.x(w.col), l.y(w.row), ink,
               std::max(1.0, line * 0.5));
      svg.Circle(l.x(w.col), l.y(w.row), 0.8 * l.cell, ink, true, line);
    }
  }
  if (!text.title.empty()) svg.Text(width / 2.0, size * 0.6 + size, text.title, "middle");
  if (!text.colorbar_label.empty()) {
    // The gradient, value 1 at the top, as SVG stops at the colormap's every 1/16.
    const double x0 = f.colorbar_left + size * 0.4, x1 = x0 + size * 1.2;
    std::string stops;
    for (int k = 0; k <= 16; ++k)
      stops += "<stop offset=\"" + Px(k / 16.0) + "\" stop-color=\"" +
               Hex((*s.colormap)(1.0 - k / 16.0)) + "\"/>";
    svg.Raw("<defs><linearGradient id=\"colorbar\" x1=\"0\" y1=\"0\" x2=\"0\" y2=\"1\">" + stops +
            "</linearGradient></defs>");
    svg.Raw("<rect x=\"" + Px(x0) + "\" y=\"" + Px(f.bar_top) + "\" width=\"" + Px(x1 - x0) +
            "\" height=\"" + Px(f.bar_bottom - f.bar_top) + "\" fill=\"url(#colorbar)\"/>");
    for (int k = 0; k <= 4; ++k) {
      const double v = k / 4.0, y = f.bar_bottom - (f.bar_bottom - f.bar_top) * v;
      svg.Line(x1, y, x1 + size * 0.4, y, kChartInk);
      char tick[16];
      std::snprintf(tick, sizeof tick, "%.2f", v);
      svg.Text(x1 + size * 0.55, y + size * 0.35, tick);
    }
    // As the PNG: in the colorbar's column, smaller where it would not fit (the text's width
    // estimated at 0.6 of its size a character).
    const int label_size = FittedTextSize(size, size * 0.6 * text.colorbar_label.size(),
                                          width - f.colorbar_left - 4.0);
    svg.Text(width - 4.0, f.bar_top - size * 0.6, text.colorbar_label, "end",
             label_size == size ? 0 : label_size);
  }
  // The legend: each agent's colour and words, spaced by an estimate of the text's width,
  // on one line (smaller where it would not fit, as the PNG).
  double natural = 0.0;
  for (const std::string& words : text.legend) natural += size * 2.4 + size * 0.6 * words.size();
  const int ls = FittedTextSize(size, natural, width - size * 0.8);
  double x = size * 0.8;
  const double y = height - f.legend_height / 2.0;
  for (size_t a = 0; a < text.legend.size(); ++a) {
    svg.Rect(x, y - ls * 0.45, x + ls * 0.9, y + ls * 0.45,
             AgentColour(a < rank.size() ? rank[a] : static_cast<int>(a),
                         static_cast<int>(std::max(text.legend.size(), rank.size()))));
    svg.Text(x + ls * 1.2, y + ls * 0.35, text.legend[a], "start", ls == size ? 0 : ls);
    x += ls * 1.2 + ls * 0.6 * text.legend[a].size() + ls * 1.2;
  }
  return svg.Close();
}

Result<std::string> LineChartCsv(const LineChart& c) {
  Result<LineChartExtent> extent = MeasureLineChart(c);
  if (!extent.ok()) return extent.status();
  std::string out = CsvField(c.x_label.empty() ? "x" : c.x_label);
  for (const ChartSeries& s : c.series) {
    out += "," + CsvField(s.label);
    if (s.ci95.size() == s.mean.size()) out += "," + CsvField(s.label + " ci95");
  }
  out += "\n";
  for (size_t t = 0; t < extent.value().steps; ++t) {
    out += Value(XOf(c, t));
    for (const ChartSeries& s : c.series) {
      out += "," + (t < s.mean.size() ? Value(s.mean[t]) : std::string());
      if (s.ci95.size() == s.mean.size())
        out += "," + (t < s.ci95.size() ? Value(s.ci95[t]) : std::string());
    }
    out += "\n";
  }
  return out;
}

std::string BoxChartCsv(const BoxChart& c) {
  std::string out = "group," + CsvField(c.y_label.empty() ? "value" : c.y_label) + "\n";
  for (const BoxGroup& g : c.groups)
    for (double v : g.values) out += CsvField(g.label) + "," + Value(v) + "\n";
  return out;
}

std::string FrameCsv(const MapSnapshot& s) {
  std::string out = "row,col,water,value\n";
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * s.cols + c;
      const bool water = i < s.water.size() && s.water[i];
      out += std::to_string(r) + "," + std::to_string(c) + "," + (water ? "1," : "0,");
      if (water && i < s.values.size()) out += Value(s.values[i]);
      out += "\n";
    }
  return out;
}

}  // namespace lakewatch
