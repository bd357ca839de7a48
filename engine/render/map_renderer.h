// Drawing a map layer and the fleet's trajectories from a plain snapshot (the
// engine never includes GL). Cells are square; land is drawn in the land colour;
// each agent's trajectory is a polyline up to the step, with a square at its start
// and a disc at its current cell, coloured by sensor quality (best = darkest red).
#pragma once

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

// The colour of agent i of n by sensor quality: rank of its SD (0 = best).
Rgb AgentColour(int rank, int count);

Result<Image> RenderMap(OffscreenContext& context, const MapSnapshot& snapshot, int width,
                        int height);

}  // namespace lakewatch
