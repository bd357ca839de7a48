// A map uploaded with a mission: a GeoJSON outline rasterized at a cell size, or a 0/1
// grid (rows of numbers or CSV text) with an optional georeference, plus optional title
// and deployment cells. Bounded (kMaxUploadedCells, kMaxUploadedWaterCells) because the
// GP predicts on every water cell and every step's maps cover the grid.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

// The Ypacarai outline at 31.25 m has 54 215 water cells: lakes up to this size are run by
// the exact GP while it fits, by the sparse one beyond (gp_model.h).
inline constexpr int kMaxUploadedWaterCells = 60000;
inline constexpr int kMaxUploadedCells = 250000;

// The upload's shape (keys and types), naming what is wrong; LoadMapUpload reads the rest.
Status CheckMapUpload(const nlohmann::json& upload);

// The map itself, named `name`; refuses a grid beyond the bounds before rasterizing it.
Result<GridMap> LoadMapUpload(const nlohmann::json& upload, const std::string& name);

}  // namespace lakewatch
