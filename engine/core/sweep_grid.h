// A point of a sweep grid (the {"base", "grid"} files of sweep_grid_json.h): the value each
// grid key takes there, in key order, as the sweep file spells it.
#pragma once

#include <string>
#include <vector>

namespace lakewatch {

struct GridSetting {
  std::string key;    // dotted: "reward.c3"
  std::string value;  // JSON text: 100, "O_K", [1, 2]
};
using GridSettings = std::vector<GridSetting>;

// {"key":value,...}: how a point is named in messages, logs and tables.
std::string SettingsText(const GridSettings& settings);

}  // namespace lakewatch
