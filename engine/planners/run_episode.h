// Running one episode to its end: reset, then plan and step until every agent
// is done, recording each step from step 0.
#pragma once

#include <functional>

#include "core/episode_record.h"
#include "planners/planner.h"

namespace lakewatch {

// Runs the episode (already Reset) to its end with `planner`. `on_step`, if set,
// is called after step 0 and after every step.
// `with_maps`: every step record keeps the GP mean, std and knowledge maps.
EpisodeRecord RunEpisodeToEnd(Episode& episode, Planner& planner,
                              const std::function<void(const Episode&)>& on_step = {},
                              bool with_maps = false);

}  // namespace lakewatch
