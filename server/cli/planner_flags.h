// --planner/--policy/--epsilon, resolved into a PlannerMaker that knows every
// planner: the heuristics (MakePlanner) and the trained Double DQN ("ddqn").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cli/flags.h"
#include "core/grid_map.h"
#include "evaluation/evaluation.h"
#include "rl/ddqn_planner.h"

namespace lakewatch {

void AddPolicyFlags(FlagSet& flags);
// --symmetries: 1, 4 or 8 (DdqnPlanner); none when not given (as the network was trained).
Result<std::optional<int>> SymmetriesFromFlags(const FlagSet& flags);
// --policies (evaluate only: several networks need one planner name each).
void AddPoliciesFlag(FlagSet& flags);

// --policies A,B,... : several trained networks in one evaluation, each a planner named
// "ddqn:LABEL" (LABEL: the file's name, or its folder's for a policy.pt). An entry that is a
// folder holding point-K/ folders (a training sweep's --out) stands for each point's policy.pt.
Result<std::vector<NamedPolicy>> PoliciesFromFlags(const FlagSet& flags);

// The network is loaded once and shared, read-only, by every ddqn planner made.
// `needs_ddqn`: whether "ddqn" is among the planners asked for.
Result<PlannerMaker> PlannerMakerFromFlags(const FlagSet& flags, const GridMap& map,
                                           bool needs_ddqn);

}  // namespace lakewatch
