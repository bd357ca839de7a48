// Georeferenced outlines: GeoJSON Polygon / MultiPolygon in lon/lat, holes for
// islands, and their rasterization onto a grid (a cell is water when its centre
// lies inside an outer ring and outside every hole of the same polygon).
#pragma once

#include <string>
#include <vector>

#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

using Ring = std::vector<LonLat>;

struct GeoPolygon {
  Ring outer;
  std::vector<Ring> holes;
};

// Even-odd test of a point (in grid coordinates) against a ring (in grid coordinates).
bool PointInRing(double x, double y, const std::vector<double>& xs, const std::vector<double>& ys);

// Water mask rows x cols: 1 where the cell centre is inside the outline.
std::vector<uint8_t> Rasterize(const std::vector<GeoPolygon>& polygons, const GeoReference& geo,
                               int rows, int cols);

// A grid frame that covers the polygons with `margin_cells` of land on each side.
void FrameAround(const std::vector<GeoPolygon>& polygons, double cell_size_m, int margin_cells,
                 GeoReference& geo, int& rows, int& cols);

}  // namespace lakewatch
