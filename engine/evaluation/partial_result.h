// Sharded evaluations: a shard's result written as a partial result (every episode's
// per-step values, exactly: doubles round-trip through JSON), and the merge of a run's
// partial results into the same tables and JSON as the unsharded run. The merge
// recomputes every aggregate (means, CI95) from the per-episode values; it refuses parts
// of different runs, a missing shard and a duplicated shard, naming them.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "evaluation/evaluation.h"

namespace lakewatch {

// {"lakewatch_partial_evaluation": 1, "run": ..., "shard": {"index", "count"},
//  "sd_sets", "planners", "config", "threads", "wall_seconds", "episodes": [...]}.
nlohmann::json PartialToJson(const EvaluationResult& shard);

struct NamedPartial {
  std::string name;  // the file it came from, for messages
  nlohmann::json json;
};

Result<EvaluationResult> MergePartials(const std::vector<NamedPartial>& parts);

}  // namespace lakewatch
