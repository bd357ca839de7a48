// The flags every simulation command shares (--config, --map, --map-file,
// --cell-size, --sds, --seed), resolved in one place: built-in defaults, then
// each --config file in order, then the flags, then the map.
#pragma once

#include <nlohmann/json.hpp>

#include "cli/flags.h"
#include "core/scenario.h"

namespace lakewatch {

// `repeated_sds`: --sds may be given several times (evaluate) instead of once (mission).
void AddEnvironmentFlags(FlagSet& flags, bool repeated_sds = false);

struct ResolvedEnvironment {
  EnvironmentConfig config;
  GridMap map;
  // The "evaluation" sections of the config files, merged (null when none). Only
  // commands that pass allow_evaluation read it; others refuse a file that has one.
  nlohmann::json evaluation;
};

Result<ResolvedEnvironment> EnvironmentFromFlags(const FlagSet& flags, bool allow_evaluation);

// For commands with one fleet: the resolved environment as a Scenario.
Result<Scenario> ScenarioFromFlags(const FlagSet& flags);

}  // namespace lakewatch
