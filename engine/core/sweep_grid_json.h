// A grid over a JSON document: {"base": DOCUMENT, "grid": {"dotted.key": [values...], ...}}
// expands to the cartesian product of the grid applied over the base (keys in sorted
// order, the last varying fastest). Evaluation sweeps and training sweeps both read it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/sweep_grid.h"

namespace lakewatch {

struct GridPoint {
  GridSettings settings;
  nlohmann::json document;  // the base with those values set
};

// At most 10 000 points; `what` names the base in messages ("SUITE", "TRAINING CONFIG").
Result<std::vector<GridPoint>> ExpandGrid(const nlohmann::json& sweep, const std::string& what);

// {"dotted.key": value, ...}, as sweep.json and the job API write a point.
nlohmann::json SettingsToJson(const GridSettings& settings);

}  // namespace lakewatch
