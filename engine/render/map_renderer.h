// Drawing a map layer and the fleet's trajectories from a plain snapshot (the
// engine never includes GL). Cells are square; land is drawn in the land colour;
// each agent's trajectory is a polyline up to the step, with a square at its start
// and a disc at its current cell, coloured by sensor quality (best = darkest red); a
// next waypoint (field mode) is a ring joined to the current cell by a thin line.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/cell.h"
#include "render/colormap.h"
#include "render/image.h"
#include "render/offscreen_context.h"

namespace lakewatch {

struct MapSnapshot {
  int rows = 0, cols = 0;
  std::vector<uint8_t> water;  // rows * cols, 1 = water
  std::vector<double> values;  // the layer on the grid; empty: water only
  const Colormap* colormap = &Colormap::Contamination();
  std::vector<std::vector<Cell>> trajectories;  // per agent, step 0 first
  std::vector<double> sds;                      // per agent
  std::vector<std::optional<Cell>> waypoints;   // per agent, where it goes next; empty: none
};

// Where the map lands in an image of width x height: cell size and offsets (pixels).
struct MapLayout {
  double cell = 1.0;
  double left = 0.0, top = 0.0;
  // The pixel centre of a cell.
  double x(int col) const { return left + (col + 0.5) * cell; }
  double y(int row) const { return top + (row + 0.5) * cell; }
};
MapLayout LayoutFor(int rows, int cols, int width, int height);
// The same inside a rectangle of the image.
MapLayout LayoutIn(int rows, int cols, double left, double top, double width, double height);

// The colour of agent i of n by sensor quality: rank of its SD (0 = best).
Rgb AgentColour(int rank, int count);
// Each agent's rank by SD (0 for the best sensor), ties in agent order.
std::vector<int> SdRanks(const MapSnapshot& snapshot);

Result<Image> RenderMap(OffscreenContext& context, const MapSnapshot& snapshot, int width,
                        int height);

// The words around a map: a title on top, a colorbar on the right (values 0..1, ticks
// every 0.25, a label), a legend below with each agent's colour and SD.
struct FrameText {
  std::string title;
  std::string colorbar_label;       // empty: no colorbar
  std::vector<std::string> legend;  // one entry per agent, e.g. "SD 0.007"
  // The text size in pixels; 0: FrameTextSize(width, height). Panels set it so that
  // frames of different widths side by side lay out their maps alike.
  int text_size = 0;
};

// Where the parts of a frame go, in pixels (for tests and the web's hit-testing).
struct FrameLayout {
  double title_height = 0, legend_height = 0, colorbar_left = 0, colorbar_width = 0;
  double bar_top = 0, bar_bottom = 0;  // the gradient's extent: value 1 at top, 0 at bottom
  MapLayout map;
};
FrameLayout LayoutFrame(const MapSnapshot& snapshot, const FrameText& text, int width, int height);
// The frame's text size in pixels: it scales with the image, within readable bounds.
int FrameTextSize(int width, int height);
// text.text_size where set, else FrameTextSize(width, height).
int FrameTextSize(const FrameText& text, int width, int height);
// How much wider a frame with a colorbar is than one without, for the same map.
int ColorbarExtraWidth(int text_size);
// The text size at which a text `text_width` wide at `size` fits in `room` pixels (never
// below 6 px): `size` when it fits already. Colorbar labels and legends are never cut.
int FittedTextSize(int size, double text_width, double room);

Result<Image> RenderFrame(OffscreenContext& context, const MapSnapshot& snapshot,
                          const FrameText& text, int width, int height);

}  // namespace lakewatch
