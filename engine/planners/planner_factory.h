// Planners by name, for the CLI, the server and the evaluation harness.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/status.h"
#include "planners/planner.h"

namespace lakewatch {

// The names MakePlanner accepts.
std::vector<std::string> PlannerNames();

Result<std::unique_ptr<Planner>> MakePlanner(const std::string& name,
                                             const EnvironmentConfig& config);

}  // namespace lakewatch
