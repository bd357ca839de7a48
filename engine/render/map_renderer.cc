#include "render/map_renderer.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>

#include "render/drawing.h"

namespace lakewatch {

MapLayout LayoutIn(int rows, int cols, double left, double top, double width, double height) {
  MapLayout l;
  l.cell = std::min(width / cols, height / rows);
  l.left = left + (width - l.cell * cols) / 2.0;
  l.top = top + (height - l.cell * rows) / 2.0;
  return l;
}

MapLayout LayoutFor(int rows, int cols, int width, int height) {
  return LayoutIn(rows, cols, 0, 0, width, height);
}

Rgb AgentColour(int rank, int count) {
  // Dark red for the best sensor through orange to light orange for the worst.
  const Rgb best{150, 0, 20}, worst{255, 170, 60};
  const double f = count > 1 ? static_cast<double>(rank) / (count - 1) : 0.0;
  auto mix = [f](uint8_t a, uint8_t b) {
    return static_cast<uint8_t>(std::lround(a + (b - a) * f));
  };
  return {mix(best.r, worst.r), mix(best.g, worst.g), mix(best.b, worst.b)};
}

std::vector<int> SdRanks(const MapSnapshot& s) {
  std::vector<int> order(s.trajectories.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> rank(order.size());
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return (a < static_cast<int>(s.sds.size()) ? s.sds[a] : 0) <
           (b < static_cast<int>(s.sds.size()) ? s.sds[b] : 0);
  });
  for (size_t k = 0; k < order.size(); ++k) rank[order[k]] = static_cast<int>(k);
  return rank;
}

namespace {

Status Begin(OffscreenContext& context, const MapSnapshot& s, int width, int height) {
  if (s.rows <= 0 || s.cols <= 0 || s.water.size() != static_cast<size_t>(s.rows) * s.cols)
    return Status::InvalidArgument("render: the snapshot has no grid");
  if (!s.values.empty() && s.values.size() != s.water.size())
    return Status::InvalidArgument("render: the layer does not match the grid");
  return BeginPixelFrame(context, width, height, kBackground);
}

void DrawMap(const MapSnapshot& s, const MapLayout& l) {
  glBegin(GL_QUADS);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * s.cols + c;
      SetColour(!s.water[i]        ? kLandColour
                : s.values.empty() ? (*s.colormap)(0.0)
                                   : (*s.colormap)(s.values[i]));
      const double x0 = l.left + c * l.cell, y0 = l.top + r * l.cell;
      glVertex2d(x0, y0);
      glVertex2d(x0 + l.cell, y0);
      glVertex2d(x0 + l.cell, y0 + l.cell);
      glVertex2d(x0, y0 + l.cell);
    }
  glEnd();

  // Agents ranked by SD: the best sensor is drawn darkest.
  const std::vector<int> rank = SdRanks(s);
  const float line = static_cast<float>(std::max(1.5, l.cell * 0.25));
  for (size_t a = 0; a < s.trajectories.size(); ++a) {
    const std::vector<Cell>& path = s.trajectories[a];
    if (path.empty()) continue;
    SetColour(AgentColour(rank[a], static_cast<int>(s.trajectories.size())));
    glLineWidth(line);
    glBegin(GL_LINE_STRIP);
    for (const Cell& c : path) glVertex2d(l.x(c.col), l.y(c.row));
    glEnd();
    // Start: a square; current cell: a disc.
    const double h = l.cell * 0.45;
    glBegin(GL_QUADS);
    glVertex2d(l.x(path.front().col) - h, l.y(path.front().row) - h);
    glVertex2d(l.x(path.front().col) + h, l.y(path.front().row) - h);
    glVertex2d(l.x(path.front().col) + h, l.y(path.front().row) + h);
    glVertex2d(l.x(path.front().col) - h, l.y(path.front().row) + h);
    glEnd();
    glBegin(GL_TRIANGLE_FAN);
    glVertex2d(l.x(path.back().col), l.y(path.back().row));
    for (int k = 0; k <= 24; ++k) {
      const double t = 2 * M_PI * k / 24;
      glVertex2d(l.x(path.back().col) + 0.6 * l.cell * std::cos(t),
                 l.y(path.back().row) + 0.6 * l.cell * std::sin(t));
    }
    glEnd();
    // The next waypoint: a thin line from the current cell and a ring of radius 0.8 cell.
    if (a < s.waypoints.size() && s.waypoints[a]) {
      const Cell& w = *s.waypoints[a];
      glLineWidth(std::max(1.0f, line * 0.5f));
      glBegin(GL_LINES);
      glVertex2d(l.x(path.back().col), l.y(path.back().row));
      glVertex2d(l.x(w.col), l.y(w.row));
      glEnd();
      glLineWidth(line);
      glBegin(GL_LINE_LOOP);
      for (int k = 0; k < 24; ++k) {
        const double t = 2 * M_PI * k / 24;
        glVertex2d(l.x(w.col) + 0.8 * l.cell * std::cos(t),
                   l.y(w.row) + 0.8 * l.cell * std::sin(t));
      }
      glEnd();
    }
  }
}

}  // namespace

Result<Image> RenderMap(OffscreenContext& context, const MapSnapshot& s, int width, int height) {
  Status st = Begin(context, s, width, height);
  if (!st.ok()) return st;
  DrawMap(s, LayoutFor(s.rows, s.cols, width, height));
  return context.Read();
}

}  // namespace lakewatch

namespace lakewatch {

namespace {

std::string Tick(double v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

int FrameTextSize(int width, int height) {
  return std::clamp(std::min(width, height) / 28, 11, 28);
}

int FrameTextSize(const FrameText& text, int width, int height) {
  return text.text_size > 0 ? text.text_size : FrameTextSize(width, height);
}

// A frame's margins in units of its text size: the padding, and the colorbar's width
// (a frame without a colorbar keeps one padding on the right instead).
constexpr double kPadding = 0.6;
constexpr double kColorbarWidth = 5.0;

int FittedTextSize(int size, double text_width, double room) {
  if (text_width <= room || text_width <= 0.0) return size;
  return std::max(6, static_cast<int>(std::floor(size * room / text_width)));
}

int ColorbarExtraWidth(int text_size) {
  return static_cast<int>(std::lround(text_size * (kColorbarWidth - kPadding)));
}

FrameLayout LayoutFrame(const MapSnapshot& s, const FrameText& text, int width, int height) {
  const int size = FrameTextSize(text, width, height);
  FrameLayout f;
  const double pad = size * kPadding;
  f.title_height = text.title.empty() ? pad : size * 1.3 + 2 * pad;
  f.legend_height = text.legend.empty() ? pad : size * 1.3 + 2 * pad;
  f.colorbar_width = text.colorbar_label.empty() ? pad : size * kColorbarWidth;
  f.colorbar_left = width - f.colorbar_width;
  f.map = LayoutIn(s.rows, s.cols, pad, f.title_height, f.colorbar_left - 2 * pad,
                   height - f.title_height - f.legend_height);
  f.bar_top = f.title_height + size * 2.0;
  f.bar_bottom = height - f.legend_height - size * 0.5;
  return f;
}

Result<Image> RenderFrame(OffscreenContext& context, const MapSnapshot& s, const FrameText& text,
                          int width, int height) {
  Status st = Begin(context, s, width, height);
  if (!st.ok()) return st;
  const int size = FrameTextSize(text, width, height);
  Result<const Font*> font = FontForThisThread(size);
  if (!font.ok()) return font.status();
  const Font& f = *font.value();
  const FrameLayout layout = LayoutFrame(s, text, width, height);
  const Rgb ink{30, 30, 30};

  DrawMap(s, layout.map);
  if (!text.title.empty())
    f.Draw(text.title, std::max(4.0, (width - f.Width(text.title)) / 2.0), size * 0.6 + f.ascent(),
           ink);

  if (!text.colorbar_label.empty()) {
    // A vertical gradient, value 1 at the top; ticks every 0.25 with labels.
    const double x0 = layout.colorbar_left + size * 0.4, x1 = x0 + size * 1.2;
    const double top = layout.bar_top, bottom = layout.bar_bottom;
    const int steps = std::max(2, static_cast<int>(bottom - top));
    glBegin(GL_QUADS);
    for (int k = 0; k < steps; ++k) {
      const double y0 = top + (bottom - top) * k / steps,
                   y1 = top + (bottom - top) * (k + 1) / steps;
      SetColour((*s.colormap)(1.0 - (k + 0.5) / steps));
      glVertex2d(x0, y0);
      glVertex2d(x1, y0);
      glVertex2d(x1, y1);
      glVertex2d(x0, y1);
    }
    glEnd();
    SetColour(ink);
    for (int k = 0; k <= 4; ++k) {
      const double v = k / 4.0, y = bottom - (bottom - top) * v;
      FillRect(x1, y - 0.5, x1 + size * 0.4, y + 0.5);
      f.Draw(Tick(v), x1 + size * 0.55, y + f.ascent() * 0.4, ink);
    }
    // The label in the colorbar's column, in smaller type where it would not fit.
    const int label_size =
        FittedTextSize(size, f.Width(text.colorbar_label), width - layout.colorbar_left - 4.0);
    Result<const Font*> small = FontForThisThread(label_size);
    if (!small.ok()) return small.status();
    const Font& lf = *small.value();
    lf.Draw(text.colorbar_label,
            std::max(layout.colorbar_left, width - lf.Width(text.colorbar_label) - 4.0),
            top - size * 0.6, ink);
  }

  if (!text.legend.empty()) {
    // One line: in smaller type (swatches too) where the fleet's would run off the frame.
    double natural = 0.0;
    for (const std::string& words : text.legend) natural += size * 2.4 + f.Width(words);
    const int ls = FittedTextSize(size, natural, width - size * 0.8);
    Result<const Font*> small = FontForThisThread(ls);
    if (!small.ok()) return small.status();
    const Font& lf = *small.value();
    const std::vector<int> rank = SdRanks(s);
    double x = size * 0.8;
    const double y = height - layout.legend_height / 2.0;
    for (size_t a = 0; a < text.legend.size(); ++a) {
      SetColour(AgentColour(a < rank.size() ? rank[a] : static_cast<int>(a),
                            static_cast<int>(std::max(text.legend.size(), rank.size()))));
      FillRect(x, y - ls * 0.45, x + ls * 0.9, y + ls * 0.45);
      lf.Draw(text.legend[a], x + ls * 1.2, y + lf.ascent() * 0.4, ink);
      x += ls * 1.2 + lf.Width(text.legend[a]) + ls * 1.2;
    }
  }
  return context.Read();
}

}  // namespace lakewatch
