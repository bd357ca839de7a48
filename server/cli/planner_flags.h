// --planner/--policy/--epsilon, resolved into a PlannerMaker that knows every
// planner: the heuristics (MakePlanner) and the trained Double DQN ("ddqn").
#pragma once

#include "cli/flags.h"
#include "core/grid_map.h"
#include "evaluation/evaluation.h"

namespace lakewatch {

void AddPolicyFlags(FlagSet& flags);

// The network is loaded once and shared, read-only, by every ddqn planner made.
// `needs_ddqn`: whether "ddqn" is among the planners asked for.
Result<PlannerMaker> PlannerMakerFromFlags(const FlagSet& flags, const GridMap& map,
                                           bool needs_ddqn);

}  // namespace lakewatch
