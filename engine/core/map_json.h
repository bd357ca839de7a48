// Maps as JSON: GeoJSON outlines read into polygons (map files, uploaded field lakes)
// and a grid written as the map document of GET /api/v1/maps and episode files.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/geo_polygon.h"
#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

// The polygons of a GeoJSON Geometry, Feature or FeatureCollection.
// `what` names the source in error messages.
Result<std::vector<GeoPolygon>> ParseGeoJsonPolygons(const nlohmann::json& geojson,
                                                     const std::string& what);

// {"name", "title", "rows", "cols", "water_cells", "deployment_cells", and
//  "georeference": {origin_lon, origin_lat, cell_size_m} or null}: a map without its grid.
nlohmann::json MapSummaryJson(const GridMap& map);
// The summary and "grid": [[0/1 per col] per row].
nlohmann::json MapToJson(const GridMap& map);

}  // namespace lakewatch
