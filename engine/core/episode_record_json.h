// The episode file (`lakewatch mission --json`): an EpisodeRecord with its map, as the
// renderer, the figures and other programs read it.
#pragma once

#include <nlohmann/json.hpp>

#include "core/episode_record.h"
#include "core/grid_map.h"

namespace lakewatch {

// {"config", "planner", "episode", "map", "sds", "ground_truth", "steps": [...], "final"}.
nlohmann::json ToJson(const EpisodeRecord& record, const GridMap& map);

// One step as ToJson writes it: {"t", "positions", "actions", "readings", "rewards",
// "active", "distances", "gp", "metrics"}, plus "mean", "std", "knowledge" when the
// step kept its maps and `with_maps`.
nlohmann::json StepToJson(const StepRecord& step, bool with_maps = true);

}  // namespace lakewatch
