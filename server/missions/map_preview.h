// A map as a field crew sees it before creating a mission: the built-in map named, or an
// upload (a GeoJSON outline at a cell size, a 0/1 grid) rasterized exactly as a mission
// would rasterize it, with its size, cell size and water cells as GeoJSON squares, and the
// points the crew clicked snapped to their cells (a start on land refused in words).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

// Where a clicked point lands.
struct LocatedPoint {
  LonLat clicked;
  std::optional<Cell> cell;  // none: off the map
  bool water = false;
  std::optional<LonLat> centre;  // the cell's centre
  std::string problem;           // "" when it is a water cell
};

struct MapPreview {
  GridMap map;
  std::vector<LocatedPoint> points;
};

// body: {"map": NAME or UPLOAD, "points": [[lon, lat], ...]}; `builtin` finds a named map.
Result<MapPreview> PreviewMap(const nlohmann::json& body, const std::vector<GridMap>& builtin);

// The preview's answer: name, title, rows, cols, cell_size_m, water_cells, georeference,
// deployment_cells, points, and "cells" (a FeatureCollection of the water squares).
nlohmann::json ToJson(const MapPreview& preview);

}  // namespace lakewatch
