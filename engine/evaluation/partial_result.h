// Sharded evaluations: the merge of a run's shards (their partial results, each with
// every episode's per-step values) into the same result as the unsharded run. The merge
// recomputes every aggregate (means, CI95) from the per-episode values; it refuses parts
// of different runs, a missing shard and a duplicated shard, naming them. The partial
// result files are evaluation_json.h's.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "evaluation/evaluation.h"

namespace lakewatch {

struct NamedShard {
  std::string name;  // where it came from, for messages
  EvaluationResult result;
};

Result<EvaluationResult> MergeShards(const std::vector<NamedShard>& parts);

}  // namespace lakewatch
