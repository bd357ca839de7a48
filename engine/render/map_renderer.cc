#include "render/map_renderer.h"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lakewatch {

namespace {
void Colour(const Rgb& c) { glColor3ub(c.r, c.g, c.b); }
}  // namespace

MapLayout LayoutFor(int rows, int cols, int width, int height) {
  MapLayout l;
  l.cell = std::min(static_cast<double>(width) / cols, static_cast<double>(height) / rows);
  l.left = (width - l.cell * cols) / 2.0;
  l.top = (height - l.cell * rows) / 2.0;
  return l;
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

Result<Image> RenderMap(OffscreenContext& context, const MapSnapshot& s, int width, int height) {
  if (s.rows <= 0 || s.cols <= 0 || s.water.size() != static_cast<size_t>(s.rows) * s.cols)
    return Status::Error("render: the snapshot has no grid");
  if (!s.values.empty() && s.values.size() != s.water.size())
    return Status::Error("render: the layer does not match the grid");
  Status st = context.Bind(width, height);
  if (!st.ok()) return st;

  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, width, height, 0, -1, 1);  // pixel coordinates, y down
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_DEPTH_TEST);
  glClearColor(kBackground.r / 255.0f, kBackground.g / 255.0f, kBackground.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);

  const MapLayout l = LayoutFor(s.rows, s.cols, width, height);
  glBegin(GL_QUADS);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * s.cols + c;
      Colour(!s.water[i]        ? kLandColour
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
  std::vector<int> order(s.trajectories.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> rank(order.size());
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return (a < static_cast<int>(s.sds.size()) ? s.sds[a] : 0) <
           (b < static_cast<int>(s.sds.size()) ? s.sds[b] : 0);
  });
  for (size_t k = 0; k < order.size(); ++k) rank[order[k]] = static_cast<int>(k);
  const float line = static_cast<float>(std::max(1.5, l.cell * 0.25));
  for (size_t a = 0; a < s.trajectories.size(); ++a) {
    const std::vector<Cell>& path = s.trajectories[a];
    if (path.empty()) continue;
    Colour(AgentColour(rank[a], static_cast<int>(s.trajectories.size())));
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
  }
  return context.Read();
}

}  // namespace lakewatch
