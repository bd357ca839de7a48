// The flags every simulation command shares (--config, --map, --map-file,
// --cell-size, --sds, --seed), resolved into a Scenario in one place.
#pragma once

#include <optional>

#include "cli/flags.h"
#include "core/scenario.h"

namespace lakewatch {

void AddEnvironmentFlags(FlagSet& flags);

// Built-in defaults, then the --config file, then the flags; then the map.
Result<Scenario> ScenarioFromFlags(const FlagSet& flags);

}  // namespace lakewatch
